"""What the friction experiments of chapter 2 share: the plant check, derived population seeds, paths."""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.friction.asperity import AsperityParams
from frictionlib.validation import as_finite_array, instance, positive, positive_int

__all__ = ["check_plant", "population_seeds", "piecewise_path", "PARAMETERS", "parameter_table"]


def check_plant(params) -> AsperityParams:
    """``params`` must be the asperity plant's :class:`AsperityParams` (``config.plant`` when ``setup.json``
    names the asperity plant, or a variant of it): chapter 2 studies that model itself."""
    return instance("params", params, AsperityParams)


def population_seeds(params: AsperityParams, n: int) -> np.ndarray:
    """``n`` population seeds derived from the plant's seed: ``seed, seed+1, ...`` (every one a valid seed)."""
    params = check_plant(params)
    return params.seed + np.arange(positive_int("n", n))


def piecewise_path(corners, step: float) -> np.ndarray:
    """Positions along straight segments through ``corners`` (m), about ``step`` apart.

    Every corner is a sample, so reversal points are hit exactly.
    """
    corners = as_finite_array("corners", corners, ndim=1)
    step = positive("step", step)
    parts = [corners[:1]]
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(np.ceil(abs(b - a) / step - 1e-9)))
        parts.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(parts)


#: the plant's parameters as the reader reads them: field -> (symbol, unit, meaning)
PARAMETERS = {
    "n_junctions": ("$N$", "–", "number of junction slots"),
    "stiffness_total": ("$k_\\Sigma$", "N/m", "expected sum of the junction stiffnesses"),
    "stiffness_cv": ("$c_k$", "–", "coefficient of variation of $k_i$ (lognormal)"),
    "yield_deflection_min": ("$D_{min}$", "µm", "smallest fresh elastic limit (uniform)"),
    "yield_deflection_max": ("$D_{max}$", "µm", "largest fresh elastic limit"),
    "strength_gain": ("$\\beta$", "–", "strength gained by a fully aged contact"),
    "aging_time": ("$\\tau$", "s", "age at half the gain"),
    "contact_size": ("$L$", "µm", "mean net plastic slip to rupture"),
    "contact_size_spread": ("$s_L$", "–", "$L_i$ uniform in $L(1 \\pm s_L)$"),
    "gap_mean": ("$G$", "µm", "mean travel to re-formation (exponential)"),
    "sigma2": ("$\\sigma_2$", "N s/m", "viscous coefficient"),
    "initial_age": ("$a_0$", "s", "age of the virgin contacts"),
    "seed": ("–", "–", "seed of the junction population"),
}


def parameter_table(params: AsperityParams) -> pd.DataFrame:
    """The plant's parameters: symbol, meaning, value (lengths in µm), unit."""
    params = check_plant(params)
    rows = []
    for name, (symbol, unit, meaning) in PARAMETERS.items():
        value = float(getattr(params, name)) * (1e6 if unit == "µm" else 1.0)
        rows.append({"symbol": symbol, "meaning": meaning, "value": value, "unit": unit})
    return pd.DataFrame(rows).astype({"symbol": object, "meaning": object, "unit": object})
