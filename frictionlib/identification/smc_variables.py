"""Identify the sliding-mode controller's friction variables from measured data (chapter 7).

The SMC of the seed paper needs four friction numbers: the friction estimate
``F_s`` used in sliding, the sliding uncertainty ``f_p``, the presliding
uncertainty ``f_s`` and the band ``v1`` where the controller switches between
them (a law ``v1(A, f)`` designed for each reference). This module estimates
all of them from records a user can take on a real stage, with bootstrap
uncertainty {cite}`efron1979bootstrap`, through :func:`identify_smc_variables`.

Inputs
------
Each experiment is a :class:`MeasuredRuns`: ``position`` [m] and ``force`` [N]
as arrays of shape ``(n,)`` (one run) or ``(R, n)`` (R runs of one length,
e.g. several speeds or repeats), sampled every ``period`` seconds; or a list
of them when the runs have different lengths or periods. ``force``
is the force that drives the moving mass: the control input ``u`` of the
stage (or a force-sensor reading). The mass ``m`` [kg] of the moving part
must be known (``IdentificationSettings.mass``).

1. **constant-velocity runs** (``sliding``): one run per speed, both
   directions, slow to fast over the speed range the controller will see,
   from a stiff velocity or position loop (or prescribed motion). Each run
   must travel at least ``settle_travel`` before the samples that count, and
   then long enough for ``sliding_blocks`` blocks of at least one smoothing
   window each; its speed must be constant there (within 10 % from block to
   block).
2. **force ramps** (``break_away``): from rest, the drive force ramps up
   until the mass breaks away and has moved more than
   ``breakaway_displacement``; at least two ramps (both directions if the
   controller works in both).
3. **sinusoidal motions** (``sinusoids``): ``x = A sin(2 pi f t)`` over a grid
   of amplitudes and frequencies that brackets the references (amplitudes
   beyond the presliding range, so every half cycle reaches sliding), at
   least three reversals per run. ``A`` and ``f`` are the commanded values, or
   are estimated from the measured position (:func:`~frictionlib.uncertainty_band.equivalent_sinusoid`).

Friction from position and force
--------------------------------
``friction = S0[u] - m * S2[x]``: ``S_k`` is the ``k``-th derivative of a
Savitzky-Golay smoother (local least-squares polynomial of order
``smoothing_order``, default 2, over an odd number of samples spanning
``smoothing_window`` seconds, default 11 ms; ``scipy.signal.savgol_filter``,
polynomial fit at the record ends). The same smoother is applied to ``u``, so
the estimate is the friction seen through one linear filter; the velocity is
``S1[x]``. For white position noise of standard deviation ``sigma`` the
acceleration noise of the quadratic smoother over ``N`` samples is
``sigma/T^2 * sqrt(720/(N (N^2-1) (N^2-4)))`` (:func:`acceleration_noise_std`);
a longer window lowers the noise and smears fast friction changes after reversals.

Definitions (what is estimated)
-------------------------------
- Sliding band: in every constant-velocity run the friction magnitude
  ``|F|`` over the steady part has a lower and upper quantile
  (``band_quantile`` and ``1 - band_quantile``). Over the speed range
  ``[speed_min, speed_max]`` the band edges are the smallest lower and the
  largest upper quantile of the runs inside it (edges interpolated in
  ``log|v|`` at the range ends). ``F_s`` is the band's centre and ``f_p`` its
  half width, so ``|F - F_s sign(v)| <= f_p`` holds in sliding over the range
  with the smallest ``f_p`` (the minimax choice). ``speed_min`` should be the
  ``v1`` of the reference (see :meth:`SMCIdentification.for_reference`).
- ``f_s``: in presliding the controller's friction estimate is 0, so ``f_s``
  must bound ``|F|`` below ``v1``: it is the largest break-away friction
  over the ramps, the peak of ``|S0[u] - m S2[x]|`` before the displacement
  from the start passes ``breakaway_displacement``. The quadratic smoother's
  second derivative averages the acceleration with a positive kernel, half
  of it after the peak: if the friction drops by ``dF`` within half a window
  after break-away, the estimated peak is low by up to ``dF/2``; a gradual
  break-away (as on the book's plant) loses far less.
- ``v1``: :func:`~frictionlib.uncertainty_band.measure_v1` on the sinusoids'
  estimated friction and velocity, against the sliding curve of the
  constant-velocity runs (their mean friction, interpolated in ``log|v|``,
  odd in ``v``, held constant below the slowest run) with tolerance
  ``v1_tolerance`` N, median over branches, accelerating part. The law
  ``v1 = kappa f^p A^q`` is fitted by :func:`~frictionlib.uncertainty_band.fit_v1_law`
  (``v1_form``: ``"fixed"`` p = 1, q = 1/2, or ``"power"``).

Uncertainty
-----------
A stratified bootstrap with ``n_bootstrap`` replicates from
``bootstrap_seed``. Each replicate resamples, with replacement and
independently per stratum: the ``sliding_blocks`` contiguous blocks of the
steady part of every constant-velocity run (blocks longer than the smoothing
window, so neighbouring blocks are close to independent), the ramps, and the
branches of every sinusoid run, and for the law also the sinusoid runs
themselves (``law_resampling="cases"``: case resampling over the ``(A, f)``
points, each drawn run with its resampled branches, so the law's misfit
counts; ``"branches"``: the runs are kept); it then recomputes the band edges, ``f_s`` and the
law. Reported: the estimate on the data, the replicates' standard deviation
and their percentile interval. The sliding curve used to measure ``v1`` and
the tolerance are held at their values on the data. Repeating the whole
protocol on fresh stretches of the surface is the independent check of
these uncertainties (chapter 7 does it).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.signal

from .. import uncertainty_band as ub
from ..params import ParameterSet
from ..validation import as_finite_array, fraction, nonnegative, one_of, per_run, positive, positive_int, seed

#: the steady-part block speeds of a constant-velocity run may differ from their mean by this fraction
SPEED_CONSTANCY = 0.1
_STATISTICS = ("median", "mean", "max")


# ---------------------------------------------------------------------------------------------
# inputs

@dataclass(frozen=True, eq=False)
class MeasuredRuns:
    """Measured records of one experiment (see the module docstring for what each must contain).

    position : (n,) or (R, n) measured position [m]
    force : same shape, the drive force (control input u) [N]
    period : sampling period [s], > 0 (uniform sampling)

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
    one_of("v1_statistic", settings.v1_statistic, _STATISTICS)
    n_boot = positive_int("n_bootstrap", settings.n_bootstrap)
    if n_boot < 20:
        raise ValueError(f"n_bootstrap must be >= 20 for a percentile interval, got {n_boot}")
    put("n_bootstrap", n_boot)
    put("bootstrap_seed", seed("bootstrap_seed", settings.bootstrap_seed))
    put("confidence", fraction("confidence", settings.confidence))


