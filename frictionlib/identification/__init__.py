"""Fitting models to measurements.

- ``gms_fit``: a GMS identified from designed experiments on a friction model (chapter 2);
- ``smc_variables``: the SMC variables from three designed experiments (chapter 7), with ``designed_runs`` (the
  experiments' records, the settings and the friction estimated from them), ``smc_estimation`` (the estimates of
  each experiment) and ``bootstrap`` (an estimate with its bootstrap interval);
- identification from an arbitrary record (issues 14 and 22): ``motion_record`` (the record), ``records``
  (its settings and regimes), ``inverse_dynamics`` (the moving mass), ``static_maps`` and ``map_selection``
  (which map the data carry), ``model_fit`` (GMS and LuGre by simulation-error minimisation, validation),
  ``record_smc`` (the SMC variables and :func:`~frictionlib.identification.record_smc.identify_record`),
  ``outcomes`` (what is not identified and why), ``report`` (the report of ``python -m frictionlib.identify``),
  ``synthetic`` (simulated records with known friction).
"""
from .gms_fit import (ExperimentData, GMSExperimentSettings, GMSFitResult, fit_attraction, fit_maxwell_slip,
                      fit_steady_sliding, identify_gms, residual_table, run_experiments)
from .bootstrap import Estimate
from .designed_runs import IdentificationSettings, MeasuredRuns, estimate_friction
from .smc_variables import SMCIdentification, identify_smc_variables
from .motion_record import MotionRecord
from .records import RecordSettings, Segmentation, segment_record
from .inverse_dynamics import MassEstimate, estimate_mass
from .static_maps import SlidingPoints, StaticMaps, fit_static_maps
from .model_fit import ModelFit, Validation, fit_gms, fit_lugre, validate
from .record_smc import (ConstantSpeedIdentification, HoldoutValidation, RecordIdentification, RecordSMCVariables,
                         holdout_validation, identify_constant_speed_runs, identify_record, smc_variables)
from .outcomes import IdentificationWarning, NotIdentified, identified
from .report import format_report, identification_report

__all__ = ["ExperimentData", "GMSExperimentSettings", "GMSFitResult", "fit_attraction", "fit_maxwell_slip",
           "fit_steady_sliding", "identify_gms", "residual_table", "run_experiments",
           "Estimate", "IdentificationSettings", "MeasuredRuns", "estimate_friction", "SMCIdentification",
           "identify_smc_variables",
           "MotionRecord", "RecordSettings", "Segmentation", "segment_record", "MassEstimate", "estimate_mass",
           "SlidingPoints", "StaticMaps", "fit_static_maps", "ModelFit", "Validation", "fit_gms", "fit_lugre",
           "validate", "ConstantSpeedIdentification", "HoldoutValidation", "RecordIdentification",
           "RecordSMCVariables", "holdout_validation", "identify_constant_speed_runs", "identify_record",
           "smc_variables", "IdentificationWarning", "NotIdentified", "identified", "format_report",
           "identification_report"]
