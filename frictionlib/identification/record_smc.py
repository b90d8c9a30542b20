"""The SMC variables of an arbitrary record, and :func:`identify_record`, which runs the whole identification.

The definitions are chapter 7's (:mod:`~frictionlib.identification.smc_variables`)
and chapter 4's (:mod:`~frictionlib.uncertainty_band`), applied to the regimes
that :func:`~frictionlib.identification.records.segment_record` finds instead
of to designed experiments:

- ``F_s``, ``f_p``: the sliding band of chapter 7. Every sliding segment plays
  the part of a constant-velocity run: its samples are cut into
  ``sliding_blocks`` blocks and
  :func:`~frictionlib.identification.smc_variables.block_statistics` gives the
  ``band_quantile`` quantiles of ``|F|`` and their block-bootstrap replicates;
  :meth:`~frictionlib.identification.smc_variables.SlidingRuns.band` gives the
  band edges over the segments' speed range, ``F_s`` its centre and ``f_p``
  its half width (unchanged definitions).
- ``f_s``: chapter 7 takes the largest break-away friction of force ramps from
  rest, before a fixed displacement. A record has no designed ramps; every
  transition (after a reversal, or from rest) plays that part, and the fixed
  displacement becomes the transition's own end, where the friction first
  enters the sliding band ``|F - F_s sign(v)| <= f_p`` (``f_p`` at least
  ``1e-6 F_s``, for a noise-free record). ``f_s`` is the largest
  ``|F|`` from the end of the previous stroke's motion (so the dwell, where
  the contact holds the force, counts) to that entry; its bootstrap resamples
  the transitions (as chapter 7 resamples the ramps). Every interval needs at
  least two units to resample (transitions, branches, reversals); with one it
  is NaN, not a zero-width interval.
- ``v1``: :func:`~frictionlib.uncertainty_band.measure_v1` on the whole
  record, with the sliding curve ``F_s sign(v)`` and the tolerance ``f_p``
  (the band the SMC assumes), branches from the reversals (hysteresis
  ``reversal_fraction`` of the speed scale), accelerating part, reduced by
  ``v1_statistic``; its bootstrap resamples the branches. On a record whose
  strokes run at one speed this is the cruising speed whenever the transition
  ends at that speed, so the record also gives:
- the *presliding distance* ``d``: the median, over the reversals, of the
  displacement from the onset to the entry into the band (bootstrap over the
  reversals), and the kinematic law of chapter 4 it implies,
  ``v1 = kappa f sqrt(A)`` with ``kappa = 2 pi sqrt(2 d)``
  (:meth:`~frictionlib.uncertainty_band.V1Law.from_presliding_distance`): the
  design rule that turns ``d`` into the ``v1`` of any reference
  (:meth:`RecordSMCVariables.designed_v1`).

:func:`identify_constant_speed_runs` does the sliding part (maps, ``F_s``,
``f_p``) for a set of constant-speed runs, such as a screw drive's
steady-state folder, which hold no reversal.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import uncertainty_band as ub
from .model_fit import ModelFit, fit_gms, fit_lugre, validate
from .inverse_dynamics import MassEstimate, estimate_mass
from .records import (MotionRecord, RecordSettings, Segmentation, check_record, check_settings, require_regimes,
                      segment_record)
from .smc_variables import Estimate, SlidingRuns, block_statistics
from .static_maps import SlidingPoints, StaticMaps, fit_static_maps

#: bootstrap stream id (with the caller's seed) of the SMC variables
SMC_STREAM = 3
#: smallest tolerance about the sliding band, relative to F_s
BAND_FLOOR = 1e-6


def _estimate_table(rows) -> pd.DataFrame:
    return pd.DataFrame([{"variable": name, "value": e.value, "bootstrap std": e.std, "ci low": e.ci_low,
                          "ci high": e.ci_high, "unit": unit} for name, e, unit in rows]).astype(
        {"variable": object, "unit": object})


def sliding_runs(velocity_parts, friction_parts, settings: RecordSettings, rng, labels) -> SlidingRuns:
    """Chapter 7's :class:`~frictionlib.identification.smc_variables.SlidingRuns` from steady stretches
    (lists of 1-D velocity and friction arrays), each cut into ``sliding_blocks`` blocks (a remainder at its
    end is dropped)."""
    K = settings.sliding_blocks
    parts = []
    for v, f, label in zip(velocity_parts, friction_parts, labels):
        n = (len(v) // K) * K
        if n < K:
            raise ValueError(f"{label}: {len(v)} samples, fewer than sliding_blocks {K}")
        parts.append(block_statistics(v[:n], f[:n], K, settings.band_quantile, settings.n_bootstrap, rng, label,
                                      speed_constancy=2.0 * settings.speed_tolerance))
    if not parts:
        raise ValueError("no sliding stretch to build the sliding band from")
    stack = {k: np.array([p[k] for p in parts]) for k in ("speed", "mean", "std", "low", "high")}
    stack.update({k: np.stack([p[k] for p in parts], axis=1) for k in ("boot_low", "boot_high")})
    return SlidingRuns(**stack)


def band_estimates(sliding: SlidingRuns, confidence: float, speed_min=None, speed_max=None):
    """``(F_s, f_p)``: centre and half width of the sliding band over ``[speed_min, speed_max]``, as
    chapter 7 defines them, with their bootstrap intervals."""
    lower, upper, boot_lower, boot_upper = sliding.band(speed_min, speed_max)
    return (Estimate.from_replicates(0.5 * (upper + lower), 0.5 * (boot_upper + boot_lower), confidence),
            Estimate.from_replicates(0.5 * (upper - lower), 0.5 * (boot_upper - boot_lower), confidence))


@dataclass(frozen=True, eq=False)
class RecordSMCVariables:
    """The SMC variables of a record (module docstring).

    sliding : the band's per-segment statistics; static_friction ``F_s``, sliding_uncertainty ``f_p``,
    presliding_uncertainty ``f_s``, v1 (measured), presliding_distance ``d``, kappa : Estimates
    law : the :class:`~frictionlib.uncertainty_band.V1Law` of ``d``; kappa_replicates : its bootstrap values
    v1_branches : per-branch v1; transitions : DataFrame per transition
    """

    sliding: SlidingRuns
    static_friction: Estimate
    sliding_uncertainty: Estimate
    presliding_uncertainty: Estimate
    v1: Estimate
    v1_branches: np.ndarray
    presliding_distance: Estimate
    kappa: Estimate
    kappa_replicates: np.ndarray
    law: ub.V1Law
    transitions: pd.DataFrame
    speed_unit: str = "m/s"
    force_unit: str = "N"
    position_unit: str = "m"

    def designed_v1(self, reference_position, period: float, velocity=None, acceleration=None,
                    method: str = "rms", confidence: float = 0.95) -> tuple[np.ndarray, list]:
        """Chapter 4's design rule with this record's law: ``v1`` per reference run, and an Estimate of each
        from the law's bootstrap replicates."""
        v1 = ub.design_v1(self.law, reference_position, period, velocity, acceleration, method)
        amplitude, frequency = ub.equivalent_sinusoid(reference_position, period, velocity, acceleration, method)
        reps = self.kappa_replicates[:, None] * frequency[None, :] * np.sqrt(amplitude)[None, :]
        return v1, [Estimate.from_replicates(v, reps[:, i], confidence) for i, v in enumerate(v1)]

    def table(self) -> pd.DataFrame:
        f, x, v = self.force_unit, self.position_unit, self.speed_unit
        return _estimate_table([("F_s", self.static_friction, f), ("f_p", self.sliding_uncertainty, f),
                                ("f_s", self.presliding_uncertainty, f), ("v1 (measured on the record)", self.v1, v),
                                ("presliding distance d", self.presliding_distance, x),
                                ("kappa = 2 pi sqrt(2 d)", self.kappa, f"{x}^0.5")])


