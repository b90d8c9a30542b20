"""How ``v1`` is measured: from a friction-velocity record
(:func:`~frictionlib.uncertainty_band.measure_v1`), and as the presliding range of a friction model
(:func:`~frictionlib.uncertainty_band.presliding_range`). The definitions are in
:mod:`frictionlib.uncertainty_band`."""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..validation import as_finite_array, nonnegative, positive, positive_int

__all__ = ["measure_v1", "PreslidingRange", "presliding_range", "STATISTICS"]

#: how the branch values of a run are reduced to its ``v1`` (``statistic`` of :func:`~frictionlib.uncertainty_band.measure_v1`)
STATISTICS = ("median", "mean", "max")
_PARTS = ("accelerating", "whole")


def _batch_2d(name: str, value) -> np.ndarray:
    arr = as_finite_array(name, value)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise ValueError(f"{name} must have shape (n,) or (B, n) with n >= 2, got {np.shape(value)}")
    return np.ascontiguousarray(arr)


@numba.njit(cache=True)
def _branch_v1(velocity, departed, hysteresis, accelerating_only, out, counts):
    batch, n = velocity.shape
    for b in range(batch):
        sign = 0            # current direction (0 until the motion first exceeds the hysteresis)
        start = -1          # first sample of the current branch (-1: before the first reversal)
        n_branches = 0
        for k in range(n):
            v = velocity[b, k]
            new_sign = sign
            if v > hysteresis and sign <= 0:
                new_sign = 1
            elif v < -hysteresis and sign >= 0:
                new_sign = -1
            if new_sign == sign:
                continue
            if sign != 0:                       # a reversal at sample k
                if start >= 0:                  # close the branch [start, k)
                    stop = k
                    if accelerating_only:       # up to and including the speed peak
                        peak = start
                        for j in range(start, k):
                            if abs(velocity[b, j]) > abs(velocity[b, peak]):
                                peak = j
                        stop = peak + 1
                    best = 0.0
                    for j in range(start, stop):
                        if departed[b, j] and abs(velocity[b, j]) > best:
                            best = abs(velocity[b, j])
                    out[b, n_branches] = best
                    n_branches += 1
                start = k
            sign = new_sign
        counts[b] = n_branches


def measure_v1(velocity, friction, sliding_curve, tolerance: float, relative: bool = False,
               statistic: str = "median", part: str = "accelerating", hysteresis: float = 0.0,
               return_branches: bool = False):
    """Measured uncertainty band ``v1`` [m/s] per run, shape ``(B,)`` (definition in the module docstring).

    ``velocity`` [m/s] and ``friction`` [N]: ``(n,)`` or ``(B, n)`` samples of
    one motion (e.g. ``result.velocity`` and ``result.friction``).
    ``sliding_curve``: a callable ``F_sliding(v)`` (vectorised over arrays) or
    the sliding-curve force at each sample (same shape as ``velocity``).
    ``tolerance``: N, or a fraction of ``|F_sliding(v)|`` when ``relative``.
    With ``return_branches`` also returns the per-branch values, ``(B, n_max)``
    padded with NaN.
    """
    v = _batch_2d("velocity", velocity)
    force = _batch_2d("friction", friction)
    if force.shape != v.shape:
        raise ValueError(f"friction must have the shape of velocity {v.shape}, got {force.shape}")
    tolerance = positive("tolerance", tolerance)
    hysteresis = nonnegative("hysteresis", hysteresis)
    if statistic not in STATISTICS:
        raise ValueError(f"statistic must be one of {STATISTICS}, got {statistic!r}")
    if part not in _PARTS:
        raise ValueError(f"part must be one of {_PARTS}, got {part!r}")
    sliding = as_finite_array("sliding_curve", sliding_curve(v) if callable(sliding_curve) else sliding_curve)
    if v.shape[0] == 1 and sliding.shape == v.shape[1:]:
        sliding = sliding[None, :]
    if sliding.shape != v.shape:
        raise ValueError(f"sliding_curve must give one force per sample, shape {v.shape}, got {sliding.shape}")
    deviation = np.abs(force - sliding)
    threshold = tolerance * np.abs(sliding) if relative else tolerance
    departed = deviation > threshold
    branches = np.full(v.shape, np.nan)
    counts = np.zeros(v.shape[0], dtype=np.int64)
    _branch_v1(v, departed, hysteresis, part == "accelerating", branches, counts)
    width = max(int(counts.max()), 1)
    branches = branches[:, :width]
    v1 = np.full(v.shape[0], np.nan)
    has = counts > 0
    if np.any(has):
        reduce = {"median": np.nanmedian, "mean": np.nanmean, "max": np.nanmax}[statistic]
        v1[has] = reduce(branches[has], axis=1)
    return (v1, branches) if return_branches else v1


