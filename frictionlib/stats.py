"""Interval estimates shared by every experiment: the mean and its Student-t interval, paired ratios.

One rule, stated once: the 95 % interval of a mean over ``n`` independent runs
is ``scipy.stats.t.interval(0.95, n - 1, loc=mean, scale=s/sqrt(n))`` with ``s``
the sample standard deviation (ddof 1). A ratio of two schemes run on the same
references is the mean of the per-run ratios, with the interval of that mean.
"""
from __future__ import annotations

import numpy as np
import scipy.stats

from .validation import as_array

__all__ = ["mean_interval", "interval", "paired_ratio", "CONFIDENCE"]

#: confidence level of every interval the book prints
CONFIDENCE = 0.95


def _confidence(confidence) -> float:
    try:
        c = float(confidence)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"confidence must be a number in (0, 1), got {confidence!r}") from exc
    if not 0.0 < c < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    return c


def mean_interval(values, confidence: float = CONFIDENCE, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and the half-width of its Student-t interval along ``axis``.

    Needs at least 2 values along ``axis``. NaN is refused (a NaN is a bug
    upstream, never a measurement). An infinite value (a diverged run) makes
    the mean +inf and the half-width NaN.
    """
    x = as_array("values", values, allow_inf=True)
    c = _confidence(confidence)
    if x.ndim == 0:
        raise ValueError("values must hold at least 2 values, got a scalar")
    n = x.shape[axis]
    if n < 2:
        raise ValueError(f"values must hold at least 2 values along axis {axis} for an interval, got {n}")
    finite = np.all(np.isfinite(x), axis=axis)
    with np.errstate(invalid="ignore"):
        mean = np.mean(x, axis=axis)
        spread = np.std(np.where(np.isfinite(x), x, 0.0), axis=axis, ddof=1)
    t_low, t_high = scipy.stats.t.interval(c, n - 1)
    half = t_high * spread / np.sqrt(n)
    return mean, np.where(finite, half, np.nan)


def interval(values, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """``(mean, low, high)`` of a 1-D sample's mean."""
    x = as_array("values", values, allow_inf=True)
    if x.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {x.shape}")
    mean, half = mean_interval(x, confidence)
    return float(mean), float(mean - half), float(mean + half)


def paired_ratio(numerator, denominator, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """``(mean, low, high)`` of the per-run ratios ``numerator[i] / denominator[i]`` (runs paired by reference)."""
    a = as_array("numerator", numerator, ndim=1)
    b = as_array("denominator", denominator, ndim=1)
    if a.shape != b.shape:
        raise ValueError(f"numerator {a.shape} and denominator {b.shape} must pair run by run")
    if np.any(b <= 0):
        raise ValueError("denominator must be > 0 in every run")
    return interval(a / b, confidence)