@dataclass(frozen=True)
class IdentificationSettings(ParameterSet):
    """How the SMC variables are computed from the records (SI units; module docstring for the definitions).

    mass : moving mass m [kg]
    smoothing_window, smoothing_order : Savitzky-Golay window [s] and polynomial order (2..4)
    settle_travel : travel at the start of each constant-velocity run that does not count [m]
    sliding_blocks : blocks of the steady part of each constant-velocity run (bootstrap units)
    band_quantile : the sliding band's edges are the q and 1-q quantiles of |F| per run
    breakaway_displacement : displacement from the start that marks break-away in a ramp [m]
    v1_tolerance : tolerance of the v1 definition about the sliding curve [N]
    v1_hysteresis : speed a new velocity sign must exceed to count as a reversal [m/s]
    v1_statistic : how the branch values of a run are reduced ("median", "mean", "max")
    v1_form : "fixed" (v1 = kappa f sqrt(A)) or "power" (all three fitted)
    law_resampling : "cases" (the law's bootstrap resamples the sinusoid runs and their branches)
        or "branches" (the branches within every run only)
    n_bootstrap, bootstrap_seed, confidence : bootstrap replicates, their seed, interval level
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


# ---------------------------------------------------------------------------------------------
# bootstrap summaries

@dataclass(frozen=True)
class Estimate:
    """An estimate on the data with its bootstrap standard deviation and percentile interval."""

    value: float
    std: float
    ci_low: float
    ci_high: float

    @classmethod
    def from_replicates(cls, value, replicates, confidence: float) -> "Estimate":
        r = np.asarray(replicates, dtype=float)
        r = r[np.isfinite(r)]
        if r.size == 0:
            return cls(float(value), float("nan"), float("nan"), float("nan"))
        lo, hi = np.quantile(r, [(1 - confidence) / 2, (1 + confidence) / 2])
        return cls(float(value), float(np.std(r, ddof=1)), float(lo), float(hi))


# 1. constant-velocity runs: sliding curve and sliding band

@dataclass(frozen=True, eq=False)
class SlidingRuns:
    """Per constant-velocity run: signed ``speed`` [m/s], ``mean`` friction (signed) [N], ``std`` about
    it, ``low``/``high`` quantiles of ``|F|`` [N]; ``boot_low``/``boot_high`` (n_bootstrap, R) replicates."""

    speed: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    low: np.ndarray
    high: np.ndarray
    boot_low: np.ndarray
    boot_high: np.ndarray

    @property
    def slowest(self) -> float:
        """The speed from which both directions (if run) have data: max over directions of the slowest run."""
        mags = np.abs(self.speed)
        return float(max(mags[np.sign(self.speed) == s].min() for s in np.unique(np.sign(self.speed))))

    @property
    def fastest(self) -> float:
        return float(np.abs(self.speed).max())

    def curve(self, v) -> np.ndarray:
        """Sliding curve: mean friction vs speed, odd in ``v``, log-interpolated in ``|v|``.

        Both directions are averaged at each speed (each interpolated onto the
        union of the speeds); below the slowest run the value is held.
        """
        v = np.asarray(v, dtype=float)
        mags = np.abs(self.speed)
        level = self.mean * np.sign(self.speed)
        grid = np.unique(mags)
        parts = []
        for sign in (1.0, -1.0):
            sel = np.sign(self.speed) == sign
            if np.any(sel):
                s, lv = _aggregate(mags[sel], level[sel], np.mean)
                parts.append(np.interp(np.log(grid), np.log(s), lv))
        mag = np.interp(np.log(np.maximum(np.abs(v), 1e-300)), np.log(grid), np.mean(parts, axis=0))
        return np.sign(v) * mag

    def band(self, speed_min: float | None = None, speed_max: float | None = None):
        """Band edges ``(lower, upper)`` over ``[speed_min, speed_max]``, on the data and per replicate.

        Returns ``(lower, upper, boot_lower, boot_upper)``. The range must lie
        within the runs' speeds (``RANGE_SLACK`` relative slack for the
        measured speeds; the ends are then clamped to the runs).
        """
        mags = np.abs(self.speed)
        slowest, fastest = self.slowest, self.fastest
        speed_min = slowest if speed_min is None else positive("speed_min", speed_min)
        speed_max = fastest if speed_max is None else positive("speed_max", speed_max)
        if speed_min < slowest * (1 - RANGE_SLACK):
            raise ValueError(f"speed_min {speed_min:g} m/s is below the slowest constant-velocity run "
                             f"({slowest:g} m/s, in both directions): run slower speeds")
        if speed_max > fastest * (1 + RANGE_SLACK):
            raise ValueError(f"speed_max {speed_max:g} m/s is above the fastest constant-velocity run "
                             f"({fastest:g} m/s): run faster speeds")
        if speed_max < speed_min:
            raise ValueError(f"speed_max ({speed_max:g}) must be >= speed_min ({speed_min:g})")
        speed_min, speed_max = max(speed_min, slowest), min(speed_max, fastest)
        low = np.vstack([self.low, self.boot_low])
        high = np.vstack([self.high, self.boot_high])
        lower = np.full(low.shape[0], np.inf)
        upper = np.full(low.shape[0], -np.inf)
        for sign in np.unique(np.sign(self.speed)):
            sel = np.flatnonzero(np.sign(self.speed) == sign)
            grid = np.unique(mags[sel])
            # per unique speed: the widest band among repeated runs
            lo = np.stack([low[:, sel[mags[sel] == g]].min(axis=1) for g in grid], axis=1)
            hi = np.stack([high[:, sel[mags[sel] == g]].max(axis=1) for g in grid], axis=1)
            for s in (speed_min, speed_max):
                if grid[0] <= s <= grid[-1]:
                    lower = np.minimum(lower, _interp_rows(s, grid, lo))
                    upper = np.maximum(upper, _interp_rows(s, grid, hi))
            inside = (grid > speed_min) & (grid < speed_max)
            if np.any(inside):
                lower = np.minimum(lower, lo[:, inside].min(axis=1))
                upper = np.maximum(upper, hi[:, inside].max(axis=1))
        return lower[0], upper[0], lower[1:], upper[1:]


#: relative slack of the sliding speed range against the measured run speeds
RANGE_SLACK = 0.02


def _aggregate(x, y, reduce):
    grid = np.unique(x)
    return grid, np.array([reduce(y[x == g]) for g in grid])


def _interp_rows(s: float, grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Log-speed interpolation of every row of ``values`` (m, k) at speed ``s`` (inside the grid)."""
    if grid.size == 1:
        return values[:, 0]
    j = int(np.clip(np.searchsorted(grid, s), 1, grid.size - 1))
    span = np.log(grid[j]) - np.log(grid[j - 1])      # 0 for speeds equal to rounding (segments of one record)
    w = (np.log(s) - np.log(grid[j - 1])) / span if span > 0 else 0.0
    return (1 - w) * values[:, j - 1] + w * values[:, j]


