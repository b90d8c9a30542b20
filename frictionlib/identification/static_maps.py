"""Static friction maps from sliding points: Coulomb + viscous and Stribeck, per direction where the data show it.

A *sliding point* is the mean speed and mean friction of one steady stretch:
a sliding segment of a record (:meth:`SlidingPoints.from_segmentation`) or one
constant-speed run (:meth:`SlidingPoints.from_runs`, e.g. a screw drive's
steady-state folder). Each point belongs to a *cluster* (the stroke or run it
came from), the unit every bootstrap here resamples, with replacement and
within each direction; with a single cluster in a direction there is nothing
to resample and the intervals are NaN.

Maps (:func:`fit_static_maps`), fitted to the level ``F*sign(v)`` against
``|v|``; which map the data carry is chosen by
:mod:`~frictionlib.identification.map_selection` (speed levels, F-tests):

- **Coulomb + viscous** ``Fc + sigma2*|v|``: the direction model
  ``"symmetric"`` (one line, the group ``"pooled"``), ``"offset"`` (a shared
  slope and a Coulomb level per direction) or ``"slopes"`` (a line per
  direction), chosen by F-tests. ``coulomb_viscous`` holds the pooled line
  and, per direction, the line of the per-direction model (``"slopes"`` if
  chosen, else ``"offset"``). Where a group's points hold one speed level,
  only ``Fc`` is identified and ``sigma2`` is NaN (0 in the map).
  ``asymmetric`` is True when the chosen model is not ``"symmetric"``;
  ``asymmetry`` holds ``Fc+ - Fc-`` (and ``sigma2+ - sigma2-`` for
  ``"slopes"``) of the per-direction model.
  The bootstrap refits the chosen models in every replicate; a replicate
  that loses a speed level a slope needs gives no value (the interval comes
  from the others).
- **Stribeck** ``Fc + (Fs - Fc) exp(-(|v|/Vs)^delta) + sigma2*|v|`` with the
  exponent ``delta`` fixed (``stribeck_delta``, 2 by default: with a dozen
  points per direction a free exponent is not identified), fitted in each
  group of the chosen model under ``Fs >= Fc >= 0`` and ``sigma2 >= 0``, and
  kept only where the speed levels resolve it and the F-test accepts it;
  otherwise the reason is kept (``stribeck_reasons``).

:meth:`StaticMaps.curve` is the selected map (Stribeck where fitted, else
Coulomb + viscous; per direction if asymmetric), odd in the sense that
``curve(v)`` has the sign of ``v``; a level below 0 (a line extrapolated
beyond its points) is held at 0, so the map never pushes along the motion.
:meth:`StaticMaps.explanation` says which map was chosen and why.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from ..validation import as_finite_array, instance
from . import map_selection as ms
from .records import RecordSettings, Segmentation, check_settings
from .bootstrap import Estimate

DIRECTIONS = {1: "+", -1: "-"}
GROUP_DIRECTION = {"+": 1, "-": -1, "pooled": None}
STRIBECK_NAMES = ("Fc", "Fs", "Vs", "sigma2")
#: bootstrap stream id (with the caller's seed) of the maps
MAPS_STREAM = 2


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
            if name in ("n_samples", "cluster") and np.any(arr != np.round(arr)):
                raise ValueError(f"{name} must hold whole numbers, got {arr[arr != np.round(arr)][:3]}")
            if name in ("spread", "cluster") and np.any(arr < 0):
                raise ValueError(f"{name} must be >= 0, got {arr.min():g}")
            if name == "n_samples" and np.any(arr < 1):
                raise ValueError(f"n_samples must be >= 1 (samples behind each point), got {arr.min():g}")
            object.__setattr__(self, name, arr.astype(int) if name in ("n_samples", "cluster") else arr)
        object.__setattr__(self, "speed", speed)

    @property
    def viscous_unit(self) -> str:
        """The unit of a viscous coefficient, written as the GMS and LuGre tables write it ("N s/m")."""
        position = self.speed_unit[:-2] if self.speed_unit.endswith("/s") else f"({self.speed_unit}) s"
        return f"{self.force_unit} s/{position}"

    @classmethod
    def from_segmentation(cls, seg: Segmentation, speed_unit: str = "m/s", force_unit: str = "N") -> "SlidingPoints":
        """One point per sliding segment of a record, clustered by stroke."""
        if len(seg.sliding) == 0:
            raise ValueError("the segmentation has no sliding segment")
        rows = [(seg.velocity[a:b].mean(), seg.friction[a:b].mean(), seg.friction[a:b].std(), b - a, k)
                for a, b, k in zip(seg.sliding["start"], seg.sliding["stop"], seg.sliding["stroke"])]
        speed, force, spread, n, cluster = map(np.array, zip(*rows))
        _check_summaries("the record's sliding segments", speed, force, spread)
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
            with np.errstate(over="ignore", invalid="ignore"):
                rows.append((v.mean(), f.mean(), f.std(), v.size, i))
        speed, force, spread, n, cluster = map(np.array, zip(*rows))
        _check_summaries("velocity_runs and force_runs", speed, force, spread)
        return cls(speed, force, spread, n, cluster, speed_unit, force_unit)

    def table(self) -> pd.DataFrame:
        return pd.DataFrame({"cluster": self.cluster, "direction": np.sign(self.speed).astype(int),
                             f"speed [{self.speed_unit}]": self.speed, f"friction [{self.force_unit}]": self.force,
                             f"spread [{self.force_unit}]": self.spread, "n_samples": self.n_samples})


def _check_summaries(what: str, speed, force, spread) -> None:
    """Refuse means and spreads that overflow (values beyond the float range: a unit or scale is wrong)."""
    with np.errstate(all="ignore"):
        bad = ~(np.isfinite(speed) & np.isfinite(force) & np.isfinite(spread))
    if np.any(bad):
        raise ValueError(f"{what}: the mean or spread of {int(bad.sum())} of them is not finite (values near the "
                         "float range: check the units or scale factors of the speeds and forces)")
    if np.any(speed == 0):
        raise ValueError(f"{what}: {int(np.sum(speed == 0))} of them have a mean speed of 0 (not sliding)")


@dataclass(frozen=True, eq=False)
class StaticMaps:
    """Fitted static maps (module docstring). Per group ``"+"``, ``"-"`` and ``"pooled"``:

    Parameters
    ----------
    coulomb_viscous
        group -> {"Fc": Estimate, "sigma2": Estimate}
    stribeck
        group -> {name: Estimate} for the groups where the Stribeck map was fitted
    stribeck_reasons
        group -> why the Stribeck map was or was not taken
    asymmetric
        the chosen direction model is not "symmetric"
    asymmetry
        {"dFc": Estimate[, "dsigma2"]}
    direction_model
        "symmetric", "offset" or "slopes"
    selection
        the candidates' F-tests (DataFrame)
    direction_reason
        why that model
    points
        the :class:`SlidingPoints`
    """

    coulomb_viscous: dict
    stribeck: dict
    stribeck_reasons: dict
    asymmetric: bool
    asymmetry: dict
    points: SlidingPoints
    stribeck_delta: float
    direction_model: str = "symmetric"
    selection: pd.DataFrame | None = None
    direction_reason: str = ""

    def groups(self) -> list[str]:
        """The groups the selected map uses: the directions present if asymmetric, else pooled."""
        if not self.asymmetric:
            return ["pooled"]
        return [DIRECTIONS[d] for d in (1, -1) if d in np.sign(self.points.speed)]

    def _group_of(self, direction: int) -> str:
        return DIRECTIONS[direction] if self.asymmetric else "pooled"

    def level(self, speed_abs, group: str) -> np.ndarray:
        """The selected map's level ``|F|`` at speeds ``|v|`` for one group (held at 0 from below)."""
        s = np.abs(np.asarray(speed_abs, dtype=float))
        if group in self.stribeck:
            p = {k: e.value for k, e in self.stribeck[group].items()}
            out = p["Fc"] + (p["Fs"] - p["Fc"]) * np.exp(-(s / p["Vs"]) ** self.stribeck_delta) + p["sigma2"] * s
        else:
            cv = self.coulomb_viscous[group]
            sigma2 = cv["sigma2"].value if np.isfinite(cv["sigma2"].value) else 0.0
            out = cv["Fc"].value + sigma2 * s
        return np.maximum(out, 0.0)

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

    @property
    def model_name(self) -> str:
        """The selected map in words, e.g. "Coulomb + viscous, offset (shared slope, a Coulomb level per
        direction)"."""
        kind = {"symmetric": "one map for both directions", "offset": "shared slope, a Coulomb level per direction",
                "slopes": "a line per direction"}[self.direction_model]
        maps = sorted({"Stribeck" if g in self.stribeck else "Coulomb + viscous" for g in self.groups()})
        return f"{' and '.join(maps)}, {self.direction_model} ({kind})"

    def explanation(self) -> str:
        """Which map was chosen and why (the direction model's F-tests, and per group Stribeck or not)."""
        parts = [f"{self.model_name}. Directions: {self.direction_reason}."]
        for group in self.groups():
            parts.append(f"Stribeck ({group}): {self.stribeck_reasons.get(group, 'fitted')}.")
        return " ".join(parts)

    def table(self) -> pd.DataFrame:
        """Every map parameter with its bootstrap std and interval, and the asymmetry."""
        su, fu = self.points.speed_unit, self.points.force_unit
        units = {"Fc": fu, "Fs": fu, "Vs": su, "delta": "-", "sigma2": self.points.viscous_unit, "dFc": fu,
                 "dsigma2": self.points.viscous_unit}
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


