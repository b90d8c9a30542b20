"""Chapter 8's settings (``data/adaptive_smc.json``): the adaptive band, the held-out references, the conditions.

:class:`AdaptiveSMCSettings` holds the adaptive controller's window and
estimator, the held-out families (:class:`ReferenceFamily`), their seeds, the
disturbed condition, the parameter-set keys of the tuned controllers, the
step-change check (:class:`StepChange`) and the window study. Nothing here
falls back to a default for a derived input: the law, the calibration factor,
the consistent band and the tuned sets are products read from the results
store (:mod:`.setup`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from frictionlib.controllers.adaptive import ESTIMATOR_METHODS
from frictionlib.params import ParameterSet
from frictionlib.references import FilteredRandomParams, Reference, filtered_random, point_to_point, sinusoid
from frictionlib.validation import as_finite_array, nonnegative, one_of, positive, positive_int, seeds

__all__ = ["SECTION", "CONTROLLERS", "ADAPTATION_PAIRS", "CONDITIONS", "FAMILY_KINDS", "ReferenceFamily",
           "StepChange", "AdaptiveSMCSettings", "load_settings"]

#: the chapter's input section
SECTION = "adaptive_smc"
#: every controller the held-out comparison can run, in table order (:mod:`.held_out`)
CONTROLLERS = ("fixed SMC", "adaptive SMC", "fixed SMC, consistent", "adaptive SMC, consistent",
               "fixed SMC, calibrated", "adaptive SMC, calibrated", "P+FF", "whole-record SMC")
#: the adaptation pairs: adaptive controller -> the fixed controller with the same variables
ADAPTATION_PAIRS = {"adaptive SMC": "fixed SMC", "adaptive SMC, consistent": "fixed SMC, consistent",
                    "adaptive SMC, calibrated": "fixed SMC, calibrated"}
CONDITIONS = ("clean", "disturbed")
FAMILY_KINDS = {"filtered_random": ("cutoff_frequency", "rms_amplitude"),
                "sinusoid": ("amplitude", "frequency", "ramp_duration"),
                "point_to_point": ("distance", "move_duration", "dwell_duration")}


@dataclass(frozen=True)
class ReferenceFamily(ParameterSet):
    """One held-out reference family: ``kind`` and the constructor's parameters (SI units).

    ``filtered_random``: ``cutoff_frequency`` [Hz], ``rms_amplitude`` [m] (the
    other filter settings from the paper's reference), one run per reference
    seed; ``sinusoid``: ``amplitude`` [m], ``frequency`` [Hz], ``ramp_duration``
    [s]; ``point_to_point``: ``distance`` [m], ``move_duration``,
    ``dwell_duration`` [s].
    """

    name: str
    kind: str
    parameters: dict

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        if self.kind not in FAMILY_KINDS:
            raise ValueError(f"family {self.name!r}: kind must be one of {sorted(FAMILY_KINDS)}, got {self.kind!r}")
        if not isinstance(self.parameters, dict) or set(self.parameters) != set(FAMILY_KINDS[self.kind]):
            raise ValueError(f"family {self.name!r}: parameters of a {self.kind} family must be exactly "
                             f"{FAMILY_KINDS[self.kind]}, got {self.parameters!r}")
        for key, value in self.parameters.items():
            as_finite_array(f"{self.name}: {key}", value)

    @property
    def random(self) -> bool:
        """True if the family's reference changes with the reference seed."""
        return self.kind == "filtered_random"

    def reference(self, seeds, duration: float, period: float, base: FilteredRandomParams) -> Reference:
        """The family's reference: one run per seed (random) or one run (deterministic)."""
        p = self.parameters
        if self.kind == "filtered_random":
            params = dataclasses.replace(base, cutoff_frequency=p["cutoff_frequency"],
                                         rms_amplitude=p["rms_amplitude"], duration=duration)
            return filtered_random(params, seeds=seeds, duration=duration, period=period)
        if self.kind == "sinusoid":
            return sinusoid(p["amplitude"], p["frequency"], duration, period, ramp_duration=p["ramp_duration"])
        return point_to_point(p["distance"], p["move_duration"], p["dwell_duration"], duration, period)


@dataclass(frozen=True)
class StepChange:
    """The reference of the tracking check.

    ``A1 sin(2 pi f1 t)``, then from ``step_time`` on ``A2 sin(2 pi f2 (t - step_time))``
    (``amplitudes`` [m], ``frequencies`` [Hz], times [s]); ``tolerance`` is
    the relative band of the settling time.
    """

    amplitudes: tuple
    frequencies: tuple
    step_time: float
    duration: float
    tolerance: float

    def __post_init__(self):
        for name in ("amplitudes", "frequencies"):
            arr = as_finite_array(name, getattr(self, name), ndim=1)
            if arr.shape != (2,) or np.any(arr <= 0):
                raise ValueError(f"{name} must hold two values > 0 (before and after the step), "
                                 f"got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(a) for a in arr))
        object.__setattr__(self, "step_time", positive("step_time", self.step_time))
        object.__setattr__(self, "duration", positive("duration", self.duration))
        if self.step_time >= self.duration:
            raise ValueError(f"step_time ({self.step_time}) must be < duration ({self.duration})")
        tol = positive("tolerance", self.tolerance)
        if tol >= 1:
            raise ValueError(f"tolerance is relative and must be < 1, got {tol}")
        object.__setattr__(self, "tolerance", tol)


@dataclass(frozen=True)
class AdaptiveSMCSettings(ParameterSet):
    """Settings of chapter 8 (``data/adaptive_smc.json``); SI units.

    window, method, minimum/maximum_presliding_velocity, rest_amplitude : the adaptive band
        (:class:`~frictionlib.controllers.adaptive.AdaptiveSlidingModeParams`)
    duration, evaluation_start : length of every held-out reference and start of the measures [s]
        (``evaluation_start >= window``, so the adaptive band has adapted)
    runs_per_family : runs of a random family (one per reference seed) and of a deterministic family in
        the disturbed condition (one per noise seed); a deterministic family runs once when clean
    reference_seeds, families : the held-out set (seeds disjoint from the paper's)
    disturbance_seeds, measurement_seeds : one per run of the disturbed batch
    kalman_unmodelled_force_state : the Kalman filter of the disturbed condition has the force state
    disturbed_controllers : the controllers of the disturbed condition (a subset of :data:`CONTROLLERS`)
    smc_key, feedforward_key : the tuned parameter sets (chapter 3)
    step_change, window_study : the tracking check and the window lengths of the window table [s]
    """

    window: float
    method: str
    minimum_presliding_velocity: float
    maximum_presliding_velocity: float | None
    rest_amplitude: float
    duration: float
    evaluation_start: float
    runs_per_family: int
    reference_seeds: tuple
    families: tuple
    disturbance_seeds: tuple
    measurement_seeds: tuple
    kalman_unmodelled_force_state: bool
    disturbed_controllers: tuple
    smc_key: str
    feedforward_key: str
    step_change: StepChange
    window_study: tuple

    def __post_init__(self):
        object.__setattr__(self, "window", positive("window", self.window))
        one_of("method", self.method, ESTIMATOR_METHODS)
        object.__setattr__(self, "minimum_presliding_velocity",
                           nonnegative("minimum_presliding_velocity", self.minimum_presliding_velocity))
        if self.maximum_presliding_velocity is not None:
            object.__setattr__(self, "maximum_presliding_velocity",
                               positive("maximum_presliding_velocity", self.maximum_presliding_velocity))
        object.__setattr__(self, "rest_amplitude", positive("rest_amplitude", self.rest_amplitude))
        object.__setattr__(self, "duration", positive("duration", self.duration))
        start = nonnegative("evaluation_start", self.evaluation_start)
        if not self.window <= start < self.duration:
            raise ValueError(f"evaluation_start must lie in [window, duration) = [{self.window}, {self.duration}), "
                             f"got {start}")
        object.__setattr__(self, "evaluation_start", start)
        runs = positive_int("runs_per_family", self.runs_per_family)
        if runs < 2:
            raise ValueError(f"runs_per_family must be >= 2 for a confidence interval, got {runs}")
        refs = seeds("reference_seeds", self.reference_seeds)
        if len(refs) < runs:
            raise ValueError(f"reference_seeds must hold at least runs_per_family = {runs} seeds, got {len(refs)}")
        object.__setattr__(self, "reference_seeds", refs)
        families = tuple(f if isinstance(f, ReferenceFamily) else ReferenceFamily.from_dict(f, source="families")
                         for f in self.families)
        if not families:
            raise ValueError("families must not be empty")
        names = [f.name for f in families]
        if len(set(names)) != len(names):
            raise ValueError(f"families must have distinct names, got {names}")
        object.__setattr__(self, "families", families)
        for name in ("disturbance_seeds", "measurement_seeds"):
            s = seeds(name, getattr(self, name))
            if len(s) < self.max_batch:
                raise ValueError(f"{name} must hold a seed for each of the {self.max_batch} runs of the "
                                 f"disturbed batch, got {len(s)}")
            object.__setattr__(self, name, s)
        if set(self.disturbance_seeds) & set(self.measurement_seeds):
            raise ValueError("disturbance_seeds and measurement_seeds must not share seeds")
        object.__setattr__(self, "kalman_unmodelled_force_state", bool(self.kalman_unmodelled_force_state))
        disturbed = tuple(self.disturbed_controllers)
        unknown = [c for c in disturbed if c not in CONTROLLERS]
        if not disturbed or unknown or "fixed SMC" not in disturbed:
            raise ValueError(f"disturbed_controllers must be controllers of {CONTROLLERS} including 'fixed SMC' "
                             f"(the baseline), got {list(disturbed)}")
        object.__setattr__(self, "disturbed_controllers", disturbed)
        for name in ("smc_key", "feedforward_key"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise ValueError(f"{name} must be a non-empty string, got {getattr(self, name)!r}")
        if isinstance(self.step_change, dict):
            object.__setattr__(self, "step_change", StepChange(**self.step_change))
        if not isinstance(self.step_change, StepChange):
            raise ValueError(f"step_change must be a StepChange or a dict of one, got {self.step_change!r}")
        windows = as_finite_array("window_study", self.window_study, ndim=1)
        if windows.size == 0 or np.any(windows <= 0):
            raise ValueError(f"window_study must hold window lengths > 0 [s], got {self.window_study!r}")
        object.__setattr__(self, "window_study", tuple(float(w) for w in windows))

    @property
    def max_batch(self) -> int:
        """Runs of the disturbed batch: ``runs_per_family`` for every family."""
        return self.runs_per_family * len(self.families)

    def controllers(self, condition: str) -> tuple:
        """The controllers run in ``condition``."""
        one_of("condition", condition, CONDITIONS)
        if condition == "clean":
            return CONTROLLERS
        return tuple(c for c in CONTROLLERS if c in self.disturbed_controllers)


def load_settings(config) -> AdaptiveSMCSettings:
    """The chapter's settings from the configuration (``data/adaptive_smc.json``)."""
    return config.section(SECTION, AdaptiveSMCSettings)
