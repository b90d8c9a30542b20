"""GMS and LuGre fitted to a record by simulation-error minimisation, and their validation on other records.

The model is driven along the record's measured position
(:meth:`~frictionlib.friction.base.FrictionModel.drive`, one model step per
sample, from a virgin state) and its force, plus a constant offset when
``fit_offset`` (a sensor zero or a gravity load; it also absorbs a Coulomb
asymmetry ``Fc+ - Fc- = 2*offset``, which the symmetric models cannot), is
compared with the record's friction: the measured friction force when the
record has one, else the estimate ``S0[u] - m S2[x]`` of
:mod:`~frictionlib.identification.records`. The residual counts from the
first sliding segment on (the *warm-up* before it depends on the unknown
initial state; after a full sliding stroke every element of either model has
forgotten it). ``scipy.optimize.least_squares`` (trust region, bounds)
minimises the residual divided by the standard deviation of the target; the
finite-difference Jacobian is one batched ``drive`` call with one parameter
row per perturbed parameter.

Parameters and starting point:

- GMS (``n_elements`` elements): log stiffnesses, weights through a softmax,
  log ``Fc``, log ``C``, ``sigma2 >= 0`` and the offset; when the static maps
  hold a Stribeck map, log ``Fs`` and log ``Vs`` too (``delta`` fixed to the
  maps' exponent), otherwise ``Fs = Fc`` (a flat curve: the record cannot
  tell them apart). Start: ``Fc`` and ``sigma2`` from the pooled Coulomb +
  viscous map; stiffnesses and weights from the mean transition after the
  reversals, which for a GMS is twice the virgin curve stretched twice
  (``(F_turn - F(d))/2`` against ``d/2``), read by
  :func:`~frictionlib.identification.gms_fit.fit_maxwell_slip`; ``C`` such
  that an element relaxes within one sample.
- LuGre: log ``sigma0``, ``sigma1 >= 0``, ``sigma2 >= 0``, log ``Fc``
  (``Fs``, ``vs`` as for GMS; ``delta`` as the maps'), the offset. Start:
  after a reversal LuGre's force covers 95 % of its swing within
  ``3 Fc/sigma0``, so ``sigma0 = 3 Fc / d`` with ``d`` the median transition
  distance; ``sigma1 = 0``.

Intervals (``n_model_bootstrap`` > 0): a bootstrap that keeps the position's
quantisation. The measured position is known only to within the record's
resolution ``q`` (:attr:`~frictionlib.identification.motion_record.MotionRecord.resolution`),
and with stiff presliding that, not the force noise, limits the
stiffnesses: a fit along the quantised position is biased. A replicate
takes a plausible true path, the measured position plus uniform errors in
``[-q/2, q/2]`` (one error per run of equal samples, so a dwell stays at
rest), drives the fitted model along it and adds blocks of the residual
(block length: the median stroke) drawn with replacement; the replicate is
then fitted, from the estimate, along the *measured* position, as the data
were. The replicates thus repeat the estimator's bias as well as its
spread, and the reported interval is the basic (reverse-percentile)
bootstrap interval ``[2 theta - q_hi, 2 theta - q_lo]``, which corrects
for that bias; for the parameters fitted on their logarithm it is formed on
that scale (``[theta^2/q_hi, theta^2/q_lo]``, so it stays positive), and for
``sigma1``, ``sigma2`` its lower end is held at 0 (and its upper end at least the replicates' upper
quantile, for an estimate at that bound).

:func:`validate` drives a fit along another record and reports the RMS error
and the normalised RMS error (RMS error / standard deviation of the target)
after that record's warm-up, overall and per regime.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from ..friction.gms import GMS, GMSParams
from ..friction.lugre import LuGre, LuGreParams
from ..validation import instance
from .gms_fit import fit_maxwell_slip
from .records import MotionRecord, RecordSettings, Segmentation, check_settings, segment_record
from .bootstrap import Estimate
from .static_maps import StaticMaps

__all__ = ["ModelFit", "fit_gms", "fit_lugre", "Validation", "validate", "basic_interval", "reversal_curve",
           "GMS_STREAM", "LUGRE_STREAM", "MAX_NFEV", "MAX_NFEV_REFIT", "DIFF_STEP"]

#: bootstrap stream ids (with the caller's seed) of the two fits
GMS_STREAM, LUGRE_STREAM = 4, 5
#: least-squares evaluations of the fit on the data and of each bootstrap refit
MAX_NFEV, MAX_NFEV_REFIT = 200, 30
#: relative finite-difference step of the Jacobian
DIFF_STEP = 1e-4


@dataclass(frozen=True, eq=False)
class ModelFit:
    """A GMS or LuGre fitted to a record (module docstring).

    Parameters
    ----------
    kind
        "GMS" or "LuGre"
    params
        :class:`~frictionlib.friction.gms.GMSParams` or :class:`~frictionlib.friction.lugre.LuGreParams`
    offset
        the constant force added to the model's force
    mass
        the mass behind the fitted target (``None``: measured friction)
    warmup
        samples of the fitted record left out of the residual
    rms, nrmse
        residual on the fitted record (force unit; RMS / std of the target)
    replicates
        parameter name -> bootstrap values (empty without ``n_model_bootstrap``)
    """

    kind: str
    params: object
    offset: float
    record_name: str
    mass: float | None
    warmup: int
    rms: float
    nrmse: float
    replicates: dict
    confidence: float
    force_unit: str = "N"
    position_unit: str = "m"

    @property
    def model(self):
        return GMS(self.params) if self.kind == "GMS" else LuGre(self.params)

    def predict(self, position, period: float) -> np.ndarray:
        """The fitted force along ``position`` sampled every ``period`` s, from a virgin state."""
        return self.model.drive(np.asarray(position, dtype=float), period) + self.offset

    def values(self) -> dict:
        """Parameter name -> value (the names of :meth:`table`)."""
        return _named(self.kind, self.params, self.offset)

    def estimates(self) -> dict:
        """Parameter name -> :class:`~frictionlib.identification.bootstrap.Estimate` with the basic
        bootstrap interval (module docstring; NaN spread without bootstrap)."""
        return {name: basic_interval(value, self.replicates.get(name, []), self.confidence, _scale(name))
                for name, value in self.values().items()}

    def table(self) -> pd.DataFrame:
        """The fitted parameters with their units and basic bootstrap intervals (NaN without replicates)."""
        f, x = self.force_unit, self.position_unit
        units = {"Fc": f, "Fs": f, "offset": f, "Vs": f"{x}/s", "vs": f"{x}/s", "delta": "-", "C": f"{f}/s",
                 "sigma2": f"{f} s/{x}", "sigma1": f"{f} s/{x}", "sigma0": f"{f}/{x}", "stiffness": f"{f}/{x}"}
        rows = []
        for name, e in self.estimates().items():
            unit = units.get(name, f"{f}/{x}" if name.startswith("k_") else "-")
            rows.append({"model": self.kind, "parameter": name, "value": e.value, "bootstrap std": e.std,
                         "ci low": e.ci_low, "ci high": e.ci_high, "unit": unit})
        return pd.DataFrame(rows).astype({"model": object, "parameter": object, "unit": object})


def basic_interval(value: float, replicates, confidence: float, scale: str = "linear") -> Estimate:
    """The basic bootstrap interval and the replicates' standard deviation.

    ``scale="linear"``: ``[2 value - q_hi, 2 value - q_lo]`` (q: replicate quantiles); ``"log"`` (a positive
    parameter, fitted on its logarithm): the same on the log scale, ``[value^2/q_hi, value^2/q_lo]``, which
    stays positive; ``"nonnegative"``: linear, the lower end held at 0 and the upper end at least the
    replicates' upper quantile (for an estimate at the bound 0, whose replicates all lie above it, the basic
    interval would lie below the estimate).
    """
    pct = Estimate.from_replicates(value, replicates, confidence)
    if scale == "log" and pct.value > 0 and pct.ci_low > 0:
        return Estimate(pct.value, pct.std, pct.value ** 2 / pct.ci_high, pct.value ** 2 / pct.ci_low)
    low, high = 2 * pct.value - pct.ci_high, 2 * pct.value - pct.ci_low
    if scale == "nonnegative":
        low, high = max(low, 0.0), max(high, pct.ci_high)
    return Estimate(pct.value, pct.std, low, high)


#: how each parameter's interval is formed (its fitted scale); the rest are linear
_LOG = ("stiffness", "Fc", "Fs", "Vs", "vs", "C", "sigma0")
_NONNEGATIVE = ("sigma1", "sigma2")


def _scale(name: str) -> str:
    if name in _LOG or name.startswith("k_") or name.startswith("alpha_"):
        return "log"
    return "nonnegative" if name in _NONNEGATIVE else "linear"


def _named(kind: str, p, offset: float) -> dict:
    if kind == "GMS":
        out = {f"k_{i + 1}": float(k) for i, k in enumerate(p.k)}
        out.update({f"alpha_{i + 1}": float(a) for i, a in enumerate(p.alpha)})
        out.update(stiffness=p.stiffness, Fc=p.Fc, Fs=p.Fs, Vs=p.Vs, delta=p.delta, C=p.C, sigma2=p.sigma2)
    else:
        out = dict(sigma0=p.sigma0, sigma1=p.sigma1, sigma2=p.sigma2, Fc=p.Fc, Fs=p.Fs, vs=p.vs, delta=p.delta)
    out["offset"] = float(offset)
    return out


# ---------------------------------------------------------------------------------------------
# the fit machinery, shared by both models

@dataclass(frozen=True)
class _Problem:
    """A parameterised model: ``build(theta) -> params``, start ``theta0``, bounds, and the fit's data."""

    kind: str
    build: object
    theta0: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    position: np.ndarray
    period: float
    target: np.ndarray
    warmup: int
    scale: float
    fit_offset: bool

    def model(self, rows):
        return GMS(list(rows)) if self.kind == "GMS" else LuGre(list(rows))

    def split(self, theta):
        """(model params, offset)."""
        return self.build(theta[:-1]), (float(theta[-1]) if self.fit_offset else 0.0)

    def forces(self, thetas: np.ndarray) -> np.ndarray:
        """The fitted force for each row of ``thetas`` (one batched drive)."""
        rows, offsets = zip(*(self.split(t) for t in thetas))
        x = np.tile(self.position, (len(rows), 1))
        return self.model(rows).drive(x, self.period) + np.array(offsets)[:, None]

    def residual(self, theta, target=None):
        target = self.target if target is None else target
        return (self.forces(theta[None, :])[0] - target)[self.warmup:] / self.scale

    def jacobian(self, theta, target=None):
        step = DIFF_STEP * np.maximum(np.abs(theta), 1.0)
        up = np.where(theta + step <= self.upper, step, -step)         # stay inside the bounds
        thetas = np.vstack([theta, theta + np.diag(up)])
        f = self.forces(thetas)[:, self.warmup:]
        return ((f[1:] - f[0]) / up[:, None]).T / self.scale

    def solve(self, theta0, target=None, max_nfev=MAX_NFEV):
        theta0 = np.clip(theta0, self.lower + 1e-12, self.upper - 1e-12)
        sol = least_squares(self.residual, theta0, jac=self.jacobian, bounds=(self.lower, self.upper),
                            args=(target,), method="trf", x_scale="jac", max_nfev=max_nfev, xtol=1e-10,
                            ftol=1e-10, gtol=1e-10)
        return sol.x


