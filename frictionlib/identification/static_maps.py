"""Static friction maps from sliding points: Coulomb + viscous and Stribeck, per direction where the data show it.

A *sliding point* is the mean speed and mean friction of one steady stretch:
a sliding segment of a record (:meth:`SlidingPoints.from_segmentation`) or one
constant-speed run (:meth:`SlidingPoints.from_runs`, e.g. a screw drive's
steady-state folder). Each point belongs to a *cluster* (the stroke or run it
came from), the unit every bootstrap here resamples, with replacement and
within each direction; with a single cluster in a direction there is nothing
to resample and the intervals are NaN.

Maps (:func:`fit_static_maps`), fitted to the level ``F*sign(v)`` against
``|v|``:

- **Coulomb + viscous** ``Fc + sigma2*|v|``, per direction and pooled over both,
  by least squares. When a direction's points do not span a speed ratio of at
  least ``1 + speed_tolerance`` (one speed level), only ``Fc`` (their mean) is
  identified and ``sigma2`` is reported as NaN (0 in the map).
- **Asymmetry test**: the maps are taken per direction when the bootstrap
  percentile interval (level ``confidence``) of ``Fc+ - Fc-``, or of
  ``sigma2+ - sigma2-`` when both are identified, excludes 0; otherwise
  (also when there is no interval) the pooled map is used.
- **Stribeck** ``Fc + (Fs - Fc) exp(-(|v|/Vs)^delta) + sigma2*|v|`` with the
  exponent ``delta`` fixed (``stribeck_delta``, 2 by default: with a dozen
  points per direction a free exponent is not identified), fitted by
  :func:`fit_stribeck_map` (variable projection: fast and stable enough to be
  refitted in every bootstrap replicate, which
  :func:`~frictionlib.identification.gms_fit.fit_steady_sliding`, made for
  noise-free simulated curves, is not), for each
  direction (asymmetric) or pooled, only where the points span a speed ratio
  of at least ``stribeck_min_speed_ratio`` with at least ``stribeck_min_points``
  points; otherwise it is not identifiable from the data and the reason is kept.

:meth:`StaticMaps.curve` is the selected map (Stribeck where fitted, else
Coulomb + viscous; per direction if asymmetric), odd in the sense that
``curve(v)`` has the sign of ``v``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from ..validation import as_finite_array, instance
from .records import RecordSettings, Segmentation, check_settings
from .smc_variables import Estimate

DIRECTIONS = {1: "+", -1: "-"}
GROUP_DIRECTION = {"+": 1, "-": -1, "pooled": None}
STRIBECK_NAMES = ("Fc", "Fs", "Vs", "sigma2")
#: bootstrap stream id (with the caller's seed) of the maps
MAPS_STREAM = 2
#: points of the log grid of Stribeck velocities searched by :func:`fit_stribeck_map`
STRIBECK_GRID = 60


@dataclass(frozen=True, eq=False)
class SlidingPoints:
    """Per sliding point: signed ``speed``, signed mean ``force``, its ``spread`` (std), ``n_samples`` and
    ``cluster`` (stroke or run index); ``speed_unit``/``force_unit`` label the tables."""

    speed: np.ndarray
    force: np.ndarray
    spread: np.ndarray
    n_samples: np.ndarray
    cluster: np.ndarray
    speed_unit: str = "m/s"
    force_unit: str = "N"

    def __post_init__(self):
        speed = as_finite_array("speed", self.speed, ndim=1)
        if speed.size == 0 or np.any(speed == 0):
            raise ValueError("speed must hold at least one point, all non-zero")
        for name in ("force", "spread", "n_samples", "cluster"):
            arr = as_finite_array(name, getattr(self, name), ndim=1)
            if arr.shape != speed.shape:
                raise ValueError(f"{name} must have the shape of speed {speed.shape}, got {arr.shape}")
            object.__setattr__(self, name, arr.astype(int) if name in ("n_samples", "cluster") else arr)
        object.__setattr__(self, "speed", speed)

    @classmethod
    def from_segmentation(cls, seg: Segmentation, speed_unit: str = "m/s", force_unit: str = "N") -> "SlidingPoints":
        """One point per sliding segment of a record, clustered by stroke."""
        if len(seg.sliding) == 0:
            raise ValueError("the segmentation has no sliding segment")
        rows = [(seg.velocity[a:b].mean(), seg.friction[a:b].mean(), seg.friction[a:b].std(), b - a, k)
                for a, b, k in zip(seg.sliding["start"], seg.sliding["stop"], seg.sliding["stroke"])]
        speed, force, spread, n, cluster = map(np.array, zip(*rows))
        return cls(speed, force, spread, n, cluster, speed_unit, force_unit)

    @classmethod
    def from_runs(cls, velocity_runs, force_runs, speed_unit: str = "m/s", force_unit: str = "N") -> "SlidingPoints":
        """One point per constant-speed run (lists of 1-D arrays of velocity and friction), clustered by run."""
        velocity_runs, force_runs = list(velocity_runs), list(force_runs)
        if len(velocity_runs) != len(force_runs) or not velocity_runs:
            raise ValueError(f"velocity_runs ({len(velocity_runs)}) and force_runs ({len(force_runs)}) must be "
                             "non-empty lists of one length")
        rows = []
        for i, (v, f) in enumerate(zip(velocity_runs, force_runs)):
            v = as_finite_array(f"velocity_runs[{i}]", v, ndim=1)
            f = as_finite_array(f"force_runs[{i}]", f, ndim=1)
            if v.shape != f.shape or v.size < 2:
                raise ValueError(f"run {i}: velocity {v.shape} and force {f.shape} must have one length >= 2")
            rows.append((v.mean(), f.mean(), f.std(), v.size, i))
        speed, force, spread, n, cluster = map(np.array, zip(*rows))
        return cls(speed, force, spread, n, cluster, speed_unit, force_unit)

    def table(self) -> pd.DataFrame:
        return pd.DataFrame({"cluster": self.cluster, "direction": np.sign(self.speed).astype(int),
                             f"speed [{self.speed_unit}]": self.speed, f"friction [{self.force_unit}]": self.force,
                             f"spread [{self.force_unit}]": self.spread, "n_samples": self.n_samples})


def _line_fit(speed_abs: np.ndarray, level: np.ndarray, min_ratio: float) -> tuple[float, float]:
    """(Fc, sigma2) of ``level = Fc + sigma2*|v|``; sigma2 NaN when the speeds do not span ``min_ratio``."""
    if speed_abs.max() < min_ratio * speed_abs.min():
        return float(level.mean()), float("nan")
    X = np.column_stack([np.ones_like(speed_abs), speed_abs])
    fc, s2 = np.linalg.lstsq(X, level, rcond=None)[0]
    return float(fc), float(s2)


def _stribeck_reason(speed_abs: np.ndarray, settings: RecordSettings) -> str | None:
    ratio = speed_abs.max() / speed_abs.min()
    if speed_abs.size < settings.stribeck_min_points:
        return f"{speed_abs.size} sliding points, fewer than stribeck_min_points {settings.stribeck_min_points}"
    if ratio < settings.stribeck_min_speed_ratio:
        return (f"the sliding speeds span a ratio of {ratio:.3g}, below stribeck_min_speed_ratio "
                f"{settings.stribeck_min_speed_ratio:g}")
    return None


def fit_stribeck_map(speed_abs, level, delta: float) -> np.ndarray:
    """``(Fc, Fs, Vs, sigma2)`` of ``level = Fc + (Fs - Fc) exp(-(|v|/Vs)^delta) + sigma2 |v|`` with ``delta`` fixed.

    Variable projection: for a given ``Vs`` the map is linear in ``(Fc, Fs, sigma2)``, solved by least
    squares; ``Vs`` minimises the residual sum of squares over a log grid from half the slowest to the
    fastest speed, refined by a bounded scalar search around the best grid point. NaN when the speeds do
    not identify the three linear coefficients.
    """
    s = np.asarray(speed_abs, dtype=float)
    y = np.asarray(level, dtype=float)
    if np.unique(s).size < 4:
        return np.full(4, np.nan)

    def solve(vs):
        e = np.exp(-(s / vs) ** delta)
        X = np.column_stack([1.0 - e, e, s])          # coefficients Fc, Fs, sigma2
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        r = y - X @ coef
        return float(r @ r), coef

    grid = np.geomspace(0.5 * s.min(), s.max(), STRIBECK_GRID)
    cost = np.array([solve(vs)[0] for vs in grid])
    j = int(np.argmin(cost))
    lo, hi = np.log(grid[max(j - 1, 0)]), np.log(grid[min(j + 1, grid.size - 1)])
    if hi > lo:
        best = minimize_scalar(lambda q: solve(np.exp(q))[0], bounds=(lo, hi), method="bounded",
                               options={"xatol": 1e-6})
        vs = float(np.exp(best.x)) if best.fun <= cost[j] else float(grid[j])
    else:
        vs = float(grid[j])
    fc, fs, sigma2 = solve(vs)[1]
    return np.array([fc, fs, vs, sigma2])


@dataclass(frozen=True, eq=False)
class StaticMaps:
    """Fitted static maps (module docstring). Per group ``"+"``, ``"-"`` and ``"pooled"``:

    coulomb_viscous : group -> {"Fc": Estimate, "sigma2": Estimate}
    stribeck : group -> {name: Estimate} for the groups where the Stribeck map was fitted
    stribeck_reasons : group -> why the Stribeck map was not fitted
    asymmetric : the outcome of the asymmetry test; asymmetry : {"dFc": Estimate, "dsigma2": Estimate}
    points : the :class:`SlidingPoints`
    """

    coulomb_viscous: dict
    stribeck: dict
    stribeck_reasons: dict
    asymmetric: bool
    asymmetry: dict
    points: SlidingPoints
    stribeck_delta: float

    def groups(self) -> list[str]:
        """The groups the selected map uses: the directions present if asymmetric, else pooled."""
        if not self.asymmetric:
            return ["pooled"]
        return [DIRECTIONS[d] for d in (1, -1) if d in np.sign(self.points.speed)]

    def _group_of(self, direction: int) -> str:
        return DIRECTIONS[direction] if self.asymmetric else "pooled"

    def level(self, speed_abs, group: str) -> np.ndarray:
        """The selected map's level ``|F|`` at speeds ``|v|`` for one group."""
        s = np.abs(np.asarray(speed_abs, dtype=float))
        if group in self.stribeck:
            p = {k: e.value for k, e in self.stribeck[group].items()}
            return p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-(s / p["Vs"]) ** self.stribeck_delta) + p["sigma2"] * s
        cv = self.coulomb_viscous[group]
        sigma2 = cv["sigma2"].value if np.isfinite(cv["sigma2"].value) else 0.0
        return cv["Fc"].value + sigma2 * s

    def curve(self, v) -> np.ndarray:
        """The selected map ``F(v)`` (0 at ``v = 0``)."""
        v = np.asarray(v, dtype=float)
        out = np.zeros_like(v)
        for d in (1, -1):
            sel = np.sign(v) == d
            if np.any(sel):
                group = self._group_of(d)
                if group not in self.coulomb_viscous:        # a direction without sliding points
                    group = "pooled"
                out[sel] = d * self.level(v[sel], group)
        return out

    def residuals(self) -> np.ndarray:
        """Point force minus the selected map at the point's speed."""
        return self.points.force - self.curve(self.points.speed)

    def table(self) -> pd.DataFrame:
        """Every map parameter with its bootstrap std and interval, and the asymmetry test."""
        su, fu = self.points.speed_unit, self.points.force_unit
        units = {"Fc": fu, "Fs": fu, "Vs": su, "delta": "-", "sigma2": f"{fu}/({su})", "dFc": fu,
                 "dsigma2": f"{fu}/({su})"}
        rows = []
        for group, params in self.coulomb_viscous.items():
            for name, e in params.items():
                rows.append(("Coulomb + viscous", group, name, e))
        for group, params in self.stribeck.items():
            for name, e in params.items():
                rows.append(("Stribeck", group, name, e))
        for name, e in self.asymmetry.items():
            rows.append(("asymmetry (+ minus -)", "both", name, e))
        table = pd.DataFrame([{"map": m, "direction": g, "parameter": n, "value": e.value, "bootstrap std": e.std,
                               "ci low": e.ci_low, "ci high": e.ci_high, "unit": units[n]} for m, g, n, e in rows])
        return table.astype({c: object for c in ("map", "direction", "parameter", "unit")})