def _sliding_group(runs: MeasuredRuns, settings: IdentificationSettings, rng, offset: int) -> dict:
    est = _estimate(runs, settings, "sliding")
    w = est.window
    K = settings.sliding_blocks
    R, n = runs.position.shape
    q = settings.band_quantile
    out = {k: np.empty(R) for k in ("speed", "mean", "std", "low", "high")}
    out["boot_low"] = np.empty((settings.n_bootstrap, R))
    out["boot_high"] = np.empty((settings.n_bootstrap, R))
    x = runs.position
    for r in range(R):
        travel = np.abs(x[r] - x[r, 0])
        beyond = np.flatnonzero(travel >= settings.settle_travel)
        start = max(int(beyond[0]) if beyond.size else n, w // 2)
        stop = n - w // 2          # the smoother's ends are one-sided fits
        length = (stop - start) // K
        if length < w:
            raise ValueError(f"sliding run {offset + r}: {max(stop - start, 0)} samples after the settle travel "
                             f"({settings.settle_travel:g} m); need {K} blocks of at least one smoothing window "
                             f"({w} samples): make the run longer")
        seg = slice(start, start + K * length)
        stats = block_statistics(est.velocity[r, seg], est.friction[r, seg], K, q, settings.n_bootstrap, rng,
                                 f"sliding run {offset + r}")
        for key, value in stats.items():
            if key.startswith("boot_"):
                out[key][:, r] = value
            else:
                out[key][r] = value
    return out


def block_statistics(velocity, friction, n_blocks: int, quantile: float, n_bootstrap: int, rng,
                     label: str, speed_constancy: float = SPEED_CONSTANCY) -> dict:
    """Sliding statistics of one steady stretch, split into ``n_blocks`` contiguous blocks of equal length.

    ``velocity`` and ``friction``: 1-D samples of the stretch (length a multiple of ``n_blocks``).
    Returns ``speed`` (mean, signed), ``mean`` and ``std`` of the friction, ``low``/``high``: the
    ``quantile`` and ``1 - quantile`` quantiles of ``|F|`` (friction times the sign of the speed), and
    ``boot_low``/``boot_high`` (n_bootstrap,): the same quantiles with the blocks resampled with
    replacement. The block speeds must stay within ``speed_constancy`` of their mean (``label``
    names the stretch in the error).
    """
    v = np.asarray(velocity, dtype=float).reshape(n_blocks, -1).mean(axis=1)
    speed = float(v.mean())
    if speed == 0 or np.max(np.abs(v - speed)) > speed_constancy * abs(speed):
        raise ValueError(f"{label} is not at constant velocity: block speeds {v} "
                         f"(allowed spread {speed_constancy:.0%} of the mean)")
    friction = np.asarray(friction, dtype=float)
    magnitude = (friction * np.sign(speed)).reshape(n_blocks, -1)
    low, high = np.quantile(magnitude, [quantile, 1 - quantile])
    pick = rng.integers(0, n_blocks, size=(n_bootstrap, n_blocks))
    resampled = magnitude[pick].reshape(n_bootstrap, -1)
    boot_low, boot_high = np.quantile(resampled, [quantile, 1 - quantile], axis=1)
    return {"speed": speed, "mean": float(friction.mean()), "std": float(friction.std()), "low": float(low),
            "high": float(high), "boot_low": boot_low, "boot_high": boot_high}


def _sliding_runs(groups: list, settings: IdentificationSettings, rng) -> SlidingRuns:
    parts, offset = [], 0
    for g in groups:
        parts.append(_sliding_group(g, settings, rng, offset))
        offset += g.n_runs
    return SlidingRuns(**{k: np.concatenate([p[k] for p in parts], axis=-1) for k in parts[0]})


# ---------------------------------------------------------------------------------------------
# 2. force ramps: break-away

@dataclass(frozen=True, eq=False)
class BreakAwayRuns:
    """Per ramp: ``direction`` (+-1), ``peak`` break-away friction |F| before the threshold [N],
    ``peak_displacement`` from the start at the peak [m], ``applied_force`` |u| (smoothed) when the
    threshold is crossed [N]; ``boot_fs`` (n_bootstrap,) replicates of ``f_s``; ``displacement`` and
    ``friction``: per ramp, the record up to the crossing [m], [N] (friction signed by the direction)."""

    direction: np.ndarray
    peak: np.ndarray
    peak_displacement: np.ndarray
    applied_force: np.ndarray
    boot_fs: np.ndarray
    displacement: tuple
    friction: tuple


def _break_away_runs(groups: list, settings: IdentificationSettings, rng) -> BreakAwayRuns:
    out = {k: [] for k in ("direction", "peak", "peak_displacement", "applied_force", "displacement", "friction")}
    j = 0
    for runs in groups:
        est = _estimate(runs, settings, "break_away")
        for r in range(runs.n_runs):
            d = runs.position[r] - runs.position[r, 0]
            past = np.flatnonzero(np.abs(d) > settings.breakaway_displacement)
            if past.size == 0:
                raise ValueError(f"break_away ramp {j} never breaks away: it moves at most {np.max(np.abs(d)):g} m, "
                                 f"less than breakaway_displacement {settings.breakaway_displacement:g} m")
            k = int(past[0])
            if k < 2:
                raise ValueError(f"break_away ramp {j} is beyond breakaway_displacement from its first samples: "
                                 "the record must start at rest before the ramp")
            direction = float(np.sign(d[k]))
            magnitude = est.friction[r, :k] * direction
            i = int(np.argmax(magnitude))
            out["direction"].append(direction)
            out["peak"].append(magnitude[i])
            out["peak_displacement"].append(abs(d[i]))
            out["applied_force"].append(abs(est.force[r, k]))
            out["displacement"].append(np.abs(d[:k]))
            out["friction"].append(magnitude)
            j += 1
    if j < 2:
        raise ValueError(f"break_away: need at least 2 ramps for the bootstrap, got {j}")
    peak = np.array(out["peak"])
    pick = rng.integers(0, j, size=(settings.n_bootstrap, j))
    return BreakAwayRuns(direction=np.array(out["direction"]), peak=peak,
                         peak_displacement=np.array(out["peak_displacement"]),
                         applied_force=np.array(out["applied_force"]), boot_fs=peak[pick].max(axis=1),
                         displacement=tuple(out["displacement"]), friction=tuple(out["friction"]))


# ---------------------------------------------------------------------------------------------
# 3. sinusoids: v1 and its law

@dataclass(frozen=True, eq=False)
class SinusoidRuns:
    """Per sinusoid run: ``amplitude`` [m], ``frequency`` [Hz], measured ``v1`` [m/s], the per-branch
    values ``branches`` (R, n_branch, NaN padded), ``boot_v1`` (n_bootstrap, R) with the branches of
    every run resampled; ``velocity``/``friction``: the estimated records per run [m/s], [N]."""

    amplitude: np.ndarray
    frequency: np.ndarray
    v1: np.ndarray
    branches: np.ndarray
    boot_v1: np.ndarray
    velocity: tuple
    friction: tuple


def _reduce(values: np.ndarray, statistic: str, axis: int) -> np.ndarray:
    return {"median": np.nanmedian, "mean": np.nanmean, "max": np.nanmax}[statistic](values, axis=axis)


def _sinusoid_runs(groups: list, curve, settings: IdentificationSettings, rng,
                   amplitude=None, frequency=None) -> SinusoidRuns:
    if (amplitude is None) != (frequency is None):
        raise ValueError("give both amplitude and frequency of the sinusoids, or neither (then they are estimated)")
    R = sum(g.n_runs for g in groups)
    parts = {k: [] for k in ("amplitude", "frequency", "v1", "branches", "velocity", "friction")}
    for runs in groups:
        est = _estimate(runs, settings, "sinusoids")
        a, f = ub.equivalent_sinusoid(runs.position, runs.period, velocity=est.velocity)
        v1, branches = ub.measure_v1(est.velocity, est.friction, curve, settings.v1_tolerance,
                                     statistic=settings.v1_statistic, hysteresis=settings.v1_hysteresis,
                                     return_branches=True)
        for k, val in (("amplitude", a), ("frequency", f), ("v1", v1)):
            parts[k].append(val)
        parts["branches"].extend(list(branches))
        parts["velocity"].extend(list(est.velocity))
        parts["friction"].extend(list(est.friction))
    v1 = np.concatenate(parts["v1"])
    if np.any(~np.isfinite(v1)):
        bad = np.flatnonzero(~np.isfinite(v1)).tolist()
        raise ValueError(f"sinusoid runs {bad} have no complete branch (fewer than two velocity reversals "
                         f"beyond v1_hysteresis {settings.v1_hysteresis:g} m/s): record more periods")
    if amplitude is None:
        amplitude, frequency = np.concatenate(parts["amplitude"]), np.concatenate(parts["frequency"])
    amplitude = per_run("amplitude", amplitude, R, what="sinusoid run", strictly_positive=True)
    frequency = per_run("frequency", frequency, R, what="sinusoid run", strictly_positive=True)
    width = max(b.size for b in parts["branches"])
    branches = np.stack([np.pad(b, (0, width - b.size), constant_values=np.nan) for b in parts["branches"]])
    counts = np.sum(np.isfinite(branches), axis=1)
    # bootstrap: resample the branches of every run (the valid ones come first in each row)
    pick = (rng.random((settings.n_bootstrap, R, width)) * counts[None, :, None]).astype(int)
    resampled = branches[np.arange(R)[None, :, None], pick]
    resampled[:, np.arange(width)[None, :] >= counts[:, None]] = np.nan
    boot_v1 = _reduce(resampled, settings.v1_statistic, axis=2)
    return SinusoidRuns(amplitude=amplitude, frequency=frequency, v1=v1, branches=branches, boot_v1=boot_v1,
                        velocity=tuple(parts["velocity"]), friction=tuple(parts["friction"]))


def _law_replicates(sines: SinusoidRuns, form: str, resampling: str, rng) -> dict:
    """Refit the law per replicate (with ``resampling="cases"`` the runs are resampled too)."""
    n_boot, R = sines.boot_v1.shape
    runs = (rng.integers(0, R, size=(n_boot, R)) if resampling == "cases"
            else np.broadcast_to(np.arange(R), (n_boot, R)))
    v1 = np.take_along_axis(sines.boot_v1, runs, axis=1)
    A, f = sines.amplitude[runs], sines.frequency[runs]
    if form == "fixed":
        z = f * np.sqrt(A)
        return {"kappa": np.sum(z * v1, axis=1) / np.sum(z * z, axis=1)}
    out = np.full((n_boot, 3), np.nan)
    for b in range(n_boot):
        X = np.stack([np.ones(R), np.log(f[b]), np.log(A[b])], axis=1)
        if np.all(v1[b] > 0) and np.linalg.matrix_rank(X) == 3:
            out[b] = np.linalg.lstsq(X, np.log(v1[b]), rcond=None)[0]
    return {"kappa": np.exp(out[:, 0]), "frequency_exponent": out[:, 1], "amplitude_exponent": out[:, 2]}


# ---------------------------------------------------------------------------------------------
# the result

@dataclass(frozen=True, eq=False)
class SMCIdentification:
    """Everything :func:`identify_smc_variables` found (see the module docstring).

    ``law``: the fitted :class:`~frictionlib.uncertainty_band.V1Law`; ``law_replicates``: its
    coefficients per bootstrap replicate; ``sliding``, ``break_away``, ``sinusoids``: per-run data.
    """

    settings: IdentificationSettings
    sliding: SlidingRuns
    break_away: BreakAwayRuns
    sinusoids: SinusoidRuns
    law: ub.V1Law
    law_replicates: dict

    def _conf(self) -> float:
        return self.settings.confidence

    def sliding_estimates(self, speed_min: float | None = None, speed_max: float | None = None):
        """``(F_s, f_p)`` as :class:`Estimate` over the sliding speed range (default: the runs' range)."""
        lower, upper, bl, bu = self.sliding.band(speed_min, speed_max)
        return (Estimate.from_replicates(0.5 * (upper + lower), 0.5 * (bu + bl), self._conf()),
                Estimate.from_replicates(0.5 * (upper - lower), 0.5 * (bu - bl), self._conf()))

    @property
    def presliding_uncertainty(self) -> Estimate:
        """``f_s``: the largest break-away friction over the ramps."""
        return Estimate.from_replicates(self.break_away.peak.max(), self.break_away.boot_fs, self._conf())

    def law_estimates(self) -> dict:
        """The law's coefficients as :class:`Estimate` (kappa; the exponents for the power form)."""
        return {name: Estimate.from_replicates(getattr(self.law, name), reps, self._conf())
                for name, reps in self.law_replicates.items()}

    def designed_v1(self, reference_position, period: float, velocity=None, acceleration=None,
                    method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
        """Designed ``v1`` per reference run (B,) on the data, and per replicate (n_bootstrap, B)."""
        v1 = ub.design_v1(self.law, reference_position, period, velocity, acceleration, method)
        A, f = ub.equivalent_sinusoid(reference_position, period, velocity, acceleration, method)
        reps = self.law_replicates
        p = reps.get("frequency_exponent", np.full_like(reps["kappa"], self.law.frequency_exponent))
        q = reps.get("amplitude_exponent", np.full_like(reps["kappa"], self.law.amplitude_exponent))
        boot = reps["kappa"][:, None] * f[None, :] ** p[:, None] * A[None, :] ** q[:, None]
        return v1, boot

    def for_reference(self, reference_position, period: float, velocity=None, acceleration=None,
                      method: str = "rms", per_run: bool = True) -> "ReferenceVariables":
        """The SMC variables for a reference, ``(n,)`` or ``(B, n)`` [m] every ``period`` s.

        ``v1`` per reference run from the law at its equivalent sinusoid
        (``method`` of :func:`~frictionlib.uncertainty_band.design_v1`), or with
        ``per_run=False`` one ``v1`` for every run, the largest of them; ``F_s``
        and ``f_p`` over the sliding speeds from the smallest ``v1`` used to the
        reference's largest speed (an error if that is outside the
        constant-velocity runs); ``f_s``.
        """
        v1, boot = self.designed_v1(reference_position, period, velocity, acceleration, method)
        if not per_run:
            v1 = np.full_like(v1, v1.max())
            boot = np.repeat(boot.max(axis=1, keepdims=True), v1.size, axis=1)
        x = np.atleast_2d(np.asarray(reference_position, dtype=float))
        speed = np.gradient(x, period, axis=1) if velocity is None else np.atleast_2d(velocity)
        speed_min, speed_max = float(np.min(v1)), float(np.max(np.abs(speed)))
        F_s, f_p = self.sliding_estimates(speed_min, speed_max)
        return ReferenceVariables(v1=v1, v1_estimates=tuple(Estimate.from_replicates(v, boot[:, i], self._conf())
                                                            for i, v in enumerate(v1)),
                                  speed_min=speed_min, speed_max=speed_max,
                                  speed_min_estimate=Estimate.from_replicates(speed_min, boot.min(axis=1),
                                                                              self._conf()),
                                  static_friction=F_s, sliding_uncertainty=f_p,
                                  presliding_uncertainty=self.presliding_uncertainty)

    def sinusoid_check(self, static_friction: float, sliding_uncertainty: float) -> pd.DataFrame:
        """Do the sinusoids keep to the controller's assumptions? Per run (after the first reversal):

        ``presliding_max_N``: largest |F| at |v| < the run's v1 (should be <= f_s);
        ``band_excess_N``: largest ``|F - F_s sign(v)| - f_p`` at |v| >= v1 (<= 0 inside the band);
        ``outside_fraction``: share of those samples outside the band.
        """
        s = self.sinusoids
        rows = []
        for r in range(s.v1.size):
            v, F = s.velocity[r], s.friction[r]
            first = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))
            keep = np.arange(v.size) > (first[0] if first.size else v.size)
            slow, fast = keep & (np.abs(v) < s.v1[r]), keep & (np.abs(v) >= s.v1[r])
            dev = np.abs(F[fast] - static_friction * np.sign(v[fast])) - sliding_uncertainty
            rows.append({"amplitude_m": s.amplitude[r], "frequency_Hz": s.frequency[r], "v1_m_per_s": s.v1[r],
                         "presliding_max_N": float(np.abs(F[slow]).max()) if np.any(slow) else np.nan,
                         "band_excess_N": float(dev.max()) if dev.size else np.nan,
                         "outside_fraction": float(np.mean(dev > 0)) if dev.size else np.nan})
        return pd.DataFrame(rows)

    def table(self, speed_min: float | None = None, speed_max: float | None = None) -> pd.DataFrame:
        """Estimates with bootstrap std and interval (F_s and f_p over ``[speed_min, speed_max]``)."""
        F_s, f_p = self.sliding_estimates(speed_min, speed_max)
        rows = [("F_s", F_s, "N"), ("f_p", f_p, "N"), ("f_s", self.presliding_uncertainty, "N")]
        units = {"kappa": "m^0.5" if self.law.form == "fixed" else "SI", "frequency_exponent": "-",
                 "amplitude_exponent": "-"}
        rows += [(name, e, units[name]) for name, e in self.law_estimates().items()]
        return _estimate_table(rows)