def _target(record: MotionRecord, seg: Segmentation) -> np.ndarray:
    return np.asarray(record.friction if record.has_measured_friction else seg.friction, dtype=float)


def _warmup(seg: Segmentation) -> int:
    if len(seg.sliding) == 0:
        raise ValueError("the record has no sliding segment: the fit's warm-up (up to the first sliding) is undefined")
    return int(seg.sliding["start"].min())


def _stribeck_start(maps: StaticMaps):
    """Mean (Fs, Vs) over the Stribeck maps present, or None."""
    if not maps.stribeck:
        return None
    fs = np.mean([g["Fs"].value for g in maps.stribeck.values()])
    vs = np.mean([g["Vs"].value for g in maps.stribeck.values()])
    return (fs, vs) if fs > 0 and vs > 0 else None


def _levels(maps: StaticMaps) -> tuple[float, float, float]:
    """(Fc, sigma2 >= 0, offset) of a symmetric start from the Coulomb + viscous maps."""
    cv = maps.coulomb_viscous
    if "+" in cv and "-" in cv:
        fc = 0.5 * (cv["+"]["Fc"].value + cv["-"]["Fc"].value)
        offset = 0.5 * (cv["+"]["Fc"].value - cv["-"]["Fc"].value)
    else:
        fc, offset = cv["pooled"]["Fc"].value, 0.0
    sigma2 = cv["pooled"]["sigma2"].value
    return max(fc, 1e-9), (max(sigma2, 0.0) if np.isfinite(sigma2) else 0.0), offset


