"""The uncertainty band ``v1``: measure it, fit its laws, design it for a reference (issue 5).

The sliding mode controller switches its friction estimate and gain at the
speed ``v1``. Below it the friction is in the presliding regime (a function
of the displacement since the last reversal, not of velocity); above it the
friction follows its steady sliding curve within ``f_p``.

Measured v1 (:func:`measure_v1`), defined so it can be read off a
friction-velocity plot:

1. Mark the samples that *depart* from the sliding curve:
   ``|F - F_sliding(v)| > tolerance`` (absolute, N) or
   ``> tolerance*|F_sliding(v)|`` (``relative=True``).
2. Split the motion at velocity reversals (sign changes of ``v``; with
   ``hysteresis`` > 0 a new sign counts only once ``|v|`` exceeds it). A
   *branch* is the stretch between two consecutive reversals. The stretch
   before the first reversal (which starts from rest on the virgin curve)
   and the one after the last reversal (cut by the end of the record) are
   not branches.
3. The branch's ``v1`` is the largest ``|v|`` among its departing samples,
   taken over the accelerating part only (from the reversal to the branch's
   speed peak, ``part="accelerating"``, the default) or over the whole
   branch (``part="whole"``). Restricting it to the accelerating part keeps
   the deceleration lag of a dynamic friction model, a sliding-regime effect
   (``f_p``), out of ``v1``. A branch with no departing sample has ``v1 = 0``;
   a branch that departs at its own peak speed never reached the sliding
   curve (``v1`` is then at least that peak).
4. ``v1`` of the run is the median (default), mean or max over its branches;
   NaN when the run has no complete branch.

On the plot: draw the tolerance tube around the sliding curve. ``v1`` is the
speed beyond which the loop's leaving-reversal parts stay inside the tube.

Kinematics: for ``x = A sin(2 pi f t)`` the speed at distance ``d`` from a
turning point is ``2 pi f sqrt(d (2A - d))``, about ``2 pi f sqrt(2 A d)`` for
``d << A``. If the presliding regime spans a fixed displacement ``d`` after
each reversal, ``v1 = kappa f sqrt(A)`` with ``kappa = 2 pi sqrt(2 d)``
(:func:`law_coefficient_from_presliding_distance`), i.e.
``d = kappa^2 / (8 pi^2)`` (:func:`presliding_distance_from_law`).

Presliding range (:func:`presliding_range`): the displacement a friction
model needs after a reversal at constant speed until its force is back within
the tolerance of its sliding level; the book states the plant's value once
(chapter 2, the pipeline product ``presliding_range.json``, read with
:meth:`frictionlib.results.ResultStore.presliding_range`).

Design (:func:`design_v1`): an arbitrary reference is reduced to an
equivalent sinusoid (amplitude ``A`` and frequency ``f``, see
:func:`equivalent_sinusoid`) and the fitted law is evaluated there.

One definition, three names. ``v1`` is the *measured band* of a motion,
:func:`measure_v1` with the one tolerance of the book (:func:`v1_tolerance`,
``data/v1_design.json`` "tolerance"); every chapter that measures a band
calls it. Two other quantities carry a ``v1`` in their name but are not
measurements: the *designed band* of a reference, :func:`design_v1` (the
fitted law at the reference's equivalent sinusoid, a prediction of the
measured band), and the controller's *switching speed*
``SlidingModeParams.presliding_velocity``, which the book sets to the
designed band times a closed-loop calibration factor (:class:`V1Calibration`,
chapter 4: the factor with the least mean RMS error).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import scipy.stats

from .params import ParameterSet
from .stats import CONFIDENCE
from .validation import (as_array, as_finite_array, boolean, fraction, nonnegative, nonnegative_int, one_of, positive,
                         positive_int)

#: the methods of :func:`equivalent_sinusoid` / :func:`design_v1`
DESIGN_METHODS = ("rms", "reversal")

_STATISTICS = ("median", "mean", "max")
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
    if statistic not in _STATISTICS:
        raise ValueError(f"statistic must be one of {_STATISTICS}, got {statistic!r}")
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
# fitted laws

def _fit_points(name: str, value) -> np.ndarray:
    return as_finite_array(name, value, ndim=1)


def _least_squares(X: np.ndarray, y: np.ndarray):
    """OLS coefficients, their standard errors ``sqrt(diag(s^2 (X'X)^-1))`` with ``s^2 = RSS/(n-p)``, and RSS."""
    n, p = X.shape
    if np.linalg.matrix_rank(X) < p:
        raise ValueError("the fit is degenerate: the regressors do not vary enough to identify the coefficients")
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    residual = y - X @ coef
    rss = float(residual @ residual)
    covariance = rss / (n - p) * np.linalg.inv(X.T @ X)
    return coef, np.sqrt(np.diag(covariance)), rss


def _r_squared(y: np.ndarray, predicted: np.ndarray) -> float:
    """Centred ``R^2 = 1 - RSS/TSS`` on ``v1`` itself (< 0 for a fit worse than the mean; NaN if ``v1`` is constant)."""
    tss = float(np.sum((y - y.mean()) ** 2))
    rss = float(np.sum((y - predicted) ** 2))
    return 1.0 - rss / tss if tss > 0 else float("nan")


def _check_r_squared(value) -> float:
    r2 = float(as_array("r_squared", value, ndim=0, allow_nan=True))
    if r2 > 1.0:
        raise ValueError(f"r_squared must be <= 1 (or NaN when v1 does not vary), got {value!r}")
    return r2


@dataclass(frozen=True)
class V1LineFit(ParameterSet):
    """A straight-line law in one variable: ``v1 = slope*g(x) + intercept``.

    ``variable="frequency"``: ``g(f) = f`` [Hz]; ``variable="amplitude"``:
    ``g(A) = sqrt(A)`` [m^0.5]. Standard errors are the OLS ones; ``r_squared``
    is centred, computed on ``v1``.
    """

    variable: str
    slope: float
    intercept: float = 0.0
    slope_se: float = 0.0
    intercept_se: float = 0.0
    r_squared: float = 1.0
    n_points: int = 0
    with_intercept: bool = False

    def __post_init__(self):
        if self.variable not in ("frequency", "amplitude"):
            raise ValueError(f"variable must be 'frequency' or 'amplitude', got {self.variable!r}")
        object.__setattr__(self, "slope", positive("slope", self.slope))
        object.__setattr__(self, "intercept", float(as_finite_array("intercept", self.intercept)))
        object.__setattr__(self, "r_squared", _check_r_squared(self.r_squared))
        for name in ("slope_se", "intercept_se"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        object.__setattr__(self, "n_points", nonnegative_int("n_points", self.n_points))
        object.__setattr__(self, "with_intercept", boolean("with_intercept", self.with_intercept))
        if not self.with_intercept and self.intercept != 0.0:
            raise ValueError("intercept must be 0 when with_intercept is False")

    def interval(self, confidence: float = CONFIDENCE) -> tuple[float, float]:
        """The Student-t interval ``(low, high)`` of the slope (OLS standard error, ``n_points - k`` degrees of
        freedom, ``k`` = 1 or 2 with the intercept; see :meth:`V1Law.interval` for what it measures)."""
        k = 2 if self.with_intercept else 1
        if self.n_points <= k:
            raise ValueError(f"the line was not fitted to more than {k} points (n_points = {self.n_points})")
        t = float(scipy.stats.t.ppf(0.5 + fraction("confidence", confidence) / 2, self.n_points - k))
        return self.slope - t * self.slope_se, self.slope + t * self.slope_se

    def regressor(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.sqrt(x) if self.variable == "amplitude" else x

    def __call__(self, x) -> np.ndarray:
        return self.slope * self.regressor(x) + self.intercept


def _fit_line(variable: str, x, v1, intercept: bool) -> V1LineFit:
    name = "frequency" if variable == "frequency" else "amplitude"
    x = _fit_points(name, x)
    v1 = _fit_points("v1", v1)
    if x.shape != v1.shape:
        raise ValueError(f"{name} and v1 must have one length, got {x.shape} and {v1.shape}")
    if np.any(x <= 0):
        raise ValueError(f"{name} must be > 0 everywhere, got {x}")
    if np.any(v1 < 0):
        raise ValueError(f"v1 must be >= 0 everywhere, got {v1}")
    p = 2 if intercept else 1
    if x.size < p + 1:
        raise ValueError(f"{name}: need at least {p + 1} points for {p} coefficient(s) and their errors, got {x.size}")
    g = np.sqrt(x) if variable == "amplitude" else x
    X = np.stack([g, np.ones_like(g)], axis=1) if intercept else g[:, None]
    coef, se, _ = _least_squares(X, v1)
    if coef[0] <= 0:
        raise ValueError(f"the fitted slope of v1 against {name} is not positive ({coef[0]}): no such law")
    fit = V1LineFit(variable=variable, slope=float(coef[0]), intercept=float(coef[1]) if intercept else 0.0,
                    slope_se=float(se[0]), intercept_se=float(se[1]) if intercept else 0.0,
                    r_squared=1.0, n_points=int(x.size), with_intercept=intercept)
    r2 = _r_squared(v1, fit(x))
    return V1LineFit(**{**fit.__dict__, "r_squared": r2})


def fit_v1_frequency(frequency, v1, intercept: bool = False) -> V1LineFit:
    """Least-squares ``v1 = a*f`` (or ``a*f + b`` with ``intercept``) over a frequency sweep at one amplitude."""
    return _fit_line("frequency", frequency, v1, intercept)


def fit_v1_amplitude(amplitude, v1, intercept: bool = False) -> V1LineFit:
    """Least-squares ``v1 = c*sqrt(A)`` (or ``c*sqrt(A) + b``) over an amplitude sweep at one frequency."""
    return _fit_line("amplitude", amplitude, v1, intercept)


@dataclass(frozen=True)
class V1Law(ParameterSet):
    """Joint design law ``v1 = kappa * f**frequency_exponent * A**amplitude_exponent`` (SI: Hz, m, m/s).

    ``form="fixed"``: the kinematic law ``v1 = kappa*f*sqrt(A)`` (exponents 1
    and 1/2, ``kappa`` in m^0.5), fitted by least squares on ``v1`` against
    ``f*sqrt(A)``. ``form="power"``: all three fitted by least squares in
    log space, ``log v1 = log kappa + p log f + q log A``; ``kappa_se`` is then
    ``kappa * se(log kappa)`` (delta method). ``r_squared`` is centred and
    computed on ``v1`` itself for both forms; ``n_points = 0`` marks a law
    that was set, not fitted.
    """

    kappa: float
    frequency_exponent: float = 1.0
    amplitude_exponent: float = 0.5
    kappa_se: float = 0.0
    frequency_exponent_se: float = 0.0
    amplitude_exponent_se: float = 0.0
    r_squared: float = 1.0
    n_points: int = 0
    form: str = "fixed"

    def __post_init__(self):
        object.__setattr__(self, "kappa", positive("kappa", self.kappa))
        for name in ("frequency_exponent", "amplitude_exponent"):
            object.__setattr__(self, name, float(as_finite_array(name, getattr(self, name))))
        object.__setattr__(self, "r_squared", _check_r_squared(self.r_squared))
        for name in ("kappa_se", "frequency_exponent_se", "amplitude_exponent_se"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        object.__setattr__(self, "n_points", nonnegative_int("n_points", self.n_points))
        if self.form not in ("fixed", "power"):
            raise ValueError(f"form must be 'fixed' or 'power', got {self.form!r}")
        if self.form == "fixed" and (self.frequency_exponent, self.amplitude_exponent) != (1.0, 0.5):
            raise ValueError("form 'fixed' means frequency_exponent = 1 and amplitude_exponent = 0.5")

    @classmethod
    def from_presliding_distance(cls, distance: float) -> "V1Law":
        """The kinematic law of a presliding regime spanning ``distance`` [m] after each reversal."""
        return cls(kappa=law_coefficient_from_presliding_distance(distance))

    @property
    def presliding_distance(self) -> float:
        """``kappa^2/(8 pi^2)`` [m]; defined for the fixed (kinematic) form only."""
        if self.form != "fixed":
            raise ValueError("presliding_distance is defined for the fixed form v1 = kappa*f*sqrt(A) only")
        return presliding_distance_from_law(self.kappa)

    def interval(self, parameter: str, confidence: float = CONFIDENCE) -> tuple[float, float]:
        """The Student-t interval ``(low, high)`` of a fitted coefficient (``"kappa"``,
        ``"frequency_exponent"`` or ``"amplitude_exponent"``), from its OLS standard error with
        ``n_points - k`` degrees of freedom (``k`` = 1 for the fixed form, 3 for the power form).

        The OLS errors assume independent residuals; where the residuals are systematic
        (a law that does not hold exactly) the interval measures the scatter about the fit,
        not the law's error. For the power form's ``kappa`` the interval is taken on
        ``log kappa`` (the scale of the fit) and mapped back.
        """
        one_of("parameter", parameter, ("kappa", "frequency_exponent", "amplitude_exponent"))
        confidence = fraction("confidence", confidence)
        k = 1 if self.form == "fixed" else 3
        if self.n_points <= k:
            raise ValueError(f"the law was not fitted to more than {k} points (n_points = {self.n_points}): no interval")
        if self.form == "fixed" and parameter != "kappa":
            raise ValueError(f"{parameter} is fixed in the kinematic form, not fitted: no interval")
        t = float(scipy.stats.t.ppf(0.5 + confidence / 2, self.n_points - k))
        value, se = getattr(self, parameter), getattr(self, parameter + "_se")
        if parameter == "kappa" and self.form == "power":
            half = t * se / value
            return value * float(np.exp(-half)), value * float(np.exp(half))
        return value - t * se, value + t * se

    def __call__(self, amplitude, frequency) -> np.ndarray:
        """``v1`` [m/s] at amplitude [m] and frequency [Hz] (broadcast)."""
        amplitude = as_finite_array("amplitude", amplitude)
        frequency = as_finite_array("frequency", frequency)
        if np.any(amplitude <= 0) or np.any(frequency <= 0):
            raise ValueError("amplitude and frequency must be > 0")
        return self.kappa * frequency ** self.frequency_exponent * amplitude ** self.amplitude_exponent


def fit_v1_law(amplitude, frequency, v1, form: str = "fixed") -> V1Law:
    """Fit :class:`V1Law` to measured ``v1`` at the sweep points ``(A_i, f_i)`` (1-D arrays of one length)."""
    amplitude = _fit_points("amplitude", amplitude)
    frequency = _fit_points("frequency", frequency)
    v1 = _fit_points("v1", v1)
    if not (amplitude.shape == frequency.shape == v1.shape):
        raise ValueError(f"amplitude, frequency and v1 must have one length, got "
                         f"{amplitude.shape}, {frequency.shape}, {v1.shape}")
    if np.any(amplitude <= 0):
        raise ValueError(f"amplitude must be > 0 everywhere, got {amplitude}")
    if np.any(frequency <= 0):
        raise ValueError(f"frequency must be > 0 everywhere, got {frequency}")
    if form == "fixed":
        if np.any(v1 < 0):
            raise ValueError(f"v1 must be >= 0 everywhere, got {v1}")
        if v1.size < 2:
            raise ValueError(f"v1: need at least 2 points, got {v1.size}")
        z = frequency * np.sqrt(amplitude)
        coef, se, _ = _least_squares(z[:, None], v1)
        if coef[0] <= 0:
            raise ValueError(f"the fitted kappa is not positive ({coef[0]})")
        law = V1Law(kappa=float(coef[0]), kappa_se=float(se[0]), n_points=int(v1.size), form="fixed")
    elif form == "power":
        if np.any(v1 <= 0):
            raise ValueError(f"v1 must be > 0 everywhere for the log-space fit, got {v1}")
        if v1.size < 4:
            raise ValueError(f"v1: need at least 4 points for 3 coefficients and their errors, got {v1.size}")
        X = np.stack([np.ones_like(v1), np.log(frequency), np.log(amplitude)], axis=1)
        coef, se, _ = _least_squares(X, np.log(v1))
        kappa = float(np.exp(coef[0]))
        law = V1Law(kappa=kappa, frequency_exponent=float(coef[1]), amplitude_exponent=float(coef[2]),
                    kappa_se=kappa * float(se[0]), frequency_exponent_se=float(se[1]),
                    amplitude_exponent_se=float(se[2]), n_points=int(v1.size), form="power")
    else:
        raise ValueError(f"form must be 'fixed' or 'power', got {form!r}")
    r2 = _r_squared(v1, law(amplitude, frequency))
    return V1Law(**{**law.__dict__, "r_squared": r2})


# ---------------------------------------------------------------------------------------------
# kinematics

def presliding_distance_from_law(kappa) -> np.ndarray | float:
    """Presliding distance ``d = kappa^2/(8 pi^2)`` [m] implied by ``v1 = kappa*f*sqrt(A)``."""
    kappa = as_finite_array("kappa", kappa)
    if np.any(kappa <= 0):
        raise ValueError(f"kappa must be > 0, got {kappa}")
    d = kappa ** 2 / (8.0 * np.pi ** 2)
    return float(d) if d.ndim == 0 else d


def law_coefficient_from_presliding_distance(distance) -> np.ndarray | float:
    """``kappa = 2 pi sqrt(2 d)`` [m^0.5]: the inverse of :func:`presliding_distance_from_law`."""
    distance = as_finite_array("distance", distance)
    if np.any(distance <= 0):
        raise ValueError(f"distance must be > 0, got {distance}")
    kappa = 2.0 * np.pi * np.sqrt(2.0 * distance)
    return float(kappa) if kappa.ndim == 0 else kappa


def speed_at_distance_from_reversal(amplitude, frequency, distance, exact: bool = True) -> np.ndarray:
    """Speed [m/s] of ``A sin(2 pi f t)`` at ``distance`` from a turning point.

    Exact: ``2 pi f sqrt(d (2A - d))`` (``0 <= d <= 2A``); approximate
    (``exact=False``): ``2 pi f sqrt(2 A d)``, the law's form, valid for ``d << A``.
    """
    amplitude = as_finite_array("amplitude", amplitude)
    frequency = as_finite_array("frequency", frequency)
    distance = as_finite_array("distance", distance)
    if np.any(amplitude <= 0):
        raise ValueError(f"amplitude must be > 0, got {amplitude}")
    if np.any(frequency <= 0):
        raise ValueError(f"frequency must be > 0, got {frequency}")
    if np.any(distance < 0) or np.any(distance > 2 * amplitude):
        raise ValueError(f"distance must lie in [0, 2*amplitude], got {distance}")
    spread = distance * (2.0 * amplitude - distance) if exact else 2.0 * amplitude * distance
    return 2.0 * np.pi * frequency * np.sqrt(spread)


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
        """The presliding range [m] at ``speed``, one of :attr:`speeds`."""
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
    from .friction.base import FrictionModel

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


# ---------------------------------------------------------------------------------------------
# design for an arbitrary reference

def _reversal_acceleration(velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
    """Median |acceleration| at the velocity reversals of each run (linear interpolation at the sign change)."""
    out = np.empty(velocity.shape[0])
    for b in range(velocity.shape[0]):
        v, a = velocity[b], acceleration[b]
        k = np.nonzero(v[:-1] * v[1:] < 0)[0]
        exact = np.nonzero(v[1:-1] == 0)[0] + 1
        if k.size + exact.size == 0:
            raise ValueError(f"reference_position run {b} has no velocity reversal: "
                             "the 'reversal' estimator needs at least one")
        w = v[k] / (v[k] - v[k + 1])
        at_reversal = np.concatenate([a[k] + w * (a[k + 1] - a[k]), a[exact]])
        out[b] = np.median(np.abs(at_reversal))
    return out


def equivalent_sinusoid(reference_position, period: float, velocity=None, acceleration=None,
                        method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
    """Amplitude ``A`` [m] and frequency ``f`` [Hz] of the sinusoid that stands for a reference, each ``(B,)``.

    Both methods take ``A = sqrt(2) * std(position)`` (the amplitude of a
    sinusoid with the same RMS about its mean).

    - ``method="rms"``: ``f = std(velocity) / (2 pi std(position))``, the
      velocity-weighted mean frequency ``sqrt(m2/m0)`` of the position
      spectrum (Rice's mean zero-crossing frequency): by Parseval the two are
      the same number for the sampled record.
    - ``method="reversal"``: ``f`` such that the sinusoid's acceleration at a
      turning point, ``A (2 pi f)^2``, equals the median ``|acceleration|`` at
      the reference's velocity reversals. This matches the kinematic
      argument (near a reversal with acceleration ``a`` the speed at
      distance ``d`` is ``sqrt(2 a d)``), and differs from ``rms`` when the
      spectrum is broad.

    ``velocity``/``acceleration`` (same shape as the position) default to
    second-order central differences (``numpy.gradient``) of the position.
    """
    x = _batch_2d("reference_position", reference_position)
    period = positive("period", period)
    one_of("method", method, DESIGN_METHODS)
    v = np.gradient(x, period, axis=1) if velocity is None else _batch_2d("velocity", velocity)
    if v.shape != x.shape:
        raise ValueError(f"velocity must have the shape of reference_position {x.shape}, got {v.shape}")
    std_x = np.std(x, axis=1)
    if np.any(std_x <= 0):
        raise ValueError("reference_position must move (its standard deviation is 0 in some run)")
    amplitude = np.sqrt(2.0) * std_x
    if method == "rms":
        frequency = np.std(v, axis=1) / (2.0 * np.pi * std_x)
    else:
        a = np.gradient(v, period, axis=1) if acceleration is None else _batch_2d("acceleration", acceleration)
        if a.shape != x.shape:
            raise ValueError(f"acceleration must have the shape of reference_position {x.shape}, got {a.shape}")
        frequency = np.sqrt(_reversal_acceleration(v, a) / amplitude) / (2.0 * np.pi)
    return amplitude, frequency


def design_v1(law: V1Law, reference_position, period: float, velocity=None, acceleration=None,
              method: str = "rms") -> np.ndarray:
    """Designed ``v1`` [m/s] for a reference, ``(B,)``: the law at the reference's equivalent sinusoid.

    ``reference_position`` is ``(n,)`` or ``(B, n)`` [m] sampled every
    ``period`` s (pass ``Reference.position`` and, for exact derivatives,
    ``Reference.velocity``/``acceleration``). See :func:`equivalent_sinusoid`
    for ``method``.
    """
    if not callable(law):
        raise ValueError(f"law must be a V1Law (callable as law(A, f)), got {law!r}")
    amplitude, frequency = equivalent_sinusoid(reference_position, period, velocity, acceleration, method)
    if np.any(frequency <= 0):
        raise ValueError("the reference's equivalent frequency is 0 in some run (no motion content)")
    return np.asarray(law(amplitude, frequency), dtype=float)


# ---------------------------------------------------------------------------------------------
# the book's one tolerance, the closed-loop calibration

def v1_tolerance(config) -> float:
    """The tolerance of the ``v1`` definition [N]: ``"tolerance"`` of ``data/v1_design.json``.

    The one value every chapter measures ``v1`` with (pass it to :func:`measure_v1`);
    read it from the book's configuration, never copy it.
    """
    return positive("tolerance", config.section("v1_design", key="tolerance"))


@dataclass(frozen=True)
class V1Calibration(ParameterSet):
    """The closed-loop calibration of the design rule (chapter 4, pipeline step ``v1_closed_loop``).

    The SMC's switching speed is ``factor * design_v1(law, reference, method=design_method)``:
    ``factor`` is the one of the swept factors with the least mean RMS tracking error over
    ``n_seeds`` reference seeds (``criterion``). ``rms_ratio`` (with its 95 % interval
    ``rms_ratio_low``, ``rms_ratio_high``) is the paired ratio of the RMS error at ``factor``
    to the RMS error at the design itself (factor 1).
    """

    factor: float
    design_method: str = "rms"
    criterion: str = "least mean RMS error over the seeds"
    n_seeds: int = 0
    rms_ratio: float = 1.0
    rms_ratio_low: float = 1.0
    rms_ratio_high: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "factor", positive("factor", self.factor))
        one_of("design_method", self.design_method, DESIGN_METHODS)
        if not isinstance(self.criterion, str) or not self.criterion:
            raise ValueError(f"criterion must be a non-empty string, got {self.criterion!r}")
        object.__setattr__(self, "n_seeds", positive_int("n_seeds", self.n_seeds))
        for name in ("rms_ratio", "rms_ratio_low", "rms_ratio_high"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if not self.rms_ratio_low <= self.rms_ratio <= self.rms_ratio_high:
            raise ValueError(f"rms_ratio {self.rms_ratio} must lie in its interval "
                             f"[{self.rms_ratio_low}, {self.rms_ratio_high}]")

    def switching_speed(self, law: V1Law, reference_position, period: float, velocity=None,
                        acceleration=None) -> np.ndarray:
        """The calibrated switching speed [m/s] per reference run: ``factor * design_v1(...)``."""
        return self.factor * design_v1(law, reference_position, period, velocity, acceleration,
                                       method=self.design_method)
