"""Chapter 8's controllers and the computations on references alone (no closed loop).

The controllers compared (:func:`controller_setup`), all on the book's plant:

- **fixed SMC**: chapter 3's tuned SMC with ``v1`` designed once for the
  paper's reference: the mean over the seeds of ``config.reference`` of
  :func:`~frictionlib.uncertainty_band.design_v1` with chapter 4's law;
- **adaptive SMC**: :class:`~frictionlib.controllers.adaptive.AdaptiveSlidingMode`
  with the same variables, the same law and estimator on a causal window; it
  starts from the fixed ``v1``;
- **consistent** variants of both: the same with the sliding uncertainty
  ``f_p`` replaced by chapter 7's consistent band (the smallest ``f_p`` for
  which the friction above ``v1``, as chapter 4 defines it, stays within
  ``f_p`` of ``F_s``; ``smc_identified.json``);
- **calibrated** variants: ``v1 = factor * fixed v1`` with chapter 4's
  closed-loop calibration factor (``v1_calibration.json``), and the law times
  the same factor, never below the calibrated fixed band (it can only raise ``v1``);
- **P+FF**: the tuned P(D) + inverse-model feedforward with the GMS identified
  from the plant (chapter 2);
- **whole-record SMC** (clean condition only): ``v1`` designed from each run's
  entire held-out reference, the design rule with hindsight; not a controller
  one could run online, it separates "does the rule pick a good ``v1``?" from
  "does the causal window find it?".

Every derived input is a product read by :func:`controller_inputs` from the
results store; a missing one raises
:class:`~frictionlib.book.results.MissingResultError` naming the file and
``make results``. The step-change check (:func:`v1_tracking`), the window
table (:func:`window_study`) and the band schedules of the held-out families
(:func:`band_schedules`) depend on the references only and are cheap.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import uncertainty_band as ub
from frictionlib.controllers import PFeedforwardParams, SlidingModeParams
from frictionlib.controllers.adaptive import ESTIMATOR_METHODS, AdaptationRecord, AdaptiveSlidingModeParams, adaptive_presliding_velocity
from frictionlib.friction.gms import GMSParams
from frictionlib.references import Reference, filtered_random
from frictionlib.units import MM
from frictionlib.validation import instance, positive
from frictionlib.book.ch08_adaptive_smc.settings import AdaptiveSMCSettings, StepChange

__all__ = ["ControllerInputs", "controller_inputs", "ControllerSetup", "controller_setup",
           "step_change_reference", "settling_time", "V1Tracking", "v1_tracking", "family_references",
           "whole_record_v1", "window_study", "band_schedules"]


@dataclass(frozen=True)
class ControllerInputs:
    """The derived inputs of chapter 8, each a product of another step.

    law : chapter 4's design law (``v1_law.json``); smc, feedforward : chapter 3's tuned sets
    (``controllers_tuned.json``); gms : chapter 2's identified GMS (``gms_identified.json``);
    calibration : chapter 4's closed-loop factor (``v1_calibration.json``); consistent_sliding_uncertainty :
    chapter 7's consistent ``f_p`` [N] (``smc_identified.json``)
    """

    law: ub.V1Law
    smc: SlidingModeParams
    feedforward: PFeedforwardParams
    gms: GMSParams
    calibration: float
    consistent_sliding_uncertainty: float

    def __post_init__(self):
        instance("law", self.law, ub.V1Law)
        instance("smc", self.smc, SlidingModeParams)
        instance("feedforward", self.feedforward, PFeedforwardParams)
        instance("gms", self.gms, GMSParams)
        object.__setattr__(self, "calibration", positive("calibration", self.calibration))
        object.__setattr__(self, "consistent_sliding_uncertainty",
                           positive("consistent_sliding_uncertainty", self.consistent_sliding_uncertainty))
        if np.ndim(self.smc.presliding_velocity) != 0:
            raise ValueError("smc must have a scalar presliding_velocity (one tuned set)")


def controller_inputs(config, settings: AdaptiveSMCSettings) -> ControllerInputs:
    """The derived inputs from ``config.results`` (each missing product names its step and ``make results``)."""
    r = config.results
    smc, ff = r.tuned(settings.smc_key), r.tuned(settings.feedforward_key)
    if not isinstance(smc, SlidingModeParams):
        raise ValueError(f"controllers_tuned.json[{settings.smc_key!r}] is not a sliding-mode set")
    if not isinstance(ff, PFeedforwardParams):
        raise ValueError(f"controllers_tuned.json[{settings.feedforward_key!r}] is not a P+feedforward set")
    return ControllerInputs(law=r.v1_law(), smc=smc, feedforward=ff, gms=r.identified_gms(),
                            calibration=r.v1_calibration(),
                            consistent_sliding_uncertainty=r.identified_smc().sliding_uncertainty)


@dataclass(frozen=True)
class ControllerSetup:
    """The variables of the compared controllers (module docstring); ``fixed_v1`` [m/s] is the design rule
    on the paper's reference, ``stored_v1`` the tuned set's own (not used), ``period`` the control period [s]."""

    inputs: ControllerInputs
    fixed_v1: float
    stored_v1: float
    period: float
    fixed: SlidingModeParams
    adaptive: AdaptiveSlidingModeParams
    consistent: SlidingModeParams
    consistent_adaptive: AdaptiveSlidingModeParams
    calibrated: SlidingModeParams
    calibrated_adaptive: AdaptiveSlidingModeParams

    @property
    def law(self) -> ub.V1Law:
        return self.inputs.law

    @property
    def switching_velocity_step(self) -> float:
        """``(f_s + m*eta)*T/m`` [m/s]: the velocity change over one period of the presliding switching force.

        A measured velocity below this is within one period's switching ripple,
        so it cannot tell the two regimes apart.
        """
        s = self.fixed
        return float((s.presliding_uncertainty + s.mass * s.reaching_rate) * self.period / s.mass)

    def table(self) -> pd.DataFrame:
        """The numbers that define the comparison, one row each, with their source."""
        s, ff = self.fixed, self.inputs.feedforward
        tuned = "controllers_tuned.json (chapter 3)"
        rows = [("law $\\gamma$ (mm$^{1/2}$)", self.law.kappa * MM / np.sqrt(MM), "v1_law.json (chapter 4)"),
                ("fixed $v_1$ (mm/s)", self.fixed_v1 * MM, "the design rule on the paper's reference"),
                ("$v_1$ of the tuned set (mm/s)", self.stored_v1 * MM, tuned + ", not used"),
                ("calibration factor", self.inputs.calibration, "v1_calibration.json (chapter 4)"),
                ("$F_s$ (N)", s.static_friction, tuned),
                ("$f_p$ (N)", s.sliding_uncertainty, tuned),
                ("$f_p$, consistent (N)", self.consistent.sliding_uncertainty, "smc_identified.json (chapter 7)"),
                ("$f_s$ (N)", s.presliding_uncertainty, tuned),
                ("$\\lambda$ (1/s)", s.bandwidth, tuned),
                ("$\\eta$ (m/s²)", s.reaching_rate, tuned),
                ("switching step $(f_s + m\\eta)T/m$ (mm/s)", self.switching_velocity_step * MM, "from the above"),
                ("window $W$ (s)", self.adaptive.window, "adaptive_smc.json"),
                ("P+FF $K_p$ (kN/m)", ff.proportional_gain / 1e3, tuned)]
        return pd.DataFrame(rows, columns=["quantity", "value", "source"]).astype(
            {"quantity": object, "source": object})


def controller_setup(config, settings: AdaptiveSMCSettings, inputs: ControllerInputs) -> ControllerSetup:
    """The variables of every compared controller (module docstring)."""
    instance("settings", settings, AdaptiveSMCSettings)
    instance("inputs", inputs, ControllerInputs)
    period = config.setup.control_period
    ref = filtered_random(config.reference, period=period)
    law, smc = inputs.law, inputs.smc
    fixed_v1 = float(np.mean(ub.design_v1(law, ref.position, ref.period, ref.velocity, ref.acceleration,
                                          method=settings.method)))
    fixed = dataclasses.replace(smc, presliding_velocity=fixed_v1)
    adaptive = AdaptiveSlidingModeParams(
        sliding_mode=fixed, law=law, window=settings.window, method=settings.method,
        minimum_presliding_velocity=settings.minimum_presliding_velocity,
        maximum_presliding_velocity=settings.maximum_presliding_velocity, rest_amplitude=settings.rest_amplitude)
    consistent = dataclasses.replace(fixed, sliding_uncertainty=inputs.consistent_sliding_uncertainty)
    factor = inputs.calibration
    calibrated = dataclasses.replace(smc, presliding_velocity=factor * fixed_v1)
    calibrated_adaptive = dataclasses.replace(
        adaptive, sliding_mode=calibrated, law=dataclasses.replace(law, kappa=factor * law.kappa),
        minimum_presliding_velocity=max(factor * fixed_v1, settings.minimum_presliding_velocity))
    return ControllerSetup(inputs=inputs, fixed_v1=fixed_v1, stored_v1=float(smc.presliding_velocity), period=period,
                           fixed=fixed, adaptive=adaptive, consistent=consistent,
                           consistent_adaptive=dataclasses.replace(adaptive, sliding_mode=consistent),
                           calibrated=calibrated, calibrated_adaptive=calibrated_adaptive)


# ---------------------------------------------------------------------------------------------
# the check: v1 follows a step in the reference's amplitude and frequency

def step_change_reference(step: StepChange, period: float) -> Reference:
    """``A1 sin(2 pi f1 t)`` for ``t < step_time``, then ``A2 sin(2 pi f2 (t - step_time))``, analytic derivatives."""
    instance("step", step, StepChange)
    period = positive("period", period)
    n = int(round(step.duration / period)) + 1
    t = np.arange(n) * period
    (a1, a2), (f1, f2) = step.amplitudes, step.frequencies
    after = t >= step.step_time
    tau = np.where(after, t - step.step_time, t)
    amp = np.where(after, a2, a1)
    omega = 2 * np.pi * np.where(after, f2, f1)
    # a step of amplitude and frequency: the position jumps at the change, so the samples are desired states
    return Reference(t, (amp * np.sin(omega * tau))[None], (amp * omega * np.cos(omega * tau))[None],
                     (-amp * omega ** 2 * np.sin(omega * tau))[None], trajectory=False)


def settling_time(t, value, target: float, tolerance: float, after: float) -> float:
    """First time ``>= after`` from which ``value`` stays within ``tolerance`` (relative) of ``target``.

    NaN if it is still outside at the end of the record.
    """
    t = np.asarray(t, dtype=float)
    inside = np.abs(np.asarray(value, dtype=float) / target - 1.0) <= tolerance
    idx = np.flatnonzero(t >= after)
    outside = idx[~inside[idx]]
    if outside.size == 0:
        return float(t[idx[0]])
    if outside[-1] == idx[-1]:
        return float("nan")
    return float(t[outside[-1] + 1])


@dataclass(frozen=True)
class V1Tracking:
    """Band schedules along the step-change reference, for each estimator method.

    ``records[method]``: the :class:`~frictionlib.controllers.adaptive.AdaptationRecord`;
    ``targets``: the law at the two sinusoids [m/s]; ``settling``: per method,
    the time after the step [s] from which ``v1`` stays within ``tolerance``
    of the new target (NaN: never).
    """

    step: StepChange
    window: float
    reference: Reference
    records: dict
    targets: tuple
    settling: dict

    def table(self) -> pd.DataFrame:
        rows = []
        for method, rec in self.records.items():
            before = (rec.t >= self.window) & (rec.t < self.step.step_time)
            v = rec.presliding_velocity[0]
            rows.append({"estimator": method, "target before (mm/s)": self.targets[0] * MM,
                         "largest deviation before (%)": 100 * np.max(np.abs(v[before] / self.targets[0] - 1)),
                         "target after (mm/s)": self.targets[1] * MM,
                         f"within {100 * self.step.tolerance:g} % after (s)": self.settling[method]})
        return pd.DataFrame(rows).astype({"estimator": object})


def v1_tracking(settings: AdaptiveSMCSettings, setup: ControllerSetup) -> V1Tracking:
    """The adaptive band along the step-change reference (the schedule depends on the reference only)."""
    step = settings.step_change
    ref = step_change_reference(step, setup.period)
    targets = tuple(float(setup.law(a, f)) for a, f in zip(step.amplitudes, step.frequencies))
    records, settle = {}, {}
    for method in ESTIMATOR_METHODS:
        rec = adaptive_presliding_velocity(dataclasses.replace(setup.adaptive, method=method), ref)
        records[method] = rec
        settle[method] = settling_time(rec.t, rec.presliding_velocity[0], targets[1], step.tolerance,
                                       step.step_time) - step.step_time
    return V1Tracking(step, settings.window, ref, records, targets, settle)


# ---------------------------------------------------------------------------------------------
# the held-out references, the window, the band schedules

def family_references(config, settings: AdaptiveSMCSettings, condition: str):
    """The batch of a condition: one Reference and a table of its runs (family, run, reference seed)."""
    period = config.setup.control_period
    seeds = settings.reference_seeds[:settings.runs_per_family]
    refs, rows = [], []
    for fam in settings.families:
        if fam.random:
            ref = fam.reference(seeds, settings.duration, period, config.reference)
            run_seeds = list(seeds)
        else:
            copies = 1 if condition == "clean" else settings.runs_per_family
            ref = fam.reference(None, settings.duration, period, config.reference).take([0] * copies)
            run_seeds = [None] * copies
        refs.append(ref)
        rows += [{"family": fam.name, "run": i, "reference_seed": s} for i, s in enumerate(run_seeds)]
    reference = Reference(refs[0].t, *(np.concatenate([getattr(r, name) for r in refs])
                                       for name in ("position", "velocity", "acceleration")))
    return reference, pd.DataFrame(rows)


def whole_record_v1(setup: ControllerSetup, settings: AdaptiveSMCSettings, reference: Reference) -> np.ndarray:
    """The design rule applied to each run's whole record [m/s], (B,)."""
    return ub.design_v1(setup.law, reference.position, reference.period, reference.velocity,
                        reference.acceleration, method=settings.method)