def reversal_curve(record: MotionRecord, seg: Segmentation, friction=None, points: int = 200):
    """Mean transition after the reversals: ``(d, dF)``, displacement since the onset and the force change
    ``(F - F_onset)*direction``, on a grid to 1.5 times the median transition distance."""
    F = seg.friction if friction is None else np.asarray(friction, dtype=float)
    s = seg.strokes
    use = [k for k in range(s.n) if s.after_reversal[k] and s.reaches_sliding[k]]
    if not use:
        raise ValueError(f"record {record.name!r} has no reversal followed by sliding: no transition to read")
    x = record.position
    distance = np.median([abs(x[s.transition_end[k]] - x[s.onset[k]]) for k in use])
    if distance <= 0:
        raise ValueError(f"record {record.name!r}: the transitions after the reversals cover no distance")
    grid = np.linspace(0.0, 1.5 * distance, points)
    curves = []
    for k in use:
        a, b = int(s.onset[k]), int(s.stop[k])
        d = np.maximum.accumulate(np.abs(x[a:b] - x[a]))
        if d[-1] < grid[-1]:
            continue
        df = (F[a:b] - F[a]) * s.direction[k]
        keep = np.concatenate([[True], np.diff(d) > 0])
        curves.append(np.interp(grid, d[keep], df[keep]))
    if not curves:
        raise ValueError(f"record {record.name!r}: no stroke after a reversal is 1.5 transition distances long")
    return grid, np.mean(curves, axis=0), float(distance)


