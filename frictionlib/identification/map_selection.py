"""Which static map the sliding points can carry: speed levels, the direction models, Stribeck or not.

The points are the levels ``y = F*sign(v)`` of sliding points at speeds
``s = |v|`` in direction ``d``
(:class:`~frictionlib.identification.static_maps.SlidingPoints`).

Speed levels (:func:`speed_levels`). Points whose speeds lie within
``speed_tolerance`` of the first (slowest) point of their level form one
*speed level*, so the scatter of the measured speeds about one commanded
speed counts once. A slope (viscous coefficient) needs two levels, a Stribeck
map ``stribeck_min_levels``.

Direction models (:func:`direction_models`), Coulomb + viscous fitted by
least squares, nested:

- ``"symmetric"``: ``y = Fc + sigma2 s`` for both directions;
- ``"offset"``: ``y = Fc_d + sigma2 s``, one slope and a Coulomb level per
  direction (a constant force offset ``(Fc+ - Fc-)/2``, e.g. gravity on an
  inclined axis, which leaves the slope alone);
- ``"slopes"``: ``y = Fc_d + sigma2_d s``, each direction its own line.

A slope column is in a model only where its points hold two speed levels.
The richer model is chosen when the F-test of the residual sums of squares
(:func:`f_test`) rejects the simpler one at ``selection_level``: first
``"offset"`` against ``"symmetric"``, then ``"slopes"`` against the model
chosen so far.

Stribeck (:func:`stribeck_candidate`). In each group of the chosen model
(pooled, or per direction), the Stribeck map
``Fc + (Fs - Fc) exp(-(s/Vs)^delta) + sigma2 s`` (``delta`` fixed) is fitted
only where the points hold at least ``stribeck_min_levels`` speed levels,
spanning a ratio (fastest over slowest level) of at least
``stribeck_min_speed_ratio``, with at least ``stribeck_min_points`` points,
under the constraints ``Fs >= Fc >= 0``, ``sigma2 >= 0`` and
``Vs`` in the points' speed range (:func:`fit_stribeck_constrained`: the map
is linear in ``Fc, Fs - Fc, sigma2``, solved by non-negative least squares
for each ``Vs`` of a log grid, refined by a bounded search), so the map
opposes the motion at every speed. It is taken when the F-test accepts it
against the group's Coulomb + viscous line (4 against 2 parameters). The
F-test's usual conditions do not hold exactly here (``Vs`` is not identified
under the simpler model, the points of one stroke are correlated): it is a
stated, conservative rule, not an exact probability.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar, nnls
from scipy.stats import f as f_distribution

#: points of the log grid of Stribeck velocities
STRIBECK_GRID = 60
#: the direction models, simplest first
DIRECTION_MODELS = ("symmetric", "offset", "slopes")


def speed_levels(speed_abs, tolerance: float) -> np.ndarray:
    """The speed level (0, 1, ... from the slowest) of every point (module docstring)."""
    s = np.asarray(speed_abs, dtype=float)
    order = np.argsort(s, kind="stable")
    labels = np.empty(s.size, dtype=int)
    level, first = -1, None
    for i in order:
        if first is None or s[i] > (1.0 + tolerance) * first:
            level, first = level + 1, s[i]
        labels[i] = level
    return labels


def n_levels(speed_abs, tolerance: float) -> int:
    return int(speed_levels(speed_abs, tolerance).max()) + 1 if np.size(speed_abs) else 0


def level_speeds(speed_abs, tolerance: float) -> np.ndarray:
    """The mean speed of every speed level, slowest first."""
    s = np.asarray(speed_abs, dtype=float)
    labels = speed_levels(s, tolerance)
    return np.array([s[labels == k].mean() for k in range(labels.max() + 1)])


def f_test(rss_small: float, p_small: int, rss_large: float, p_large: int, n: int) -> tuple[float, float]:
    """``(F, p)`` of the F-test of a model with ``p_large`` parameters against one nested in it with
    ``p_small``, on ``n`` points; ``(nan, 1)`` when it cannot be formed (no extra parameter or no residual
    degree of freedom); for an exact fit of the larger model, ``(inf, 0)`` if the smaller leaves a residual."""
    df1, df2 = p_large - p_small, n - p_large
    if df1 <= 0 or df2 <= 0:
        return float("nan"), 1.0
    scale = max(rss_small, 1e-300)
    if rss_large <= 1e-24 * scale:
        return (float("inf"), 0.0) if rss_small > 1e-24 * scale else (float("nan"), 1.0)
    F = max(rss_small - rss_large, 0.0) / df1 / (rss_large / df2)
    return float(F), float(f_distribution.sf(F, df1, df2))


# ---------------------------------------------------------------------------------------------
# Coulomb + viscous: the direction models

def _design(model: str, sign: np.ndarray, s: np.ndarray, levels_ok: dict) -> tuple[np.ndarray, list[str]]:
    up, down = (sign > 0).astype(float), (sign < 0).astype(float)
    cols, names = [], []
    if model == "symmetric":
        cols, names = [np.ones_like(s)], ["Fc"]
        if levels_ok["pooled"]:
            cols.append(s)
            names.append("sigma2")
        return np.column_stack(cols), names
    for d, ind in (("+", up), ("-", down)):
        if ind.any():
            cols.append(ind)
            names.append(f"Fc{d}")
    if model == "offset":
        if levels_ok["+"] or levels_ok["-"]:
            cols.append(s)
            names.append("sigma2")
    else:
        for d, ind in (("+", up), ("-", down)):
            if ind.any() and levels_ok[d]:
                cols.append(ind * s)
                names.append(f"sigma2{d}")
    return np.column_stack(cols), names


def fit_direction_model(model: str, sign, s, y, levels_ok: dict) -> tuple[dict, float, int]:
    """``(coefficients, rss, n_parameters)`` of one direction model by least squares."""
    X, names = _design(model, sign, s, levels_ok)
    if all(name.startswith("Fc") for name in names):       # no slope: each level is its points' mean
        coef = np.array([y[X[:, j] > 0].mean() for j in range(X.shape[1])])
    else:
        coef = np.linalg.lstsq(X, y, rcond=None)[0]
    r = y - X @ coef
    return dict(zip(names, map(float, coef))), float(r @ r), X.shape[1]


def per_direction(model: str, coef: dict) -> dict:
    """``{"+": (Fc, sigma2), "-": (Fc, sigma2)}`` of a fitted direction model (sigma2 NaN where not identified)."""
    out = {}
    for d in ("+", "-"):
        if model == "symmetric":
            out[d] = (coef["Fc"], coef.get("sigma2", np.nan))
        elif f"Fc{d}" in coef:
            slope = coef.get("sigma2", np.nan) if model == "offset" else coef.get(f"sigma2{d}", np.nan)
            out[d] = (coef[f"Fc{d}"], slope)
    return out


def levels_identified(sign, s, tolerance: float) -> dict:
    """Per group ("+", "-", "pooled"): do its points hold at least two speed levels?"""
    out = {"pooled": n_levels(s, tolerance) >= 2}
    for d, name in ((1, "+"), (-1, "-")):
        out[name] = n_levels(s[sign == d], tolerance) >= 2
    return out


def direction_models(sign, s, y, tolerance: float, level: float) -> tuple[str, pd.DataFrame, str]:
    """The chosen direction model, the table of the candidates (parameters, residual sum of squares, F, p
    against the model it was tested against) and the reason, in words (module docstring)."""
    sign, s, y = np.asarray(sign), np.asarray(s, dtype=float), np.asarray(y, dtype=float)
    ok = levels_identified(sign, s, tolerance)
    both = bool(np.any(sign > 0) and np.any(sign < 0))
    fits = {m: fit_direction_model(m, sign, s, y, ok) for m in (DIRECTION_MODELS if both else DIRECTION_MODELS[:1])}
    rows = [{"model": "symmetric", "parameters": fits["symmetric"][2], "rss": fits["symmetric"][1],
             "tested against": "", "F": np.nan, "p": np.nan}]
    if not both:
        return "symmetric", pd.DataFrame(rows), "one direction only: one map"
    chosen, why = "symmetric", []
    for model in ("offset", "slopes"):
        base = chosen
        (_, rss0, p0), (_, rss1, p1) = fits[base], fits[model]
        F, p = f_test(rss0, p0, rss1, p1, y.size)
        rows.append({"model": model, "parameters": p1, "rss": rss1, "tested against": base, "F": F, "p": p})
        if model == "slopes" and p1 == fits["offset"][2]:
            why.append("'slopes' adds no slope to 'offset' that the speed levels identify")
            continue
        if model == "offset" and p1 == p0 and ok["pooled"] and not (ok["+"] or ok["-"]):
            why.append("an offset and a slope are confounded: each direction holds one speed level, the "
                       "directions at different speeds; the symmetric line is kept and its slope may hold an offset "
                       "(record both directions at two speeds to tell them apart)")
            continue
        if p1 <= p0:
            why.append(f"{model!r} adds no parameter the speed levels identify")
        elif y.size <= p1:
            why.append(f"{model!r} cannot be tested against {base!r}: {y.size} sliding points for {p1} parameters")
        elif p < level:
            why.append(f"{model!r} against {base!r}: F = {F:.3g}, p = {p:.2g} < selection_level {level:g}")
            chosen = model
        else:
            why.append(f"{model!r} against {base!r}: F = {F:.3g}, p = {p:.2g} >= selection_level {level:g}, "
                       "not accepted")
    table = pd.DataFrame(rows).astype({"model": object, "tested against": object})
    return chosen, table, "; ".join(why)


# ---------------------------------------------------------------------------------------------
# Stribeck

def _stribeck_solve(s, y, vs, delta):
    e = np.exp(-(s / vs) ** delta)
    X = np.column_stack([np.ones_like(s), e, s])      # Fc, Fs - Fc, sigma2: all >= 0
    coef, rnorm = nnls(X, y)
    return rnorm * rnorm, coef


def fit_stribeck_constrained(speed_abs, level, delta: float) -> tuple[np.ndarray, float]:
    """``((Fc, Fs, Vs, sigma2), rss)`` of the Stribeck map under ``Fs >= Fc >= 0``, ``sigma2 >= 0`` and ``Vs``
    between half the slowest and the fastest speed (module docstring)."""
    s = np.asarray(speed_abs, dtype=float)
    y = np.asarray(level, dtype=float)
    grid = np.geomspace(0.5 * s.min(), s.max(), STRIBECK_GRID)
    cost = np.array([_stribeck_solve(s, y, vs, delta)[0] for vs in grid])
    j = int(np.argmin(cost))
    lo, hi = np.log(grid[max(j - 1, 0)]), np.log(grid[min(j + 1, grid.size - 1)])
    vs = float(grid[j])
    if hi > lo:
        best = minimize_scalar(lambda q: _stribeck_solve(s, y, np.exp(q), delta)[0], bounds=(lo, hi),
                               method="bounded", options={"xatol": 1e-6})
        if best.fun <= cost[j]:
            vs = float(np.exp(best.x))
    rss, (fc, dfs, sigma2) = _stribeck_solve(s, y, vs, delta)
    return np.array([fc, fc + dfs, vs, sigma2]), float(rss)


def stribeck_candidate(s, y, settings) -> tuple[np.ndarray | None, str]:
    """``(parameters, reason)``: the constrained Stribeck map of one group's points if the data resolve it and
    the F-test accepts it against Coulomb + viscous, else ``None``; the reason says which, in words."""
    s, y = np.asarray(s, dtype=float), np.asarray(y, dtype=float)
    centres = level_speeds(s, settings.speed_tolerance)
    ratio = float(centres.max() / centres.min())
    n_lev = centres.size
    if s.size < settings.stribeck_min_points:
        return None, f"{s.size} sliding points, fewer than stribeck_min_points {settings.stribeck_min_points}"
    if n_lev < settings.stribeck_min_levels:
        return None, (f"the sliding speeds form {n_lev} speed level(s) (within speed_tolerance "
                      f"{settings.speed_tolerance:g}), fewer than stribeck_min_levels {settings.stribeck_min_levels}; "
                      f"the speeds span a ratio of {ratio:.3g}")
    if ratio < settings.stribeck_min_speed_ratio:
        return None, (f"the sliding speeds span a ratio of {ratio:.3g} (fastest over slowest speed level), below "
                      f"stribeck_min_speed_ratio {settings.stribeck_min_speed_ratio:g}")
    X = np.column_stack([np.ones_like(s), s])
    coef = np.linalg.lstsq(X, y, rcond=None)[0]
    r = y - X @ coef
    params, rss = fit_stribeck_constrained(s, y, settings.stribeck_delta)
    F, p = f_test(float(r @ r), 2, rss, 4, s.size)
    if not p < settings.selection_level or not params[1] > params[0]:
        return None, (f"the Stribeck map does not improve on Coulomb + viscous enough: F = {F:.3g}, p = {p:.2g} >= "
                      f"selection_level {settings.selection_level:g} ({n_lev} speed levels, ratio {ratio:.3g})")
    return params, (f"Stribeck accepted: F = {F:.3g}, p = {p:.2g} < selection_level {settings.selection_level:g} "
                    f"({n_lev} speed levels, ratio {ratio:.3g}; Fs >= Fc >= 0, sigma2 >= 0)")


__all__ = ["DIRECTION_MODELS", "direction_models", "f_test", "fit_direction_model", "fit_stribeck_constrained",
           "level_speeds", "levels_identified", "n_levels", "per_direction", "speed_levels", "stribeck_candidate"]
