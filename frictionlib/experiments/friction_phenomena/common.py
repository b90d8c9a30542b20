"""What the friction experiments of chapter 2 share: the plant check, derived population seeds, paths."""
from __future__ import annotations

import numpy as np

from ...friction.asperity import PLANT_FILE, AsperityParams
from ...validation import as_finite_array, instance, positive, positive_int


def check_plant(params) -> AsperityParams:
    """``params`` must be the plant's :class:`AsperityParams` (``config.plant``, or a variant of it)."""
    return instance("params", params, AsperityParams)


def plant_params(params: AsperityParams | None = None) -> AsperityParams:
    """Deprecated: ``params``, or the plant read from ``data/plant_asperity.json`` when it is None.

    Kept importable for the chapters that have not moved to the explicit
    configuration yet; new code passes ``config.plant``
    (:class:`frictionlib.config.BookConfig`) and never reads ``data/`` itself.
    """
    return AsperityParams.load(PLANT_FILE) if params is None else check_plant(params)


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
