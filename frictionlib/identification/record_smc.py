"""The SMC variables of an arbitrary record, and :func:`identify_record`, which runs the whole identification.

The definitions are chapter 7's (:mod:`~frictionlib.identification.smc_variables`)
and chapter 4's (:mod:`~frictionlib.uncertainty_band`), applied to the regimes
that :func:`~frictionlib.identification.records.segment_record` finds instead
of to designed experiments:

- ``F_s``, ``f_p``: the sliding band of chapter 7. Every sliding segment plays
  the part of a constant-velocity run: its samples are cut into
  ``sliding_blocks`` blocks and
  :func:`~frictionlib.identification.smc_estimation.block_statistics` gives the
  ``band_quantile`` quantiles of ``|F|`` and their block-bootstrap replicates;
  :meth:`~frictionlib.identification.smc_estimation.SlidingRuns.band` gives the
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

What the record does not identify is a
:class:`~frictionlib.identification.outcomes.NotIdentified` with its reason
in place of the estimate: ``f_s`` when no transition enters the band, ``v1``
without a complete branch (two reversals), the presliding distance (and
``kappa``, the law) without a reversal that enters the band, or when it is
shorter than ``min_presliding_samples`` samples of travel at the sliding
speed (*not resolved*: its ``bound`` is the measured distance, an upper
bound, and an
:class:`~frictionlib.identification.outcomes.IdentificationWarning` says so).

:func:`identify_constant_speed_runs` does the sliding part (maps, ``F_s``,
``f_p``) for a set of constant-speed runs, such as a screw drive's
steady-state folder, which hold no reversal.
"""
from __future__ import annotations

import dataclasses
import re
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import uncertainty_band as ub
from .model_fit import ModelFit, fit_gms, fit_lugre, validate
from .inverse_dynamics import MassEstimate, MassNotIdentified, check_inertia, estimate_mass
from .outcomes import IdentificationWarning, NotIdentified, identified, warn
from .records import MotionRecord, RecordSettings, Segmentation, check_record, check_settings, segment_record
from .bootstrap import Estimate, estimate_table, resample_statistic
from .smc_estimation import SlidingRuns, block_statistics
from .static_maps import SlidingPoints, StaticMaps, fit_static_maps

#: bootstrap stream id (with the caller's seed) of the SMC variables
SMC_STREAM = 3
#: smallest tolerance about the sliding band, relative to F_s
BAND_FLOOR = 1e-6