@dataclass(frozen=True, eq=False)
class ReferenceVariables:
    """SMC variables designed for one set of reference runs (:meth:`SMCIdentification.for_reference`)."""

    v1: np.ndarray
    v1_estimates: tuple
    speed_min: float
    speed_max: float
    speed_min_estimate: Estimate
    static_friction: Estimate
    sliding_uncertainty: Estimate
    presliding_uncertainty: Estimate

    def sliding_mode_params(self, template, per_run_v1: bool = True):
        """``template`` (a :class:`~frictionlib.controllers.SlidingModeParams`) with the identified
        ``F_s, f_s, f_p`` and ``v1`` (one per reference run, or their median if ``per_run_v1`` is False)."""
        v1 = self.v1 if per_run_v1 else float(np.median(self.v1))
        return dataclasses.replace(template, static_friction=self.static_friction.value,
                                   sliding_uncertainty=self.sliding_uncertainty.value,
                                   presliding_uncertainty=self.presliding_uncertainty.value,
                                   presliding_velocity=v1)

    def table(self) -> pd.DataFrame:
        rows = [("F_s", self.static_friction, "N"), ("f_p", self.sliding_uncertainty, "N"),
                ("f_s", self.presliding_uncertainty, "N"), ("min v1 over the runs", self.speed_min_estimate, "m/s")]
        return _estimate_table(rows)