def _transitions(record: MotionRecord, seg: Segmentation, F_s: float, f_p: float) -> pd.DataFrame:
    s, x, F = seg.strokes, record.position, seg.friction
    rows = []
    for k in range(s.n):
        a, b = int(s.onset[k]), int(s.stop[k])
        inside = np.flatnonzero(np.abs(F[a:b] * s.direction[k] - F_s) <= f_p)
        entered = bool(s.reaches_sliding[k] and inside.size)
        entry = a + int(inside[0]) if entered else b
        start = int(s.stop[k - 1]) if k > 0 else 0
        rows.append({"stroke": k, "direction": int(s.direction[k]), "after_reversal": bool(s.after_reversal[k]),
                     "enters_band": entered, "onset": a, "entry": entry,
                     "distance": float(abs(x[entry] - x[a])) if entered else np.nan,
                     "peak_abs_friction": float(np.max(np.abs(F[start:entry]))) if entry > start else np.nan})
    return pd.DataFrame(rows)


def _resample(values: np.ndarray, statistic, rng, n_bootstrap: int) -> np.ndarray:
    """``statistic`` of ``values`` resampled with replacement, per replicate; NaN (no interval) when fewer than
    two values can be resampled."""
    if values.size < 2:
        return np.full(n_bootstrap, np.nan)
    return statistic(values[rng.integers(0, values.size, (n_bootstrap, values.size))], axis=1)