def _lines(model: str, sign, s, y, ok) -> dict:
    """``{"pooled": (Fc, sigma2), "+": ..., "-": ...}``: the symmetric line and the per-direction model's."""
    out = {"pooled": ms.per_direction("symmetric", ms.fit_direction_model("symmetric", sign, s, y, ok)[0])["+"]}
    if np.any(sign > 0) and np.any(sign < 0):
        out.update(ms.per_direction(model, ms.fit_direction_model(model, sign, s, y, ok)[0]))
    else:
        d = "+" if np.any(sign > 0) else "-"
        out[d] = out["pooled"]
    return out


def fit_static_maps(points: SlidingPoints, settings: RecordSettings | None = None) -> StaticMaps:
    """Fit the static maps to sliding points, with cluster-bootstrap intervals (module docstring).

    Raises ``ValueError`` when the sliding friction pushes along the motion (a negative level at most points):
    the force or the position (speed) sign looks flipped.
    """
    settings = check_settings(settings)
    instance("points", points, SlidingPoints)
    sign = np.sign(points.speed).astype(int)
    level, speed_abs = points.force * sign, np.abs(points.speed)
    if np.median(level) <= 0:
        raise ValueError(f"the sliding friction pushes along the motion at {int(np.sum(level <= 0))} of "
                         f"{level.size} sliding points (median level {np.median(level):.4g} {points.force_unit}): the "
                         "force or the position sign looks flipped (friction must oppose the velocity: u = m a + F "
                         "with F of the sign of v)")
    present = [d for d in (1, -1) if np.any(sign == d)]
    tol = settings.speed_tolerance
    model, selection, reason = ms.direction_models(sign, speed_abs, level, tol, settings.selection_level)
    per_dir = "slopes" if model == "slopes" else "offset"
    ok = ms.levels_identified(sign, speed_abs, tol)
    lines = _lines(per_dir, sign, speed_abs, level, ok)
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
    single = any(np.unique(points.cluster[sign == d]).size < 2 for d in present)
    nan_line = (np.nan, np.nan)
    reps = []
    for idx in boot_index:
        if single:                  # one cluster in a direction: nothing to resample, no interval
            reps.append({g: nan_line for g in lines})
            continue
        if ms.levels_identified(sign[idx], speed_abs[idx], tol) != ok:     # a replicate without a slope's levels
            reps.append({g: nan_line for g in lines})
            continue
        fit = _lines(per_dir, sign[idx], speed_abs[idx], level[idx], ok)
        reps.append({g: fit.get(g, nan_line) for g in lines})
    conf = settings.confidence
    coulomb_viscous = {}
    for g in ("+", "-", "pooled"):
        if g not in lines:
            continue
        rep = np.array([r[g] for r in reps], dtype=float).reshape(-1, 2)
        identified = np.isfinite(lines[g][1])
        coulomb_viscous[g] = {"Fc": Estimate.from_replicates(lines[g][0], rep[:, 0], conf),
                              "sigma2": Estimate.from_replicates(lines[g][1], rep[:, 1] if identified else [], conf)}
    asymmetry = {}
    if len(present) == 2:
        rep = np.array([[r["+"][0] - r["-"][0], r["+"][1] - r["-"][1]] for r in reps], dtype=float).reshape(-1, 2)
        asymmetry["dFc"] = Estimate.from_replicates(lines["+"][0] - lines["-"][0], rep[:, 0], conf)
        if per_dir == "slopes" and np.isfinite(lines["+"][1]) and np.isfinite(lines["-"][1]):
            asymmetry["dsigma2"] = Estimate.from_replicates(lines["+"][1] - lines["-"][1], rep[:, 1], conf)
    asymmetric = model != "symmetric"
    selected = [DIRECTIONS[d] for d in present] if asymmetric else ["pooled"]
    groups = {DIRECTIONS[d]: sign == d for d in present}
    groups["pooled"] = np.ones(sign.size, dtype=bool)
    stribeck, reasons = {}, {}
    for name in selected:
        sel = groups[name]
        value, why = ms.stribeck_candidate(speed_abs[sel], level[sel], settings)
        reasons[name] = why
        if value is None:
            continue
        d = GROUP_DIRECTION[name]
        rep = []
        for idx in boot_index:
            idx = idx if d is None else idx[sign[idx] == d]
            rep.append(np.full(4, np.nan) if single else
                       ms.fit_stribeck_constrained(speed_abs[idx], level[idx], settings.stribeck_delta)[0])
        rep = np.array(rep)
        stribeck[name] = {k: Estimate.from_replicates(value[i], rep[:, i], conf) for i, k in enumerate(STRIBECK_NAMES)}
    return StaticMaps(coulomb_viscous=coulomb_viscous, stribeck=stribeck, stribeck_reasons=reasons,
                      asymmetric=asymmetric, asymmetry=asymmetry, points=points,
                      stribeck_delta=settings.stribeck_delta, direction_model=model, selection=selection,
                      direction_reason=reason)


__all__ = ["SlidingPoints", "StaticMaps", "fit_static_maps"]
