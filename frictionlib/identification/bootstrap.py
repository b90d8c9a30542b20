"""Bootstrap summaries: an estimate with its bootstrap standard deviation and percentile interval."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["Estimate", "estimate_table"]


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