def smc_variables(record: MotionRecord, seg: Segmentation, settings: RecordSettings | None = None
                  ) -> RecordSMCVariables:
    """``F_s, f_p, f_s, v1``, the presliding distance and its law for a segmented record (module docstring)."""
    settings = check_settings(settings)
    require_regimes(record, seg)
    rng = np.random.default_rng((settings.bootstrap_seed, SMC_STREAM))
    conf = settings.confidence
    segs = seg.sliding
    labels = [f"record {record.name!r} sliding segment {i}" for i in range(len(segs))]
    runs = sliding_runs([seg.velocity[a:b] for a, b in zip(segs["start"], segs["stop"])],
                        [seg.friction[a:b] for a, b in zip(segs["start"], segs["stop"])], settings, rng, labels)
    F_s, f_p = band_estimates(runs, conf)
    # the tolerance about the band: its half width, at least a millionth of F_s (a noise-free record's band
    # has no width)
    tolerance = max(f_p.value, BAND_FLOOR * abs(F_s.value))
    transitions = _transitions(record, seg, F_s.value, tolerance)
    peaks = transitions.loc[transitions["enters_band"], "peak_abs_friction"].to_numpy()
    if peaks.size == 0:
        raise ValueError(f"record {record.name!r}: no transition enters the sliding band; f_s is undefined")
    boot_fs = _resample(peaks, np.max, rng, settings.n_bootstrap)
    f_s = Estimate.from_replicates(peaks.max(), boot_fs, conf)
    band = lambda v: F_s.value * np.sign(v)  # noqa: E731
    v1, branches = ub.measure_v1(seg.velocity, seg.friction, band, tolerance, statistic=settings.v1_statistic,
                                 hysteresis=settings.reversal_fraction * seg.speed_scale, return_branches=True)
    branches = branches[0][np.isfinite(branches[0])]
    reduce = {"median": np.median, "mean": np.mean, "max": np.max}[settings.v1_statistic]
    boot_v1 = _resample(branches, reduce, rng, settings.n_bootstrap)
    v1_estimate = Estimate.from_replicates(v1[0], boot_v1, conf)
    reversals = transitions.loc[transitions["enters_band"] & transitions["after_reversal"], "distance"].to_numpy()
    if reversals.size == 0 or not np.all(reversals > 0):
        raise ValueError(f"record {record.name!r}: no reversal is followed by an entry into the sliding band at a "
                         "positive distance; the presliding distance is undefined")
    boot_d = _resample(reversals, np.median, rng, settings.n_bootstrap)
    d = float(np.median(reversals))
    kappa_reps = np.full(boot_d.shape, np.nan)
    usable = np.isfinite(boot_d) & (boot_d > 0)
    if np.any(usable):
        kappa_reps[usable] = ub.law_coefficient_from_presliding_distance(boot_d[usable])
    return RecordSMCVariables(
        sliding=runs, static_friction=F_s, sliding_uncertainty=f_p, presliding_uncertainty=f_s, v1=v1_estimate,
        v1_branches=branches, presliding_distance=Estimate.from_replicates(d, boot_d, conf),
        kappa=Estimate.from_replicates(ub.law_coefficient_from_presliding_distance(d), kappa_reps, conf),
        kappa_replicates=np.asarray(kappa_reps), law=ub.V1Law.from_presliding_distance(d), transitions=transitions,
        speed_unit=record.speed_unit, force_unit=record.force_unit, position_unit=record.position_unit)