# ---------------------------------------------------------------------------------------------
# the presliding range of a friction model

@dataclass(frozen=True, eq=False)
class PreslidingRange:
    """The displacement a friction model needs after a reversal to come back to its sliding level.

    For every reversal speed ``speeds[i]`` [m/s]: ``sliding_level[i]`` [N], the
    steady-sliding force magnitude at that speed (mean over the second half of
    every leg); ``branches[i, j]`` [m], the displacement after reversal ``j`` at
    which the force first comes within ``tolerance`` [N] of the sliding level
    of the new direction. :attr:`distance` is the median over the reversals.
    """

    tolerance: float
    speeds: np.ndarray
    sliding_level: np.ndarray
    branches: np.ndarray

    @property
    def distance(self) -> np.ndarray:
        """Median displacement after a reversal, per speed [m], shape ``(S,)``."""
        return np.median(self.branches, axis=1)

    def at(self, speed: float) -> float:
        """The presliding range [m] at ``speed``, one of ``speeds``."""
        speed = positive("speed", speed)
        match = np.flatnonzero(np.isclose(self.speeds, speed, rtol=1e-12, atol=0.0))
        if match.size == 0:
            raise ValueError(f"speed {speed!r} is not one of the reversal speeds {self.speeds.tolist()}")
        return float(self.distance[match[0]])


def presliding_range(model, tolerance: float, speeds, leg: float = 1e-3, reversals: int = 8,
                     step: float = 1e-7) -> PreslidingRange:
    """The presliding range of ``model``: displacement after a reversal until the force is back within
    ``tolerance`` of its sliding level (:class:`PreslidingRange`), at each constant speed of ``speeds``.

    The motion is prescribed (``model.drive``): from rest, a first leg of
    ``leg`` [m] in the positive direction, then ``reversals`` reversals, every
    leg ``leg`` long, at the constant speed, ``step`` [m] per sample (so the
    time step is ``step/speed``). The first leg starts from the virgin state
    and is not a branch. The reversal is instantaneous, so the distance does
    not mix the speed profile of a smooth reversal into it; with the v1
    tolerance it is the presliding displacement that the kinematic law
    ``v1 = kappa f sqrt(A)`` (:func:`presliding_distance_from_law`) stands for.
    """
    from ..friction.base import FrictionModel

    if not isinstance(model, FrictionModel):
        raise TypeError(f"model must be a FrictionModel, got {type(model).__name__}")
    if model.n_param_rows != 1:
        raise ValueError(f"model must hold one parameter row (one surface), got {model.n_param_rows}")
    tolerance = positive("tolerance", tolerance)
    speeds = as_finite_array("speeds", speeds, ndim=1)
    if speeds.size == 0 or np.any(speeds <= 0):
        raise ValueError(f"speeds must be a non-empty list of speeds > 0, got {speeds}")
    leg, step = positive("leg", leg), positive("step", step)
    reversals = positive_int("reversals", reversals)
    n_leg = int(round(leg / step))
    if n_leg < 100:
        raise ValueError(f"step ({step} m) must be at most leg/100 ({leg / 100} m)")
    signs = np.where(np.arange(reversals + 1) % 2 == 0, 1.0, -1.0)
    x = np.concatenate([[0.0], np.cumsum(np.repeat(signs, n_leg) * step)])
    levels, branches = np.empty(speeds.size), np.empty((speeds.size, reversals))
    for i, speed in enumerate(speeds):
        force = model.drive(x, step / speed)
        legs = force[1:].reshape(reversals + 1, n_leg) * signs[:, None]   # in the direction of each leg
        levels[i] = legs[1:, n_leg // 2:].mean()
        if tolerance >= 2 * levels[i]:
            raise ValueError(f"tolerance ({tolerance} N) must be below the force swing of a reversal, twice the "
                             f"sliding level ({levels[i]:.4g} N at {speed} m/s)")
        reached = legs[1:] >= levels[i] - tolerance
        first = np.where(reached.any(axis=1), np.argmax(reached, axis=1), n_leg)
        if np.any(first >= n_leg // 2):
            raise ValueError(f"at {speed} m/s the force does not come within {tolerance} N of its sliding level "
                             f"({levels[i]:.4g} N) in the first half of a leg of {leg} m, where the level is "
                             "averaged: lengthen the leg")
        branches[i] = (first + 1) * step
    return PreslidingRange(tolerance=tolerance, speeds=speeds, sliding_level=levels, branches=branches)