def _fit(problem: _Problem, settings: RecordSettings, stream: int, seg: Segmentation, record: MotionRecord,
         maps_unit: tuple[str, str]):
    theta = problem.solve(problem.theta0)
    fitted = problem.forces(theta[None, :])[0]
    resid = (problem.target - fitted)[problem.warmup:]
    rms = float(np.sqrt(np.mean(resid ** 2)))
    replicates: dict = {}
    if settings.n_model_bootstrap:
        rng = np.random.default_rng((settings.bootstrap_seed, stream))
        s = seg.strokes
        block = max(int(np.median(s.stop - s.onset)), seg.window)
        n = resid.size
        names = None
        resolution = record.resolution
        level = np.concatenate([[0], np.cumsum(np.diff(problem.position) != 0)])   # runs of equal samples
        for _ in range(settings.n_model_bootstrap):
            starts = rng.integers(0, max(n - block, 1), size=int(np.ceil(n / block)))
            boot = np.concatenate([resid[a:a + block] for a in starts])[:n]
            path = problem.position
            if resolution > 0:
                path = path + rng.uniform(-0.5 * resolution, 0.5 * resolution, level[-1] + 1)[level]
            target = dataclasses.replace(problem, position=path).forces(theta[None, :])[0]
            target[problem.warmup:] += boot
            params, offset = problem.split(problem.solve(theta, target, MAX_NFEV_REFIT))
            named = _named(problem.kind, params, offset)
            names = names or list(named)
            for k in names:
                replicates.setdefault(k, []).append(named[k])
        replicates = {k: np.array(v) for k, v in replicates.items()}
    params, offset = problem.split(theta)
    return ModelFit(kind=problem.kind, params=params, offset=offset, record_name=record.name, mass=seg.mass,
                    warmup=problem.warmup, rms=rms, nrmse=rms / problem.scale, replicates=replicates,
                    confidence=settings.confidence, force_unit=maps_unit[1], position_unit=maps_unit[0])


