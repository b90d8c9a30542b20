"""The laws of ``v1``: straight lines in one variable, the joint law ``v1(A, f)`` fitted to measured points, and
the kinematics that relate the kinematic law to a presliding distance."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.stats

from ..params import ParameterSet
from ..stats import CONFIDENCE
from ..validation import as_array, as_finite_array, boolean, fraction, nonnegative, nonnegative_int, one_of, positive

__all__ = ["V1LineFit", "fit_v1_frequency", "fit_v1_amplitude", "V1Law", "fit_v1_law",
           "presliding_distance_from_law", "law_coefficient_from_presliding_distance",
           "speed_at_distance_from_reversal"]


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
        """The regressor of the line: ``sqrt(x)`` for an amplitude fit, ``x`` for a frequency fit."""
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
