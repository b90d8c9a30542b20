"""Chapter 8: an SMC whose band ``v1`` adapts to the reference, tested on references the design never saw.

- :mod:`.settings`: ``data/adaptive_smc.json`` (the adaptive band, the held-out
  families, the conditions, the checks);
- :mod:`.setup`: the compared controllers from the stored products of chapters 2,
  3, 4 and 7, and the computations on references alone (the step-change check,
  the window table, the band schedules);
- :mod:`.held_out`: the held-out comparison, its paired statistics and the
  pipeline step ``adaptive_smc``;
- :mod:`.report`: the chapter's tables; :mod:`.numbers`: the quantities its
  prose quotes (SI units; the chapter names them and applies the display
  units); the drawing is :mod:`frictionlib.book.ch08_adaptive_smc.figures`.
"""
from frictionlib.book.ch08_adaptive_smc import report  # noqa: F401
from frictionlib.book.ch08_adaptive_smc.held_out import BASELINE, HeldOutResults, family_table, geometric_ratio, held_out_runs, load_results, nominal_control_force, produce_adaptive_smc, ratio_table, scorecard_rows
from frictionlib.book.ch08_adaptive_smc.settings import ADAPTATION_PAIRS, CONDITIONS, CONTROLLERS, AdaptiveSMCSettings, ReferenceFamily, StepChange, load_settings
from frictionlib.book.ch08_adaptive_smc.setup import ControllerInputs, ControllerSetup, V1Tracking, band_schedules, controller_inputs, controller_setup, family_references, settling_time, step_change_reference, v1_tracking, whole_record_v1, window_study

__all__ = ["report", "BASELINE", "HeldOutResults", "family_table", "geometric_ratio", "held_out_runs",
           "load_results", "nominal_control_force", "produce_adaptive_smc", "ratio_table", "scorecard_rows",
           "ADAPTATION_PAIRS", "CONDITIONS", "CONTROLLERS", "AdaptiveSMCSettings", "ReferenceFamily",
           "StepChange", "load_settings", "ControllerInputs", "ControllerSetup", "V1Tracking",
           "band_schedules", "controller_inputs", "controller_setup", "family_references", "settling_time",
           "step_change_reference", "v1_tracking", "whole_record_v1", "window_study"]
