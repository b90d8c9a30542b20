"""Bootstrap summaries: an estimate with its bootstrap standard deviation and percentile interval."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["Estimate", "estimate_table", "resample_statistic"]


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



def estimate_table(rows) -> pd.DataFrame:
    """A table of estimates, one row per ``(name, estimate, unit)`` of ``rows``.

    Parameters
    ----------
    rows : iterable of (str, Estimate, str)
        The variable's name, its :class:`Estimate` (or anything with ``value``, ``std``, ``ci_low`` and
        ``ci_high``) and its unit.

    Returns
    -------
    pandas.DataFrame
        Columns ``variable``, ``value``, ``bootstrap std``, ``ci low``, ``ci high`` and ``unit``.
    """
    return pd.DataFrame([{"variable": name, "value": e.value, "bootstrap std": e.std, "ci low": e.ci_low,
                          "ci high": e.ci_high, "unit": unit} for name, e, unit in rows]).astype(
        {"variable": object, "unit": object})


def resample_statistic(values, statistic, rng, n_bootstrap: int) -> np.ndarray:
    """A statistic of ``values`` resampled with replacement, once per bootstrap replicate.

    Parameters
    ----------
    values : numpy.ndarray
        The resampled units, shape ``(n,)``.
    statistic : callable
        Reduces the rows of an ``(n_bootstrap, n)`` array, called as ``statistic(resampled, axis=1)``
        (for example ``numpy.max`` or ``numpy.median``).
    rng : numpy.random.Generator
        The bootstrap's generator; it draws ``(n_bootstrap, n)`` indices.
    n_bootstrap : int
        Number of replicates.

    Returns
    -------
    numpy.ndarray
        ``(n_bootstrap,)`` replicates; all NaN (no interval, and no draw) when fewer than two values can be
        resampled.
    """
    values = np.asarray(values)
    if values.size < 2:
        return np.full(n_bootstrap, np.nan)
    return statistic(values[rng.integers(0, values.size, (n_bootstrap, values.size))], axis=1)