def sliding_runs(velocity_parts, friction_parts, settings: RecordSettings, rng, labels) -> SlidingRuns:
    """Chapter 7's :class:`~frictionlib.identification.smc_estimation.SlidingRuns` from steady stretches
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
    return sliding.estimates(confidence, speed_min, speed_max)


@dataclass(frozen=True, eq=False)
class RecordSMCVariables:
    """The SMC variables of a record (module docstring).

    Parameters
    ----------
    sliding
        the band's per-segment statistics
    static_friction, sliding_uncertainty, presliding_uncertainty
        ``F_s``, ``f_p`` and ``f_s`` [N]
    v1
        ``v1`` measured on the record [m/s]
    presliding_distance, kappa
        the presliding distance ``d`` [m] and the law's coefficient it implies [m^0.5]
    law
        the :class:`~frictionlib.uncertainty_band.V1Law` of ``d`` (``None`` without ``d``)
    kappa_replicates
        the bootstrap values of ``kappa``
    v1_branches
        ``v1`` per branch [m/s]
    transitions
        DataFrame, one row per transition
    speed_unit, force_unit, position_unit
        the record's units (labels of the tables)

    Each variable is a :class:`~frictionlib.identification.bootstrap.Estimate`, or a
    :class:`~frictionlib.identification.outcomes.NotIdentified` with the reason when the record does not
    identify it.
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
    law: ub.V1Law | None
    transitions: pd.DataFrame
    speed_unit: str = "m/s"
    force_unit: str = "N"
    position_unit: str = "m"

    def quantities(self) -> dict:
        """Name -> Estimate or NotIdentified, in the order of :meth:`table`."""
        return {"F_s": self.static_friction, "f_p": self.sliding_uncertainty, "f_s": self.presliding_uncertainty,
                "v1 (measured on the record)": self.v1, "presliding distance d": self.presliding_distance,
                "kappa = 2 pi sqrt(2 d)": self.kappa}

    @property
    def not_identified(self) -> dict:
        """Name -> reason, for every variable the record does not identify."""
        return {name: q.reason for name, q in self.quantities().items() if not identified(q)}

    def designed_v1(self, reference_position, period: float, velocity=None, acceleration=None,
                    method: str = "rms", confidence: float = 0.95) -> tuple[np.ndarray, list]:
        """Chapter 4's design rule with this record's law: ``v1`` per reference run, and an Estimate of each
        from the law's bootstrap replicates."""
        if self.law is None:
            raise ValueError(f"the record gives no v1 law: {self.presliding_distance.reason}")
        v1, reps = ub.design_v1_replicates(self.law, {"kappa": self.kappa_replicates}, reference_position, period,
                                           velocity, acceleration, method)
        return v1, [Estimate.from_replicates(v, reps[:, i], confidence) for i, v in enumerate(v1)]

    def table(self) -> pd.DataFrame:
        """Every variable with its interval; NaN and the reason (column ``note``) for those not identified."""
        f, x, v = self.force_unit, self.position_unit, self.speed_unit
        units = dict(zip(self.quantities(), (f, f, f, v, x, f"{x}^0.5")))
        table = estimate_table([(name, q if identified(q) else NotIdentified(q.reason), units[name])
                                 for name, q in self.quantities().items()])
        table["note"] = [getattr(q, "reason", "") for q in self.quantities().values()]
        return table.astype({"note": object})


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


def smc_variables(record: MotionRecord, seg: Segmentation, settings: RecordSettings | None = None,
                  transitions_known: str | None = None) -> RecordSMCVariables:
    """``F_s, f_p, f_s, v1``, the presliding distance and its law for a segmented record (module docstring).

    Raises ``ValueError`` for a record without sliding; every other variable the record does not identify is a
    :class:`~frictionlib.identification.outcomes.NotIdentified`. ``transitions_known``: a reason why the friction
    in the transitions is not known (the mass is not identified); then only ``F_s`` and ``f_p`` are identified.
    """
    settings = check_settings(settings)
    require_sliding(record, seg)
    rng = np.random.default_rng((settings.bootstrap_seed, SMC_STREAM))
    conf = settings.confidence
    segs = seg.sliding
    labels = [f"record {record.name!r} sliding segment {i}" for i in range(len(segs))]
    runs = sliding_runs([seg.velocity[a:b] for a, b in zip(segs["start"], segs["stop"])],
                        [seg.friction[a:b] for a, b in zip(segs["start"], segs["stop"])], settings, rng, labels)
    F_s, f_p = band_estimates(runs, conf)
    if F_s.value <= 0:
        raise ValueError(f"record {record.name!r}: the sliding band's centre F_s = {F_s.value:.4g} {record.force_unit} "
                         "is not positive: the force or the position sign looks flipped, or the given mass is wrong")
    # the tolerance about the band: its half width, at least a millionth of F_s (a noise-free record's band
    # has no width)
    tolerance = max(f_p.value, BAND_FLOOR * abs(F_s.value))
    transitions = _transitions(record, seg, F_s.value, tolerance)
    common = dict(sliding=runs, static_friction=F_s, sliding_uncertainty=f_p, transitions=transitions,
                  speed_unit=record.speed_unit, force_unit=record.force_unit, position_unit=record.position_unit)
    if transitions_known is not None:
        missing = NotIdentified(transitions_known)
        return RecordSMCVariables(presliding_uncertainty=missing, v1=missing, v1_branches=np.array([]),
                                  presliding_distance=missing, kappa=missing, kappa_replicates=np.array([]), law=None,
                                  **common)
    peaks = transitions.loc[transitions["enters_band"], "peak_abs_friction"].to_numpy()
    if peaks.size:
        f_s = Estimate.from_replicates(peaks.max(), resample_statistic(peaks, np.max, rng, settings.n_bootstrap),
                                       conf)
    else:
        f_s = NotIdentified("no transition enters the sliding band |F - F_s sign(v)| <= f_p")
    band = lambda v: F_s.value * np.sign(v)  # noqa: E731
    v1, branches = ub.measure_v1(seg.velocity, seg.friction, band, tolerance, statistic=settings.v1_statistic,
                                 hysteresis=settings.reversal_fraction * seg.speed_scale, return_branches=True)
    branches = branches[0][np.isfinite(branches[0])]
    if np.isfinite(v1[0]) and branches.size:
        reduce = {"median": np.median, "mean": np.mean, "max": np.max}[settings.v1_statistic]
        v1_estimate = Estimate.from_replicates(v1[0], resample_statistic(branches, reduce, rng, settings.n_bootstrap),
                                               conf)
    else:
        v1_estimate = NotIdentified(f"no complete branch: v1 is measured between two velocity reversals, the record "
                                    f"has {seg.n_reversals} (a branch must enter the sliding band)")
    d, kappa, kappa_reps, law = _presliding(record, seg, transitions, settings, rng)
    return RecordSMCVariables(presliding_uncertainty=f_s, v1=v1_estimate, v1_branches=branches,
                              presliding_distance=d, kappa=kappa, kappa_replicates=kappa_reps, law=law, **common)


