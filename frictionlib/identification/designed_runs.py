"""The records of chapter 7's designed experiments, the identification's settings, and the friction
estimated from position and drive force.

Each experiment is a :class:`MeasuredRuns`; :class:`IdentificationSettings`
says how the variables are computed from them (what each experiment must
contain and the definitions are in
:mod:`frictionlib.identification.smc_variables`); :func:`estimate_friction`
gives the friction ``u - m S2[x]`` with the Savitzky-Golay smoother.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from ..params import ParameterSet
from ..uncertainty_band import STATISTICS
from ..validation import as_finite_array, fraction, nonnegative, one_of, positive, positive_int, seed

__all__ = ["MeasuredRuns", "IdentificationSettings", "check_shared_settings", "FrictionEstimate",
           "estimate_friction", "acceleration_noise_std"]

# ---------------------------------------------------------------------------------------------
# inputs

@dataclass(frozen=True, eq=False)
class MeasuredRuns:
    """Measured records of one experiment (see the module docstring for what each must contain).

    Parameters
    ----------
    position
        (n,) or (R, n) measured position [m]
    force
        same shape, the drive force (control input u) [N]
    period
        sampling period [s], > 0 (uniform sampling)

    Stored as (R, n) float arrays.
    """

    position: object
    force: object
    period: float

    def __post_init__(self):
        object.__setattr__(self, "period", positive("period", self.period))
        arrays = {}
        for name in ("position", "force"):
            arr = as_finite_array(name, getattr(self, name))
            if arr.ndim == 1:
                arr = arr[None, :]
            if arr.ndim != 2 or arr.shape[1] < 3:
                raise ValueError(f"{name} must have shape (n,) or (R, n) with n >= 3, "
                                 f"got {np.shape(getattr(self, name))}")
            arrays[name] = np.ascontiguousarray(arr)
        if arrays["position"].shape != arrays["force"].shape:
            raise ValueError(f"position and force must have one shape (same runs, same length), got "
                             f"{arrays['position'].shape} and {arrays['force'].shape}")
        for name, arr in arrays.items():
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n_runs(self) -> int:
        return self.position.shape[0]

    @property
    def n_samples(self) -> int:
        return self.position.shape[1]

    def take(self, runs) -> "MeasuredRuns":
        """The given runs only (indices)."""
        idx = np.atleast_1d(np.asarray(runs, dtype=int))
        return MeasuredRuns(self.position[idx], self.force[idx], self.period)


def _as_groups(name: str, runs) -> list:
    """One experiment as a list of :class:`MeasuredRuns` groups (each group: one length, one period)."""
    groups = [runs] if isinstance(runs, MeasuredRuns) else list(runs) if isinstance(runs, (list, tuple)) else None
    if not groups or not all(isinstance(g, MeasuredRuns) for g in groups):
        raise ValueError(f"{name} must be MeasuredRuns or a non-empty list of MeasuredRuns, got {type(runs).__name__}")
    return groups


def check_shared_settings(settings) -> None:
    """Check and normalise, in place on a frozen settings dataclass, the fields that chapter 7's
    :class:`IdentificationSettings` and the record identification's settings share: ``smoothing_order``
    (2..4), ``sliding_blocks`` (>= 2), ``band_quantile`` (0..0.5), ``v1_statistic``, ``n_bootstrap``
    (>= 20), ``bootstrap_seed`` and ``confidence`` (0..1)."""
    def put(name, value):
        object.__setattr__(settings, name, value)

    order = positive_int("smoothing_order", settings.smoothing_order)
    if not 2 <= order <= 4:
        raise ValueError(f"smoothing_order must be 2, 3 or 4 (the second derivative is needed), got {order}")
    put("smoothing_order", order)
    blocks = positive_int("sliding_blocks", settings.sliding_blocks)
    if blocks < 2:
        raise ValueError(f"sliding_blocks must be >= 2 (bootstrap units), got {blocks}")
    put("sliding_blocks", blocks)
    q = positive("band_quantile", settings.band_quantile)
    if q >= 0.5:
        raise ValueError(f"band_quantile must be in (0, 0.5), got {q}")
    put("band_quantile", q)
    one_of("v1_statistic", settings.v1_statistic, STATISTICS)
    n_boot = positive_int("n_bootstrap", settings.n_bootstrap)
    if n_boot < 20:
        raise ValueError(f"n_bootstrap must be >= 20 for a percentile interval, got {n_boot}")
    put("n_bootstrap", n_boot)
    put("bootstrap_seed", seed("bootstrap_seed", settings.bootstrap_seed))
    put("confidence", fraction("confidence", settings.confidence))


@dataclass(frozen=True)
class IdentificationSettings(ParameterSet):
    """How the SMC variables are computed from the records (SI units; module docstring for the definitions).

    Parameters
    ----------
    mass
        moving mass m [kg]
    smoothing_window, smoothing_order
        Savitzky-Golay window [s] and polynomial order (2..4)
    settle_travel
        travel at the start of each constant-velocity run that does not count [m]
    sliding_blocks
        blocks of the steady part of each constant-velocity run (bootstrap units)
    band_quantile
        the sliding band's edges are the q and 1-q quantiles of ``|F|`` per run
    breakaway_displacement
        displacement from the start that marks break-away in a ramp [m]
    v1_tolerance
        tolerance of the v1 definition about the sliding curve [N]
    v1_hysteresis
        speed a new velocity sign must exceed to count as a reversal [m/s]
    v1_statistic
        how the branch values of a run are reduced ("median", "mean", "max")
    v1_form
        "fixed" (v1 = kappa f sqrt(A)) or "power" (all three fitted)
    law_resampling
        "cases" (the law's bootstrap resamples the sinusoid runs and their branches) or "branches" (the branches
        within every run only)
    n_bootstrap, bootstrap_seed, confidence
        bootstrap replicates, their seed, interval level
    """

    mass: float = 1.0
    smoothing_window: float = 0.011
    smoothing_order: int = 2
    settle_travel: float = 1e-3
    sliding_blocks: int = 10
    band_quantile: float = 0.01
    breakaway_displacement: float = 50e-6
    v1_tolerance: float = 0.4
    v1_hysteresis: float = 2e-4
    v1_statistic: str = "median"
    v1_form: str = "fixed"
    law_resampling: str = "cases"
    n_bootstrap: int = 200
    bootstrap_seed: int = 0
    confidence: float = 0.95

    def __post_init__(self):
        for name in ("mass", "smoothing_window", "breakaway_displacement", "v1_tolerance"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("settle_travel", "v1_hysteresis"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        check_shared_settings(self)
        if self.v1_form not in ("fixed", "power"):
            raise ValueError(f"v1_form must be 'fixed' or 'power', got {self.v1_form!r}")
        if self.law_resampling not in ("cases", "branches"):
            raise ValueError(f"law_resampling must be 'cases' or 'branches', got {self.law_resampling!r}")

    def window_samples(self, period: float) -> int:
        """Odd number of samples of the smoothing window at ``period``, at least ``order + 3``."""
        n = 2 * int(round(self.smoothing_window / (2.0 * period))) + 1
        return max(n, self.smoothing_order + 3 + (self.smoothing_order % 2))


# ---------------------------------------------------------------------------------------------
# friction from position and drive force

@dataclass(frozen=True, eq=False)
class FrictionEstimate:
    """Smoothed velocity ``S1[x]`` [m/s], acceleration ``S2[x]`` [m/s^2], force ``S0[u]`` [N] and
    friction ``S0[u] - m S2[x]`` [N], each (R, n); ``window``: smoother length in samples."""

    velocity: np.ndarray
    acceleration: np.ndarray
    force: np.ndarray
    friction: np.ndarray
    window: int


def acceleration_noise_std(position_noise_std: float, period: float, window_samples: int) -> float:
    """Std [m/s^2] of the quadratic smoother's second derivative of white position noise (module docstring)."""
    sigma = nonnegative("position_noise_std", position_noise_std)
    T = positive("period", period)
    N = positive_int("window_samples", window_samples)
    if N < 5 or N % 2 == 0:
        raise ValueError(f"window_samples must be odd and >= 5 for a quadratic smoother, got {N}")
    return float(sigma / T ** 2 * np.sqrt(720.0 / (N * (N ** 2 - 1) * (N ** 2 - 4))))