def _prepare(record, settings, seg, maps):
    settings = check_settings(settings)
    instance("record", record, MotionRecord)
    instance("maps", maps, StaticMaps)
    seg = segment_record(record, settings) if seg is None else seg
    target = _target(record, seg)
    warmup = _warmup(seg)
    scale = float(np.std(target[warmup:]))
    if scale <= 0:
        raise ValueError(f"record {record.name!r}: the friction is constant after the warm-up; nothing to fit")
    return settings, seg, target, warmup, scale


def fit_gms(record: MotionRecord, maps: StaticMaps, settings: RecordSettings | None = None,
            segmentation: Segmentation | None = None) -> ModelFit:
    """A GMS with ``settings.n_elements`` elements fitted to ``record`` (module docstring)."""
    settings, seg, target, warmup, scale = _prepare(record, settings, segmentation, maps)
    n = settings.n_elements
    fc, sigma2, offset = _levels(maps)
    grid, dF, _ = reversal_curve(record, seg, target)
    loading = np.maximum.accumulate(np.maximum(dF, 0.0)) / 2.0
    k0, b0 = fit_maxwell_slip(grid / 2.0, loading, n)
    alpha0 = k0 * b0 / np.sum(k0 * b0)
    stribeck = _stribeck_start(maps)
    delta = maps.stribeck_delta
    vs_fixed = seg.speed_scale
    c0 = fc / record.period
    theta0 = [*np.log(k0), *np.log(np.maximum(alpha0[1:], 1e-6) / max(alpha0[0], 1e-6)), np.log(fc), np.log(c0),
              sigma2]
    lower = [*np.log(k0) - 12, *np.full(n - 1, -20.0), np.log(fc) - 5, np.log(c0) - 20, 0.0]
    upper = [*np.log(k0) + 12, *np.full(n - 1, 20.0), np.log(fc) + 5, np.log(c0) + 5, np.inf]
    _add_stribeck(theta0, lower, upper, stribeck, fc)

    def build(t):
        logits = np.concatenate([[0.0], t[n:2 * n - 1]])
        alpha = np.exp(logits - logits.max())
        Fc = np.exp(t[2 * n - 1])
        Fs, Vs = (np.exp(t[2 * n + 2]), np.exp(t[2 * n + 3])) if stribeck else (Fc, vs_fixed)
        return GMSParams(k=np.exp(t[:n]), alpha=alpha / alpha.sum(), Fc=Fc, Fs=Fs, Vs=Vs, delta=delta,
                         C=np.exp(t[2 * n]), sigma2=t[2 * n + 1])

    problem = _problem("GMS", build, theta0, lower, upper, record, target, warmup, scale, settings, offset)
    return _fit(problem, settings, GMS_STREAM, seg, record, (record.position_unit, record.force_unit))


def fit_lugre(record: MotionRecord, maps: StaticMaps, settings: RecordSettings | None = None,
              segmentation: Segmentation | None = None) -> ModelFit:
    """A LuGre model fitted to ``record`` (module docstring)."""
    settings, seg, target, warmup, scale = _prepare(record, settings, segmentation, maps)
    fc, sigma2, offset = _levels(maps)
    _, _, distance = reversal_curve(record, seg, target)
    sigma0 = 3.0 * fc / distance
    stribeck = _stribeck_start(maps)
    delta = maps.stribeck_delta
    vs_fixed = seg.speed_scale
    theta0 = [np.log(sigma0), 0.0, sigma2, np.log(fc)]
    lower = [np.log(sigma0) - 12, 0.0, 0.0, np.log(fc) - 5]
    upper = [np.log(sigma0) + 12, np.inf, np.inf, np.log(fc) + 5]
    _add_stribeck(theta0, lower, upper, stribeck, fc)

    def build(t):
        Fc = np.exp(t[3])
        Fs, vs = (np.exp(t[4]), np.exp(t[5])) if stribeck else (Fc, vs_fixed)
        return LuGreParams(sigma0=np.exp(t[0]), sigma1=t[1], sigma2=t[2], Fc=Fc, Fs=Fs, vs=vs, delta=delta)

    problem = _problem("LuGre", build, theta0, lower, upper, record, target, warmup, scale, settings, offset)
    return _fit(problem, settings, LUGRE_STREAM, seg, record, (record.position_unit, record.force_unit))


