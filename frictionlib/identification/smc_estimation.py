"""The estimates of chapter 7's three experiments, each with its bootstrap replicates.

1. the constant-velocity runs: the sliding curve and the sliding band
   (:class:`SlidingRuns`, built from :func:`block_statistics` of every run);
2. the force ramps: the break-away friction (:class:`BreakAwayRuns`);
3. the sinusoids: ``v1`` of every run and the replicates of the law fitted to
   them (:class:`SinusoidRuns`).

The definitions and the bootstrap are stated in
:mod:`frictionlib.identification.smc_variables`, which assembles them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import uncertainty_band as ub
from ..validation import per_run, positive
from .bootstrap import Estimate, resample_statistic
from .designed_runs import IdentificationSettings, MeasuredRuns, _estimate

__all__ = ["SPEED_CONSTANCY", "RANGE_SLACK", "SlidingRuns", "block_statistics", "BreakAwayRuns", "SinusoidRuns"]

#: the steady-part block speeds of a constant-velocity run may differ from their mean by this fraction
SPEED_CONSTANCY = 0.1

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
        """The speed from which both directions (if run) have data, the largest over the directions of the slowest
        run [m/s]."""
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

    def estimates(self, confidence: float, speed_min: float | None = None, speed_max: float | None = None):
        """``(F_s, f_p)``: the centre and the half width of the sliding band over ``[speed_min, speed_max]``.

        Parameters
        ----------
        confidence : float
            Level of the bootstrap percentile intervals, in (0, 1).
        speed_min, speed_max : float, optional
            The sliding speed range [m/s], as for :meth:`band` (default: the runs' range).

        Returns
        -------
        tuple of frictionlib.identification.bootstrap.Estimate
            ``F_s`` and ``f_p`` [N], each with its bootstrap standard deviation and interval.
        """
        lower, upper, boot_lower, boot_upper = self.band(speed_min, speed_max)
        return (Estimate.from_replicates(0.5 * (upper + lower), 0.5 * (boot_upper + boot_lower), confidence),
                Estimate.from_replicates(0.5 * (upper - lower), 0.5 * (boot_upper - boot_lower), confidence))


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
    """Per ramp: ``direction`` (+-1), ``peak`` break-away friction ``|F|`` before the threshold [N],
    ``peak_displacement`` from the start at the peak [m], ``applied_force`` ``|u|`` (smoothed) when the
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
    return BreakAwayRuns(direction=np.array(out["direction"]), peak=peak,
                         peak_displacement=np.array(out["peak_displacement"]),
                         applied_force=np.array(out["applied_force"]),
                         boot_fs=resample_statistic(peak, np.max, rng, settings.n_bootstrap),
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