def _presliding(record, seg, transitions, settings, rng):
    """``(d, kappa, kappa_replicates, law)``: the presliding distance and the law it implies, or NotIdentified."""
    conf = settings.confidence
    after = transitions["enters_band"] & transitions["after_reversal"]
    reversals = transitions.loc[after, "distance"].to_numpy()
    if reversals.size == 0:
        missing = NotIdentified(f"no reversal is followed by an entry into the sliding band (the record has "
                                f"{seg.n_reversals} reversals)")
        return missing, missing, np.array([]), None
    d = float(np.median(reversals))
    # the travel of one sample at the sliding speed after each reversal
    strokes = transitions.loc[after, "stroke"].to_numpy()
    speeds = [np.abs(seg.sliding.loc[seg.sliding["stroke"] == k, "speed"]) for k in strokes]
    speed = float(np.median([s.iloc[0] for s in speeds if len(s)])) if any(len(s) for s in speeds) else \
        seg.speed_scale
    samples = d / (speed * record.period)
    if samples < settings.min_presliding_samples:
        reason = (f"not resolved: the transition after a reversal spans {samples:.2g} samples of travel at the "
                  f"sliding speed ({d:.3g} {record.position_unit}), fewer than min_presliding_samples "
                  f"{settings.min_presliding_samples}; the distance is at most that (sample faster to resolve it)")
        warn(f"record {record.name!r}: presliding distance {reason}")
        missing = NotIdentified(reason, bound=d)
        return missing, NotIdentified(f"needs the presliding distance, {reason}"), np.array([]), None
    boot_d = resample_statistic(reversals, np.median, rng, settings.n_bootstrap)
    kappa_reps = np.full(boot_d.shape, np.nan)
    usable = np.isfinite(boot_d) & (boot_d > 0)
    if np.any(usable):
        kappa_reps[usable] = ub.law_coefficient_from_presliding_distance(boot_d[usable])
    return (Estimate.from_replicates(d, boot_d, conf),
            Estimate.from_replicates(ub.law_coefficient_from_presliding_distance(d), kappa_reps, conf),
            np.asarray(kappa_reps), ub.V1Law.from_presliding_distance(d))


def require_sliding(record: MotionRecord, seg: Segmentation) -> None:
    """Refuse a record without sliding, saying what is missing."""
    if len(seg.sliding) == 0:
        s = seg.strokes
        raise ValueError(f"record {record.name!r} has no sliding: of its {s.n} strokes, {int(s.reaches_sliding.sum())} "
                         f"reach a steady friction at steady speed, and none holds sliding_blocks smoothing windows "
                         f"({seg.window} samples each) at steady speed after its transition; record longer steady "
                         "stretches, or lower sliding_blocks")