# ---------------------------------------------------------------------------------------------
# everything at once

@dataclass(frozen=True, eq=False)
class RecordIdentification:
    """The result of :func:`identify_record`: the segmentation, the mass (given, estimated or not needed),
    the static maps, the SMC variables and the GMS and LuGre fits (``None`` without ``fit_models``)."""

    record_name: str
    settings: RecordSettings
    segmentation: Segmentation
    mass: float | None
    mass_estimate: MassEstimate | None
    maps: StaticMaps
    smc: RecordSMCVariables
    gms: ModelFit | None
    lugre: ModelFit | None

    def table(self) -> pd.DataFrame:
        """The headline numbers: SMC variables, Coulomb levels and the fits' normalised RMS error."""
        rows = [{"quantity": r["variable"], "value": r["value"], "ci low": r["ci low"], "ci high": r["ci high"],
                 "unit": r["unit"]} for _, r in self.smc.table().iterrows()]
        for group, params in self.maps.coulomb_viscous.items():
            e = params["Fc"]
            rows.append({"quantity": f"Coulomb level Fc ({group})", "value": e.value, "ci low": e.ci_low,
                         "ci high": e.ci_high, "unit": self.smc.force_unit})
        for fit in (self.gms, self.lugre):
            if fit is not None:
                rows.append({"quantity": f"{fit.kind} normalised rms error (fitted record)", "value": fit.nrmse,
                             "ci low": np.nan, "ci high": np.nan, "unit": "-"})
        if self.mass_estimate is not None:
            e = self.mass_estimate.estimate
            rows.append({"quantity": "mass (estimated)", "value": e.value, "ci low": e.ci_low, "ci high": e.ci_high,
                         "unit": "kg" if self.smc.position_unit == "m" else "kg m^2"})
        return pd.DataFrame(rows).astype({"quantity": object, "unit": object})


def identify_record(record: MotionRecord, settings: RecordSettings | None = None) -> RecordIdentification:
    """Identify everything the book needs from one record (this package's module docstrings).

    Refuses (``ValueError`` saying what is missing) a record that is too short, sampled too coarsely for the
    smoothing window, without a reversal, without sliding, or whose mass must be estimated and is not
    identified by it.
    """
    settings = check_settings(settings)
    check_record(record, settings)
    mass_estimate = None
    if record.has_measured_friction:
        mass = None
    elif settings.mass is not None:
        mass = settings.mass
    else:
        mass_estimate = estimate_mass(record, settings)
        mass = mass_estimate.estimate.value
    seg = segment_record(record, settings, mass=mass)
    require_regimes(record, seg)
    maps = fit_static_maps(SlidingPoints.from_segmentation(seg, record.speed_unit, record.force_unit), settings)
    smc = smc_variables(record, seg, settings)
    gms = fit_gms(record, maps, settings, seg) if settings.fit_models else None
    lugre = fit_lugre(record, maps, settings, seg) if settings.fit_models else None
    return RecordIdentification(record_name=record.name, settings=settings, segmentation=seg, mass=mass,
                                mass_estimate=mass_estimate, maps=maps, smc=smc, gms=gms, lugre=lugre)