def _excludes_zero(e: Estimate) -> bool:
    """The interval exists and excludes 0."""
    return bool(np.isfinite(e.ci_low) and np.isfinite(e.ci_high) and not e.ci_low <= 0.0 <= e.ci_high)


def fit_static_maps(points: SlidingPoints, settings: RecordSettings | None = None) -> StaticMaps:
    """Fit the static maps to sliding points, with cluster-bootstrap intervals (module docstring)."""
    settings = check_settings(settings)
    instance("points", points, SlidingPoints)
    sign = np.sign(points.speed).astype(int)
    level, speed_abs = points.force * sign, np.abs(points.speed)
    min_ratio = 1.0 + settings.speed_tolerance
    present = [d for d in (1, -1) if np.any(sign == d)]
    groups = {DIRECTIONS[d]: np.flatnonzero(sign == d) for d in present}
    groups["pooled"] = np.arange(points.speed.size)
    # cluster bootstrap within each direction: replicate b uses indices boot_index[b]
    rng = np.random.default_rng((settings.bootstrap_seed, MAPS_STREAM))
    boot_index = []
    for _ in range(settings.n_bootstrap):
        picked = []
        for d in present:
            clusters = np.unique(points.cluster[sign == d])
            for c in rng.choice(clusters, clusters.size):
                picked.append(np.flatnonzero((points.cluster == c) & (sign == d)))
        boot_index.append(np.concatenate(picked))

    def members(name: str, b: int | None) -> np.ndarray:
        """Indices of a group's points on the data (``b=None``) or in bootstrap replicate ``b``."""
        if b is None:
            return groups[name]
        idx = boot_index[b]
        d = GROUP_DIRECTION[name]
        return idx if d is None else idx[sign[idx] == d]

    lines = {name: np.array(_line_fit(speed_abs[members(name, None)], level[members(name, None)], min_ratio))
             for name in groups}
    line_reps = {name: np.array([_line_fit(speed_abs[members(name, b)], level[members(name, b)], min_ratio)
                                 for b in range(settings.n_bootstrap)]) for name in groups}
    for name in groups:                       # one cluster in a direction: nothing to resample, no interval
        if any(np.unique(points.cluster[sign == d]).size < 2 for d in present
               if GROUP_DIRECTION[name] in (None, d)):
            line_reps[name][:] = np.nan
    conf = settings.confidence
    coulomb_viscous = {name: {"Fc": Estimate.from_replicates(lines[name][0], line_reps[name][:, 0], conf),
                              "sigma2": Estimate.from_replicates(lines[name][1], line_reps[name][:, 1], conf)}
                       for name in groups}
    asymmetry, asymmetric = {}, False
    if len(present) == 2:
        d_fc = Estimate.from_replicates(lines["+"][0] - lines["-"][0], line_reps["+"][:, 0] - line_reps["-"][:, 0],
                                        conf)
        asymmetry["dFc"] = d_fc
        asymmetric = _excludes_zero(d_fc)
        if np.isfinite(lines["+"][1]) and np.isfinite(lines["-"][1]):
            d_s2 = Estimate.from_replicates(lines["+"][1] - lines["-"][1],
                                            line_reps["+"][:, 1] - line_reps["-"][:, 1], conf)
            asymmetry["dsigma2"] = d_s2
            asymmetric = asymmetric or _excludes_zero(d_s2)
    selected = [DIRECTIONS[d] for d in present] if asymmetric else ["pooled"]
    stribeck, reasons = {}, {}
    for name in selected:
        idx = groups[name]
        reason = _stribeck_reason(speed_abs[idx], settings)
        if reason is not None:
            reasons[name] = reason
            continue
        delta = settings.stribeck_delta
        value = fit_stribeck_map(speed_abs[idx], level[idx], delta)
        reps = [fit_stribeck_map(speed_abs[members(name, b)], level[members(name, b)], delta)
                for b in range(settings.n_bootstrap)]
        reps = np.array(reps)
        stribeck[name] = {k: Estimate.from_replicates(value[i], reps[:, i], conf) for i, k in enumerate(STRIBECK_NAMES)}
    return StaticMaps(coulomb_viscous=coulomb_viscous, stribeck=stribeck, stribeck_reasons=reasons,
                      asymmetric=asymmetric, asymmetry=asymmetry, points=points,
                      stribeck_delta=settings.stribeck_delta)