# ---------------------------------------------------------------------------------------------
# everything at once

@dataclass(frozen=True, eq=False)
class RecordIdentification:
    """The result of :func:`identify_record`: the segmentation, the mass (given, estimated, not needed or not
    identified), the static maps, the SMC variables and the GMS and LuGre fits (``None`` without
    ``fit_models``, ``None`` too when not identified: see ``not_identified``).

    Parameters
    ----------
    friction_basis
        how the friction was obtained (measured; ``u - m a`` with the given or the estimated mass; ``u`` with
        inertia neglected when the mass is not identified), one basis for every quantity
    not_identified
        quantity -> the reason it is not identified
    warnings
        what the caller should know
    """

    record_name: str
    settings: RecordSettings
    segmentation: Segmentation
    mass: float | None
    mass_estimate: MassEstimate | None
    maps: StaticMaps
    smc: RecordSMCVariables
    gms: ModelFit | None
    lugre: ModelFit | None
    friction_basis: str = ""
    not_identified: dict = dataclasses.field(default_factory=dict)
    warnings: tuple = ()
    mass_unit: str = "kg"

    def table(self) -> pd.DataFrame:
        """The headline numbers: SMC variables, Coulomb levels, the fits' normalised RMS error and the mass; a
        quantity not identified has NaN and its reason in ``note``."""
        rows = [{"quantity": r["variable"], "value": r["value"], "ci low": r["ci low"], "ci high": r["ci high"],
                 "unit": r["unit"], "note": r["note"]} for _, r in self.smc.table().iterrows()]
        for group, params in self.maps.coulomb_viscous.items():
            e = params["Fc"]
            rows.append({"quantity": f"Coulomb level Fc ({group})", "value": e.value, "ci low": e.ci_low,
                         "ci high": e.ci_high, "unit": self.smc.force_unit, "note": ""})
        for kind, fit in (("GMS", self.gms), ("LuGre", self.lugre)):
            if fit is not None:
                rows.append({"quantity": f"{fit.kind} normalised rms error (fitted record)", "value": fit.nrmse,
                             "ci low": np.nan, "ci high": np.nan, "unit": "-", "note": ""})
            elif kind in self.not_identified:
                rows.append({"quantity": f"{kind} normalised rms error (fitted record)", "value": np.nan,
                             "ci low": np.nan, "ci high": np.nan, "unit": "-", "note": self.not_identified[kind]})
        if self.mass_estimate is not None:
            e = self.mass_estimate.estimate
            rows.append({"quantity": "mass (estimated)", "value": e.value, "ci low": e.ci_low, "ci high": e.ci_high,
                         "unit": self.mass_unit, "note": ""})
        elif "mass" in self.not_identified:
            rows.append({"quantity": "mass (estimated)", "value": np.nan, "ci low": np.nan, "ci high": np.nan,
                         "unit": self.mass_unit, "note": self.not_identified["mass"]})
        return pd.DataFrame(rows).astype({"quantity": object, "unit": object, "note": object})