def _estimate_table(rows) -> pd.DataFrame:
    return pd.DataFrame([{"variable": name, "value": e.value, "bootstrap std": e.std, "ci low": e.ci_low,
                          "ci high": e.ci_high, "unit": unit} for name, e, unit in rows]).astype(
        {"variable": object, "unit": object})


# ---------------------------------------------------------------------------------------------
# the user-facing function

def identify_smc_variables(sliding, break_away, sinusoids, settings: IdentificationSettings | None = None,
                           amplitude=None, frequency=None) -> SMCIdentification:
    """Estimate ``F_s``, ``f_p``, ``f_s`` and the law ``v1(A, f)`` from measured records, with bootstrap uncertainty.

    sliding, break_away, sinusoids : the three experiments, each a :class:`MeasuredRuns` (position [m],
        drive force [N], sampling period [s]) or a list of them (groups of runs with their own
        length or period); what each must contain is in the module docstring
    settings : :class:`IdentificationSettings` (mass, smoothing, definitions, bootstrap)
    amplitude, frequency : of the sinusoid runs ([m], [Hz], one per run in group order); estimated
        from the measured position if not given

    ``F_s`` and ``f_p`` depend on the sliding speed range: use
    :meth:`SMCIdentification.for_reference` for a reference (range from its
    designed ``v1`` to its largest speed), or :meth:`SMCIdentification.sliding_estimates`.
    """
    settings = IdentificationSettings() if settings is None else settings
    if not isinstance(settings, IdentificationSettings):
        raise ValueError(f"settings must be IdentificationSettings, got {type(settings).__name__}")
    groups = {name: _as_groups(name, runs) for name, runs in
              (("sliding", sliding), ("break_away", break_away), ("sinusoids", sinusoids))}
    rng = np.random.default_rng(settings.bootstrap_seed)
    slide = _sliding_runs(groups["sliding"], settings, rng)
    ramps = _break_away_runs(groups["break_away"], settings, rng)
    sines = _sinusoid_runs(groups["sinusoids"], slide.curve, settings, rng, amplitude, frequency)
    needed = 2 if settings.v1_form == "fixed" else 4
    if sines.v1.size < needed:
        raise ValueError(f"sinusoids: {sines.v1.size} runs are too few for the {settings.v1_form} law "
                         f"(need {needed})")
    law = ub.fit_v1_law(sines.amplitude, sines.frequency, sines.v1, form=settings.v1_form)
    reps = _law_replicates(sines, settings.v1_form, settings.law_resampling, rng)
    return SMCIdentification(settings=settings, sliding=slide, break_away=ramps, sinusoids=sines, law=law,
                             law_replicates=reps)