@dataclass(frozen=True, eq=False)
class HoldoutValidation:
    """Models fitted on one part of a record and validated on both parts."""

    identification: RecordIdentification
    validations: tuple

    def table(self) -> pd.DataFrame:
        """Normalised RMS error (and RMS error) of each model on the fitted and on the held-out part."""
        return pd.concat([v.table().iloc[[0]] for v in self.validations], ignore_index=True)


def holdout_validation(record: MotionRecord, settings: RecordSettings | None = None,
                       fraction: float = 0.5) -> HoldoutValidation:
    """Identify on the first ``fraction`` of ``record``, validate GMS and LuGre on both parts."""
    settings = check_settings(settings)
    if not settings.fit_models:
        raise ValueError("settings.fit_models must be True for a hold-out validation")
    first, second = record.split(fraction)
    ident = identify_record(first, settings)
    validations = tuple(validate(fit, part, settings) for fit in (ident.gms, ident.lugre)
                        for part in (first, second))
    return HoldoutValidation(identification=ident, validations=validations)


# ---------------------------------------------------------------------------------------------
# constant-speed runs (no reversal): the sliding part only

@dataclass(frozen=True, eq=False)
class ConstantSpeedIdentification:
    """Static maps and the sliding band of a set of constant-speed runs (``F_s``, ``f_p`` over their
    speed range and per direction)."""

    maps: StaticMaps
    sliding: SlidingRuns
    static_friction: Estimate
    sliding_uncertainty: Estimate
    per_direction: dict
    force_unit: str = "N"

    def table(self) -> pd.DataFrame:
        f = self.force_unit
        rows = [("F_s (both directions)", self.static_friction, f),
                ("f_p (both directions)", self.sliding_uncertainty, f)]
        for name, (F_s, f_p) in self.per_direction.items():
            rows += [(f"F_s ({name})", F_s, f), (f"f_p ({name})", f_p, f)]
        return _estimate_table(rows)


def identify_constant_speed_runs(velocity_runs, friction_runs, settings: RecordSettings | None = None,
                                 speed_unit: str = "m/s", force_unit: str = "N") -> ConstantSpeedIdentification:
    """Maps and sliding band of constant-speed runs (lists of 1-D velocity and friction arrays, one per run).

    Each run is one sliding point and one constant-velocity run of chapter 7 (its samples cut into
    ``sliding_blocks`` blocks). ``F_s``/``f_p`` per direction use that direction's runs only.
    """
    settings = check_settings(settings)
    points = SlidingPoints.from_runs(velocity_runs, friction_runs, speed_unit, force_unit)
    maps = fit_static_maps(points, settings)
    rng = np.random.default_rng((settings.bootstrap_seed, SMC_STREAM))
    runs = sliding_runs([np.asarray(v, dtype=float) for v in velocity_runs],
                        [np.asarray(f, dtype=float) for f in friction_runs], settings, rng,
                        [f"run {i}" for i in range(len(points.speed))])
    F_s, f_p = band_estimates(runs, settings.confidence)
    per_direction = {}
    for d, name in ((1, "+"), (-1, "-")):
        sel = np.flatnonzero(np.sign(runs.speed) == d)
        if sel.size:
            part = SlidingRuns(speed=runs.speed[sel], mean=runs.mean[sel], std=runs.std[sel], low=runs.low[sel],
                               high=runs.high[sel], boot_low=runs.boot_low[:, sel], boot_high=runs.boot_high[:, sel])
            per_direction[name] = band_estimates(part, settings.confidence)
    return ConstantSpeedIdentification(maps=maps, sliding=runs, static_friction=F_s, sliding_uncertainty=f_p,
                                       per_direction=per_direction, force_unit=force_unit)


__all__ = ["ConstantSpeedIdentification", "HoldoutValidation", "RecordIdentification", "RecordSMCVariables",
           "band_estimates", "holdout_validation", "identify_constant_speed_runs", "identify_record",
           "sliding_runs", "smc_variables"]