def identify_record(record: MotionRecord, settings: RecordSettings | None = None) -> RecordIdentification:
    """Identify everything the book needs from one record (this package's module docstrings).

    The mass, when estimated, is fitted with a Coulomb + viscous basis, and again with the Stribeck term when
    the maps hold one (then the segmentation and the maps are redone with that mass).

    Returns every quantity the record identifies; each one it does not is left out (``None``, or a
    :class:`~frictionlib.identification.outcomes.NotIdentified`) with its reason in ``not_identified``: the
    mass when the accelerations do not identify it (then the friction is ``u`` with inertia neglected, which
    holds in steady sliding: the maps, ``F_s`` and ``f_p`` are identified, the transitions and the models are
    not), ``f_s``, ``v1``, the presliding distance, and GMS and LuGre when their fit fails.

    Raises ``ValueError`` (saying what is wrong and what to check) for a record that is too short, sampled too
    coarsely for the smoothing window, without motion or without sliding; whose friction pushes along the
    motion or whose mass comes out negative (the force or the position sign looks flipped); or whose given
    or estimated mass is implausible for its forces (a unit is wrong).
    """
    settings = check_settings(settings)
    check_record(record, settings)
    mass_estimate, not_found, notes = None, {}, []
    if record.has_measured_friction:
        mass, basis = None, "the measured friction force (smoothed)"
    elif settings.mass is not None:
        mass, basis = settings.mass, f"u - m a with the given mass m = {settings.mass:.4g} {record.mass_unit}"
    else:
        try:
            mass_estimate = estimate_mass(record, settings)
        except MassNotIdentified as exc:
            mass, basis = None, ("u with inertia neglected (the mass is not identified): valid in steady sliding "
                                 "only")
            not_found["mass"] = _reason(exc).removeprefix("does not identify the mass: ")
        else:
            mass = mass_estimate.estimate.value
            basis = f"u - m a with the estimated mass m = {mass:.4g} {record.mass_unit}"
    seg = segment_record(record, settings, mass=mass)
    if settings.mass is not None and not record.has_measured_friction:
        check_inertia(record, seg, settings.mass, "settings.mass =")
    require_sliding(record, seg)
    maps = fit_static_maps(SlidingPoints.from_segmentation(seg, record.speed_unit, record.force_unit), settings)
    if mass_estimate is not None and maps.stribeck:
        # second pass: the mass with the Stribeck term the maps found in its friction basis
        vs = {g: p["Vs"].value for g, p in maps.stribeck.items()}
        speeds = {d: vs.get(d, vs.get("pooled")) for d in ("+", "-")}
        try:
            mass_estimate = estimate_mass(record, settings, stribeck_speeds=speeds)
        except MassNotIdentified as exc:
            notes.append(f"the mass is kept from the Coulomb + viscous basis: with the Stribeck term, {_reason(exc)}")
        else:
            mass = mass_estimate.estimate.value
            basis = (f"u - m a with the estimated mass m = {mass:.4g} {record.mass_unit} (its fit with the "
                     "Stribeck term of the maps)")
            seg = segment_record(record, settings, mass=mass)
            require_sliding(record, seg)
            maps = fit_static_maps(SlidingPoints.from_segmentation(seg, record.speed_unit, record.force_unit),
                                   settings)
    no_mass = None if "mass" not in not_found else "needs the mass in the transitions (not identified)"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IdentificationWarning)
        smc = smc_variables(record, seg, settings, transitions_known=no_mass)
    for w in caught:
        warn(str(w.message), notes)
    not_found.update(smc.not_identified)
    fits = {"GMS": None, "LuGre": None}
    if settings.fit_models:
        for kind, fit in (("GMS", fit_gms), ("LuGre", fit_lugre)):
            if no_mass is not None:
                not_found[kind] = "needs the mass (not identified)"
                continue
            try:
                fits[kind] = fit(record, maps, settings, seg)
            except ValueError as exc:
                not_found[kind] = _reason(exc)
    return RecordIdentification(record_name=record.name, settings=settings, segmentation=seg, mass=mass,
                                mass_estimate=mass_estimate, maps=maps, smc=smc, gms=fits["GMS"], lugre=fits["LuGre"],
                                friction_basis=basis, not_identified=not_found, warnings=tuple(notes),
                                mass_unit=record.mass_unit)


def _reason(exc: Exception) -> str:
    """An error's message without its leading "record '...'" (the result names the record)."""
    return re.sub(r"^record '[^']*'(: | )", "", str(exc))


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
    validations = tuple(validate(fit, part, settings) for fit in (ident.gms, ident.lugre) if fit is not None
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
        """``F_s`` and ``f_p`` of both directions, then of each direction, with their intervals."""
        f = self.force_unit
        rows = [("F_s (both directions)", self.static_friction, f),
                ("f_p (both directions)", self.sliding_uncertainty, f)]
        for name, (F_s, f_p) in self.per_direction.items():
            rows += [(f"F_s ({name})", F_s, f), (f"f_p ({name})", f_p, f)]
        return estimate_table(rows)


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
           "require_sliding", "sliding_runs", "smc_variables", "SMC_STREAM", "BAND_FLOOR"]
