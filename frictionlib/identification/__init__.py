"""Fitting models to measurements.

- ``gms_fit``: a GMS identified from designed experiments on a friction model (chapter 2);
- ``smc_variables``: the SMC variables from three designed experiments (chapter 7);
- identification from an arbitrary record (issues 14 and 22): ``motion_record`` (the record), ``records``
  (its settings and regimes), ``inverse_dynamics`` (the moving mass), ``static_maps`` and ``map_selection``
  (which map the data carry), ``model_fit`` (GMS and LuGre by simulation-error minimisation, validation),
  ``record_smc`` (the SMC variables and :func:`identify_record`), ``outcomes`` (what is not identified and
  why), ``report`` (the report of ``python -m frictionlib.identify``), ``synthetic`` (simulated records with
  known friction).
"""
from .gms_fit import (ExperimentData, GMSExperimentSettings, GMSFitResult, fit_attraction,
                      fit_maxwell_slip, fit_steady_sliding, identify_gms, residual_table, run_experiments)

__all__ = ["ExperimentData", "GMSExperimentSettings", "GMSFitResult", "fit_attraction", "fit_maxwell_slip",
           "fit_steady_sliding", "identify_gms", "residual_table", "run_experiments"]
from .smc_variables import IdentificationSettings, MeasuredRuns, estimate_friction, identify_smc_variables  # noqa: F401
from .inverse_dynamics import MassEstimate, estimate_mass  # noqa: F401,E402
from .model_fit import ModelFit, Validation, fit_gms, fit_lugre, validate  # noqa: F401,E402
from .record_smc import (ConstantSpeedIdentification, HoldoutValidation, RecordIdentification,  # noqa: F401,E402
                         RecordSMCVariables, holdout_validation, identify_constant_speed_runs, identify_record,
                         smc_variables)
from .records import MotionRecord, RecordSettings, Segmentation, segment_record  # noqa: F401,E402
from .static_maps import SlidingPoints, StaticMaps, fit_static_maps  # noqa: F401,E402
from .outcomes import IdentificationWarning, NotIdentified, identified  # noqa: F401,E402
from .report import format_report, identification_report  # noqa: F401,E402