def window_study(config, settings: AdaptiveSMCSettings, setup: ControllerSetup) -> pd.DataFrame:
    """Adapted band relative to the whole-record design, per family and window length (references only).

    One row per (family, window of ``window_study``): the 10 %, 50 % and 90 %
    quantiles over the family's runs and evaluation samples of ``v1_adaptive /
    v1_whole_record`` (how far the causal estimate wanders; samples from the
    longest window on, so every window is compared on the same stretch), the
    family's mean whole-record band [m/s] and the fixed band over it.
    """
    ref, runs = family_references(config, settings, "clean")
    whole = whole_record_v1(setup, settings, ref)
    start = int(round(max(settings.window_study) / ref.period))
    families = runs["family"].to_numpy()
    rows = []
    for window in settings.window_study:
        rec = adaptive_presliding_velocity(dataclasses.replace(setup.adaptive, window=window), ref)
        ratio = rec.presliding_velocity[:, start:] / whole[:, None]
        for fam in dict.fromkeys(families):
            q10, q50, q90 = np.quantile(ratio[families == fam], [0.1, 0.5, 0.9])
            rows.append({"family": fam, "window_s": window, "q10": q10, "median": q50, "q90": q90,
                         "whole_record_v1_m_per_s": float(np.mean(whole[families == fam])),
                         "fixed_over_whole": float(np.mean(setup.fixed_v1 / whole[families == fam]))})
    return pd.DataFrame(rows)


def band_schedules(config, settings: AdaptiveSMCSettings, setup: ControllerSetup) -> tuple:
    """The adaptive band along the first run of every family (clean) and that run's whole-record design:
    ``(families, AdaptationRecord of those runs, whole-record v1 (B,))``."""
    ref, runs = family_references(config, settings, "clean")
    first = runs.groupby("family", sort=False).head(1).index.to_numpy()
    one = ref.take(first)
    record: AdaptationRecord = adaptive_presliding_velocity(setup.adaptive, one)
    return tuple(runs.loc[first, "family"]), record, whole_record_v1(setup, settings, one)
