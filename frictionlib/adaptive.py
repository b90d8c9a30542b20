"""The adaptive sliding-mode controller now lives in :mod:`frictionlib.controllers.adaptive` (re-exported here)."""
from .controllers.adaptive import (ESTIMATOR_METHODS, AdaptationRecord, AdaptiveSlidingMode,  # noqa: F401
                                   AdaptiveSlidingModeParams, adaptive_presliding_velocity,
                                   sliding_window_equivalent_sinusoid)