def _add_stribeck(theta0: list, lower: list, upper: list, stribeck, fc: float) -> None:
    """Append, with a Stribeck start ``(Fs, Vs)``, the log Stribeck level and speed to the start and the bounds
    (in place)."""
    if stribeck:
        theta0 += [np.log(stribeck[0]), np.log(stribeck[1])]
        lower += [np.log(fc) - 5, np.log(stribeck[1]) - 10]
        upper += [np.log(fc) + 5, np.log(stribeck[1]) + 10]


def _problem(kind, build, theta0, lower, upper, record, target, warmup, scale, settings, offset) -> _Problem:
    """Append the offset (fitted, or held at 0) and assemble the problem."""
    span = 10.0 * scale
    if settings.fit_offset:
        theta0, lower, upper = [*theta0, offset], [*lower, -span], [*upper, span]
    else:
        theta0, lower, upper = [*theta0, 0.0], [*lower, -1e-12], [*upper, 1e-12]
    return _Problem(kind=kind, build=build, theta0=np.array(theta0, dtype=float), lower=np.array(lower, dtype=float),
                    upper=np.array(upper, dtype=float), position=np.ascontiguousarray(record.position, dtype=float),
                    period=record.period, target=target, warmup=warmup, scale=scale, fit_offset=settings.fit_offset)


# ---------------------------------------------------------------------------------------------
# validation

@dataclass(frozen=True, eq=False)
class Validation:
    """A fit driven along a record: ``predicted`` and ``target`` (n,), the ``warmup`` left out, the
    per-sample ``regimes``, and the errors in :meth:`table`."""

    kind: str
    record_name: str
    predicted: np.ndarray
    target: np.ndarray
    warmup: int
    regimes: np.ndarray
    force_unit: str = "N"

    def errors(self, regime: str | None = None) -> tuple[float, float, int]:
        """(RMS error, normalised RMS error, samples) after the warm-up, for one regime or all."""
        keep = np.arange(self.target.size) >= self.warmup
        if regime is not None:
            keep &= self.regimes == regime
        if not np.any(keep):
            return float("nan"), float("nan"), 0
        e = self.predicted[keep] - self.target[keep]
        rms = float(np.sqrt(np.mean(e ** 2)))
        scale = float(np.std(self.target[np.arange(self.target.size) >= self.warmup]))
        return rms, rms / scale, int(keep.sum())

    @property
    def rms(self) -> float:
        return self.errors()[0]

    @property
    def nrmse(self) -> float:
        return self.errors()[1]

    def table(self) -> pd.DataFrame:
        """The RMS and normalised RMS errors over the whole record and per regime (sliding, transition, dwell)."""
        rows = []
        for regime in (None, "sliding", "transition", "dwell"):
            rms, nrmse, n = self.errors(regime)
            rows.append({"model": self.kind, "record": self.record_name, "samples": regime or "all", "n": n,
                         f"rms error [{self.force_unit}]": rms, "normalised rms error": nrmse})
        return pd.DataFrame(rows).astype({"model": object, "record": object, "samples": object})


def validate(fit: ModelFit, record: MotionRecord, settings: RecordSettings | None = None) -> Validation:
    """Drive ``fit`` along ``record`` from a virgin state and compare with its friction (module docstring).

    For a record with a drive force the target is ``S0[u] - m S2[x]`` with the fit's mass.
    """
    instance("fit", fit, ModelFit)
    settings = check_settings(settings)
    if not record.has_measured_friction and fit.mass is None:
        raise ValueError(f"record {record.name!r} has a drive force but the fit was made on measured friction "
                         "(no mass to estimate the friction with)")
    seg = segment_record(record, settings, mass=fit.mass)
    predicted = fit.predict(record.position, record.period)
    return Validation(kind=fit.kind, record_name=record.name, predicted=predicted, target=_target(record, seg),
                      warmup=_warmup(seg), regimes=seg.regimes(), force_unit=record.force_unit)