def estimate_friction(runs: MeasuredRuns, mass: float, smoothing_window: float = 0.011,
                      smoothing_order: int = 2) -> FrictionEstimate:
    """Friction ``u - m*xddot`` with the Savitzky-Golay smoothing stated in the module docstring."""
    if not isinstance(runs, MeasuredRuns):
        raise ValueError(f"runs must be MeasuredRuns, got {type(runs).__name__}")
    settings = IdentificationSettings(mass=mass, smoothing_window=smoothing_window,
                                      smoothing_order=smoothing_order)
    return _estimate(runs, settings, "runs")


def _estimate(runs: MeasuredRuns, settings: IdentificationSettings, name: str) -> FrictionEstimate:
    T = runs.period
    w = settings.window_samples(T)
    if runs.n_samples < w:
        raise ValueError(f"{name}: {runs.n_samples} samples per run, fewer than the smoothing window "
                         f"({w} samples = {w * T:g} s)")
    order = settings.smoothing_order
    sg = lambda a, d: scipy.signal.savgol_filter(a, w, order, deriv=d, delta=T, axis=1, mode="interp")  # noqa: E731
    velocity, acceleration = sg(runs.position, 1), sg(runs.position, 2)
    force = sg(runs.force, 0)
    return FrictionEstimate(velocity=velocity, acceleration=acceleration, force=force,
                            friction=force - settings.mass * acceleration, window=w)

