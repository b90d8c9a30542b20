"""Chapter 9: friction identified from real measurements (issue 14).

Two public sets of measurements (``data/external/``, provenance and licences
beside them) meet the identification of
:mod:`frictionlib.identification` (records, maps, fits, SMC variables):

- the screw drives' constant-speed runs (:func:`identify_drive`): one sliding
  point per run, the static maps per direction with cluster-bootstrap
  intervals, the asymmetry and what it costs an SMC whose estimate is
  ``F_s sign(v)`` (:func:`asymmetry_table`); their start-stop runs
  (:func:`start_stop_attempts`), which the identification takes or refuses;
- the reciprocating tribometer (:func:`identify_tribometer`): the loaded part
  of the record is cut in two; GMS and LuGre are fitted to each half and each
  fit is validated on both halves (:meth:`TribometerIdentification.validation_table`);
  the GMS element count is compared (:func:`element_table`); the SMC variables
  ``F_s, f_p, f_s`` and the presliding distance ``d`` come from the whole
  record and from each half;
- the book's asperity plant (chapter 2) driven along the tribometer's measured
  path (:func:`asperity_along`) and identified the same way, so that
  :func:`phenomena_table` compares like with like: which of the plant's
  phenomena the real contact shows, and which the record cannot test;
- chapter 4's design rule with the tribometer's presliding distance:
  ``v1 = kappa f sqrt(A)``, ``kappa = 2 pi sqrt(2 d)``, at each reference
  seed's equivalent sinusoid (:func:`v1_design_table`).

The pipeline step ``real_friction_identification`` runs all of it and writes
the tables the chapter shows and the fitted models the closed loop of
:mod:`~frictionlib.book.ch09_real_friction.loop` uses. The settings are the
input section ``data/real_friction.json`` (:func:`load_settings`).

Definitions used in the comparison with the asperity plant (per record,
over the strokes after a reversal that reach sliding):

- *break-away peak*: the largest ``F*direction`` within ``1.5 d`` of travel
  from the stroke's onset, over the stroke's plateau, minus 1 (``d`` the
  record's presliding distance): a contact that grows stronger at rest
  overshoots its sliding level when it breaks away;
- *dwell drift*: the change of the friction over each dwell over ``|F_s|`` (half a smoothing window
  clear of its ends, which the smoother mixes with the motion);
- *partial strokes*: strokes shorter than 90 % of the median stroke (minor
  loops, which non-local memory needs);
- *speed ratio*: fastest over slowest sliding segment (a Stribeck curve needs
  ``stribeck_min_speed_ratio`` of the record settings).
"""
from frictionlib.book.ch09_real_friction.drives import DriveIdentification, asymmetry_table, drive_curves, drive_map_table, drive_points, drive_runs, identify_drive, payload_torque, start_stop_attempts
from frictionlib.book.ch09_real_friction.phenomena import PHENOMENA, asperity_along, dwell_curves, phenomena_numbers, phenomena_table, transition_curves
from frictionlib.book.ch09_real_friction.settings import SECTION, RealDataSettings, load_settings  # noqa: F401
from frictionlib.book.ch09_real_friction.tribometer import MODELS_FILE, StoredModel, TribometerIdentification, element_table, identify_tribometer, model_parameter_table, models_json, overlay_windows, parts, record_summary, stored_model, tribometer_file, tribometer_record, v1_design_table
from frictionlib.book.ch09_real_friction.tables import asymmetry_display, band_display, drive_band_display, elements_display, gms_display, phenomena_display, smc_variable_display, start_stop_display, layer_display, limits_display, table2_comparison, table3_display, validation_display, verdict_changes, verdict_display, with_interval, COMPARISON_CLAIMS
from frictionlib.book.ch09_real_friction import identification  # noqa: F401,E402  (declares the pipeline step)
from frictionlib.book.ch09_real_friction import loop  # noqa: F401,E402  (declares the pipeline step real_friction: the paper's comparison on real friction)
from frictionlib.book.ch09_real_friction import limits  # noqa: F401,E402  (declares the pipeline step real_plant_limits)

__all__ = ["DriveIdentification", "asymmetry_table", "drive_curves", "drive_map_table", "drive_points",
           "drive_runs", "identify_drive", "payload_torque", "start_stop_attempts", "PHENOMENA",
           "asperity_along", "dwell_curves", "phenomena_numbers", "phenomena_table", "transition_curves",
           "SECTION", "RealDataSettings", "load_settings", "MODELS_FILE", "StoredModel",
           "TribometerIdentification", "element_table", "identify_tribometer", "model_parameter_table",
           "models_json", "overlay_windows", "parts", "record_summary", "stored_model", "tribometer_file",
           "tribometer_record", "v1_design_table", "asymmetry_display", "band_display", "drive_band_display",
           "elements_display", "gms_display", "phenomena_display", "smc_variable_display",
           "start_stop_display", "layer_display", "limits_display", "table2_comparison", "table3_display",
           "validation_display", "verdict_changes", "verdict_display", "with_interval", "COMPARISON_CLAIMS",
           "identification", "loop", "limits"]
