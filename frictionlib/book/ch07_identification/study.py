"""Chapter 7's computation: the identification of every repeat, its tables, the premise check, the closed loop.

:func:`identification_study` runs the protocol (:mod:`.protocol`) and
identifies every repeat with
:func:`~frictionlib.identification.smc_variables.identify_smc_variables`
(repeat ``r`` with bootstrap seed ``bootstrap_seed + r``; repeat 0 is "the"
identification, the others show how much a second identification would
differ; repeat 0's runs without noise give the noise-free column).

The variables for the paper's reference follow chapter 3's rule for the tuned
SMC: one ``v1`` for every seed of ``config.reference``, the largest the law
designs (chapter 4's design method); ``F_s`` and ``f_p`` over the sliding
speeds from that ``v1`` to the reference's largest speed; ``f_s`` the
largest break-away friction.

**The premise and the consistent band** (:func:`premise_check`). The SMC's
reaching condition assumes ``|f - f_hat| <= Delta_f`` in both regimes. ``v1``
is chapter 4's band: the speed beyond which the friction after a reversal is
within the tolerance ``delta`` (``data/v1_design.json``) of the sliding curve,
so just above ``v1`` the friction may still be ``delta`` away from that curve,
which itself spreads by ``f_p`` about ``F_s``. The band of the constant-velocity
runs alone (``f_p`` steady) is therefore too narrow for the motion the
controller sees. The consistent band keeps ``v1`` as defined and takes ``f_p``
as the smallest value for which the premise holds on every record of the
identification above ``v1``: the steady band, and every sinusoid sample (after
its first reversal) at or above the ``v1`` the identified law designs for that
sinusoid. Its bootstrap resamples the sinusoid runs (cases) on top of the
steady band's replicates. The identified SMC (``smc_identified.json``) uses it.
The switched estimate and band are :meth:`SlidingModeParams.estimate_and_band`.

:func:`smc_comparison` runs the SMC with model-derived and identified
variables on the paper's reference type (``closed_loop_seeds``), one batched
:func:`~frictionlib.simulate.simulate` call, the true state fed back.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import uncertainty_band as ub
from frictionlib.controllers import SlidingMode, SlidingModeParams
from frictionlib.identification.smc_variables import Estimate, IdentificationSettings, SMCIdentification, identify_smc_variables
from frictionlib.metrics import summary
from frictionlib.references import filtered_random
from frictionlib.simulate import simulate
from frictionlib.validation import instance
from frictionlib.book.ch07_identification.protocol import ChapterSettings, experiment_runs, run_protocol

__all__ = ["MODEL", "STEADY", "CONSISTENT", "VARIANTS", "IdentificationStudy", "identify_records",
           "identification_study", "PremiseCheck", "premise_check", "identified_smc", "protocol_table",
           "UNITS", "comparison_table", "uncertainty_check", "speed_range_table", "break_away_table",
           "sliding_runs_table", "ramp_traces", "loop_record", "v1_points", "smc_comparison"]

#: the closed-loop variants, in table order
MODEL, STEADY, CONSISTENT = "model-derived", "identified, f_p steady", "identified, f_p consistent"
VARIANTS = (MODEL, STEADY, CONSISTENT)


@dataclass(frozen=True, eq=False)
class IdentificationStudy:
    """Identification of every repeat (``results``), the noise-free one (``noise_free``, repeat 0's
    runs without noise), the records, the settings, and the paper's reference (every seed)."""

    settings: ChapterSettings
    records: dict
    results: list
    noise_free: SMCIdentification
    reference: object

    @property
    def experiments(self):
        return self.settings.experiments

    @property
    def result(self) -> SMCIdentification:
        """The identification of repeat 0."""
        return self.results[0]

    def for_reference(self, result: SMCIdentification | None = None, per_run: bool = False):
        """The variables for the paper's reference (one ``v1`` for every seed unless ``per_run``)."""
        ref = self.reference
        result = self.result if result is None else result
        return result.for_reference(ref.position, ref.period, ref.velocity, ref.acceleration,
                                    self.settings.design_method, per_run=per_run)


def identify_records(records: dict, repeat: int, settings: IdentificationSettings,
                     noisy: bool = True) -> SMCIdentification:
    """:func:`~frictionlib.identification.smc_variables.identify_smc_variables` on one repeat of the records
    (measured, or without noise), with the commanded sinusoid amplitudes and frequencies."""
    amplitude = np.concatenate([g.commanded["amplitude"] for g in records["sinusoids"]])
    frequency = np.concatenate([g.commanded["frequency"] for g in records["sinusoids"]])
    return identify_smc_variables(*(experiment_runs(records[k], repeat, noisy)
                                    for k in ("sliding", "break_away", "sinusoids")),
                                  settings=settings, amplitude=amplitude, frequency=frequency)


def identification_study(config, settings: ChapterSettings) -> IdentificationStudy:
    """Run the protocol and identify every repeat (and repeat 0 without noise)."""
    instance("settings", settings, ChapterSettings)
    records = run_protocol(config, settings)
    analysis = settings.analysis

    def identify(repeat: int, noisy: bool) -> SMCIdentification:
        s = dataclasses.replace(analysis, bootstrap_seed=analysis.bootstrap_seed + repeat)
        return identify_records(records, repeat, s, noisy)

    return IdentificationStudy(settings=settings, records=records,
                               results=[identify(r, True) for r in range(settings.experiments.repeats)],
                               noise_free=identify(0, False),
                               reference=filtered_random(config.reference, period=settings.period))


# ---------------------------------------------------------------------------------------------
# the premise |f - f_hat| <= Delta_f and the consistent band

@dataclass(frozen=True, eq=False)
class PremiseCheck:
    """The identified SMC's premise on the sinusoids of repeat 0 (module docstring).

    runs : per sinusoid run: amplitude [m], frequency [Hz], measured and law ``v1`` [m/s],
        the largest ``|f|`` below ``v1`` [N], the largest ``|f - F_s sign v|`` above ``v1`` [N]
        and the shares of samples outside ``Delta_f`` below and above ``v1`` (steady band)
    profile : the estimate error ``|f - f_hat|`` in bins of ``|v|/v1`` from 0 to its largest value, about
        ``premise_bins`` of them with an edge at 1 (all runs): samples, median, 99 % quantile and maximum [N]
    steady, consistent : ``f_p`` of the steady band and the consistent ``f_p`` (:class:`Estimate`)
    """

    runs: pd.DataFrame
    profile: pd.DataFrame
    steady: Estimate
    consistent: Estimate


def _premise_samples(study: IdentificationStudy, smc: SlidingModeParams):
    """Per sinusoid run after its first reversal: speed ratio |v|/v1, estimate error |f - f_hat|, band Delta_f."""
    sn = study.result.sinusoids
    law_v1 = study.result.law(sn.amplitude, sn.frequency)
    out = []
    for r in range(sn.v1.size):
        v, F = sn.velocity[r], sn.friction[r]
        reversal = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))
        keep = np.arange(v.size) > (reversal[0] if reversal.size else v.size)
        v, F = v[keep], F[keep]
        estimate, gain = smc.estimate_and_band(v, law_v1[r])
        out.append((np.abs(v) / law_v1[r], np.abs(F - estimate), gain - smc.mass * smc.reaching_rate))
    return law_v1, out


def premise_check(study: IdentificationStudy, smc: SlidingModeParams) -> PremiseCheck:
    """The premise on the sinusoids for the identified set ``smc`` (steady ``f_p``), and the consistent ``f_p``."""
    instance("smc", smc, SlidingModeParams)
    exp, analysis = study.experiments, study.settings.analysis
    sn = study.result.sinusoids
    law_v1, samples = _premise_samples(study, smc)
    rows, worst = [], np.empty(len(samples))
    for r, (ratio, error, band) in enumerate(samples):
        slow, fast = ratio < 1.0, ratio >= 1.0
        worst[r] = error[fast].max() if np.any(fast) else 0.0
        rows.append({"amplitude_m": sn.amplitude[r], "frequency_Hz": sn.frequency[r],
                     "v1_measured_m_per_s": sn.v1[r], "v1_law_m_per_s": law_v1[r],
                     "presliding_max_N": float(error[slow].max()) if np.any(slow) else np.nan,
                     "sliding_max_error_N": worst[r],
                     "presliding_outside_fraction": float(np.mean(error[slow] > band[slow])) if np.any(slow)
                     else np.nan,
                     "sliding_outside_fraction": float(np.mean(error[fast] > band[fast])) if np.any(fast)
                     else np.nan})
    # the consistent band and its bootstrap: steady replicates, sinusoid runs resampled (cases)
    rv = study.for_reference()
    lower, upper, boot_lower, boot_upper = study.result.sliding.band(rv.speed_min, rv.speed_max)
    steady_value, steady_reps = 0.5 * (upper - lower), 0.5 * (boot_upper - boot_lower)
    rng = np.random.default_rng([analysis.bootstrap_seed, 1])
    draws = rng.integers(0, worst.size, size=(steady_reps.size, worst.size))
    consistent = Estimate.from_replicates(max(steady_value, worst.max()),
                                          np.maximum(steady_reps, worst[draws].max(axis=1)), analysis.confidence)
    steady = Estimate.from_replicates(steady_value, steady_reps, analysis.confidence)
    # the profile over all runs
    ratio = np.concatenate([s[0] for s in samples])
    error = np.concatenate([s[1] for s in samples])
    width = ratio.max() * (1 + 1e-12) / exp.premise_bins       # equal bins with an edge at |v| = v1
    below = int(np.ceil(1.0 / width))
    edges = np.concatenate([np.linspace(0.0, 1.0, below + 1),
                            1.0 + width * np.arange(1, int(np.ceil((ratio.max() - 1.0) / width)) + 1)])
    which = np.digitize(ratio, edges) - 1
    prof = []
    for b in range(edges.size - 1):
        e = error[which == b]
        if e.size:
            prof.append({"ratio_low": edges[b], "ratio_high": edges[b + 1], "samples": int(e.size),
                         "error_median_N": float(np.median(e)), "error_q99_N": float(np.quantile(e, 0.99)),
                         "error_max_N": float(e.max())})
    return PremiseCheck(runs=pd.DataFrame(rows), profile=pd.DataFrame(prof), steady=steady, consistent=consistent)


def identified_smc(study: IdentificationStudy, template: SlidingModeParams, consistent: float | None = None):
    """The SMC with the identified ``F_s, f_p, f_s, v1`` for the paper's reference (one ``v1``), the rest
    (mass, lambda, eta, switching, regime velocity) from ``template``; ``f_p`` = ``consistent`` if given."""
    smc = study.for_reference().sliding_mode_params(template, per_run_v1=False)
    smc = dataclasses.replace(smc, presliding_velocity=float(np.max(study.for_reference().v1)))
    return smc if consistent is None else dataclasses.replace(smc, sliding_uncertainty=float(consistent))


# ---------------------------------------------------------------------------------------------
# tables

def protocol_table(study: IdentificationStudy) -> pd.DataFrame:
    """The experiments of one repeat: runs, samples and what was commanded (SI in the text: mm, mm/s)."""
    exp, rec = study.experiments, study.records

    def count(name):
        groups = rec[name]
        return (sum(g.runs_per_repeat for g in groups), sum(g.runs_per_repeat * g.position.shape[1] for g in groups))

    mm = ", ".join(f"{v * 1e3:g}" for v in exp.sliding_speeds)
    amps, freqs = exp.sinusoid_amplitudes, exp.sinusoid_frequencies
    rows = [("constant velocity", *count("sliding"), f"±{mm} mm/s, prescribed motion"),
            ("force ramps", *count("break_away"),
             f"{exp.ramp_rate:g} N/s from rest, {exp.ramps_per_direction} per direction"),
            ("sinusoids", *count("sinusoids"),
             f"A {min(amps) * 1e3:g}–{max(amps) * 1e3:g} mm × f {min(freqs):g}–{max(freqs):g} Hz, "
             f"{exp.sinusoid_periods} periods")]
    return pd.DataFrame(rows, columns=["experiment", "runs", "samples", "commanded"])


def _values(study: IdentificationStudy, result: SMCIdentification) -> dict:
    rv = study.for_reference(result)
    return {"F_s": rv.static_friction, "f_p": rv.sliding_uncertainty, "f_s": rv.presliding_uncertainty,
            "kappa": result.law_estimates()["kappa"], "v1": rv.v1_estimates[0]}


#: units of the variables (SI)
UNITS = {"F_s": "N", "f_p": "N", "f_p consistent": "N", "f_s": "N", "kappa": "m^0.5", "v1": "m/s"}


def comparison_table(study: IdentificationStudy, model: SlidingModeParams, model_law: ub.V1Law,
                     premise: PremiseCheck) -> pd.DataFrame:
    """Identified (repeat 0: value, bootstrap std and interval), the mean and spread over the repeats,
    the noise-free identification and the model-derived values (chapter 3's tuned SMC, chapter 4's law),
    SI units. ``f_p consistent`` has no repeats, noise-free or model-derived value (repeat 0 only)."""
    main = _values(study, study.result)
    repeats = [_values(study, r) for r in study.results]
    clean = _values(study, study.noise_free)
    model_values = {"F_s": model.static_friction, "f_p": model.sliding_uncertainty,
                    "f_s": model.presliding_uncertainty, "kappa": model_law.kappa,
                    "v1": float(np.max(model.presliding_velocity))}
    rows = []
    for name, e in main.items():
        reps = np.array([r[name].value for r in repeats])
        rows.append({"variable": name, "unit": UNITS[name], "identified": e.value, "bootstrap_std": e.std,
                     "ci_low": e.ci_low, "ci_high": e.ci_high, "repeats_mean": reps.mean(),
                     "repeats_std": reps.std(ddof=1), "noise_free": clean[name].value,
                     "model_derived": float(model_values[name])})
    c = premise.consistent
    rows.insert(2, {"variable": "f_p consistent", "unit": UNITS["f_p consistent"], "identified": c.value,
                    "bootstrap_std": c.std, "ci_low": c.ci_low, "ci_high": c.ci_high, "repeats_mean": np.nan,
                    "repeats_std": np.nan, "noise_free": np.nan, "model_derived": np.nan})
    return pd.DataFrame(rows)


def uncertainty_check(study: IdentificationStudy) -> pd.DataFrame:
    """Does the bootstrap see the spread of independent identifications?

    Per variable: the bootstrap std of repeat 0, the mean bootstrap std over the repeats, and the std
    of the estimates over the repeats; for kappa also the bootstrap with the runs kept
    (``law_resampling="branches"``, repeat 0), as variable ``kappa, branches only``.
    """
    values = [_values(study, r) for r in study.results]
    rows = []
    for name in values[0]:
        rows.append({"variable": name, "unit": UNITS[name], "bootstrap_std_repeat0": values[0][name].std,
                     "mean_bootstrap_std": np.mean([v[name].std for v in values]),
                     "std_over_repeats": np.std([v[name].value for v in values], ddof=1)})
    branches = identify_records(study.records, 0, dataclasses.replace(study.result.settings,
                                                                       law_resampling="branches"))
    rows.append({"variable": "kappa, branches only", "unit": UNITS["kappa"],
                 "bootstrap_std_repeat0": branches.law_estimates()["kappa"].std, "mean_bootstrap_std": np.nan,
                 "std_over_repeats": rows[3]["std_over_repeats"]})
    return pd.DataFrame(rows)


def speed_range_table(study: IdentificationStudy) -> pd.DataFrame:
    """``F_s`` and ``f_p`` (repeat 0) for several lower ends of the sliding speed range (to the fastest run)."""
    rows = []
    for v in study.experiments.speed_min_scan:
        F_s, f_p = study.result.sliding_estimates(v)
        rows.append({"speed_min_m_per_s": v, "F_s_N": F_s.value, "F_s_std_N": F_s.std,
                     "f_p_N": f_p.value, "f_p_std_N": f_p.std})
    return pd.DataFrame(rows)


def break_away_table(config, study: IdentificationStudy) -> pd.DataFrame:
    """Per ramp (repeat 0): direction, identified and noise-free peak friction, where the peak is, the
    applied force when the displacement passes the break-away threshold, and (model knowledge, for
    the comparison only) the quasi-static capacity of the ramp's junction population."""
    b, c = study.result.break_away, study.noise_free.break_away
    group = study.records["break_away"][0]
    seeds = group.surface_seeds[:group.runs_per_repeat]
    capacity = config.friction_model(seeds).break_away_force()
    return pd.DataFrame({"ramp": np.arange(1, b.direction.size + 1), "direction": b.direction,
                         "peak_N": b.peak, "noise_free_peak_N": c.peak, "peak_displacement_m": b.peak_displacement,
                         "applied_force_N": b.applied_force, "surface_capacity_N": capacity})


def sliding_runs_table(study: IdentificationStudy) -> pd.DataFrame:
    """Per constant-velocity run of repeat 0, identified and noise-free: speed, mean friction, quantiles of |f|."""
    frames = []
    for condition, res in (("identified", study.result), ("noise-free", study.noise_free)):
        s = res.sliding
        frames.append(pd.DataFrame({"condition": condition, "speed_m_per_s": s.speed, "mean_N": s.mean,
                                    "low_N": s.low, "high_N": s.high}))
    return pd.concat(frames, ignore_index=True)


def ramp_traces(study: IdentificationStudy) -> pd.DataFrame:
    """Friction against displacement along every ramp of repeat 0 up to break-away, identified and noise-free."""
    frames = []
    for condition, res in (("identified", study.result), ("noise-free", study.noise_free)):
        b = res.break_away
        for r in range(b.direction.size):
            frames.append(pd.DataFrame({"condition": condition, "ramp": r + 1, "displacement_m": b.displacement[r],
                                        "friction_N": b.friction[r]}))
    return pd.concat(frames, ignore_index=True)


def loop_record(study: IdentificationStudy) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The figure sinusoid (repeat 0, after its first period): identified velocity and friction; and the
    sliding curve of the constant-velocity runs on a velocity grid covering it."""
    exp, sn = study.experiments, study.result.sinusoids
    r = int(np.flatnonzero(np.isclose(sn.amplitude, exp.figure_amplitude)
                           & np.isclose(sn.frequency, exp.figure_frequency))[0])
    v, F = sn.velocity[r], sn.friction[r]
    keep = np.arange(v.size) >= int(round(1.0 / exp.figure_frequency / study.settings.period))
    grid = np.linspace(-1.05, 1.05, 401) * np.abs(v[keep]).max()
    record = pd.DataFrame({"velocity_m_per_s": v[keep], "friction_N": F[keep]})
    curve = pd.DataFrame({"velocity_m_per_s": grid, "friction_N": study.result.sliding.curve(grid)})
    return record, curve


def v1_points(study: IdentificationStudy) -> pd.DataFrame:
    """Measured ``v1`` of every sinusoid (repeat 0), identified and noise-free, with its amplitude and frequency."""
    sn, clean = study.result.sinusoids, study.noise_free.sinusoids
    return pd.DataFrame({"amplitude_m": sn.amplitude, "frequency_Hz": sn.frequency,
                         "v1_m_per_s": sn.v1, "v1_noise_free_m_per_s": clean.v1})


# ---------------------------------------------------------------------------------------------
# closed loop: the SMC with identified and model-derived variables

def smc_comparison(config, settings: ChapterSettings, variants: dict) -> pd.DataFrame:
    """Each SMC of ``variants`` (name -> :class:`SlidingModeParams`, scalar variables) on the paper's
    reference type for every seed of ``closed_loop_seeds``: ONE batched ``simulate`` call, the true
    state fed back, measures after the reference's transient. One row per (variant, seed) with the
    variant's ``F_s, f_p, f_s, v1`` and the measures of :func:`frictionlib.metrics.summary` (SI)."""
    if not variants:
        raise ValueError("variants must name at least one SMC parameter set")
    for name, p in variants.items():
        instance(f"variants[{name!r}]", p, SlidingModeParams)
    names, params = list(variants), list(variants.values())
    seeds = settings.experiments.closed_loop_seeds
    ref = filtered_random(config.reference, seeds=seeds, period=settings.period)
    B = ref.batch
    stacked = {field: np.concatenate([np.broadcast_to(np.asarray(getattr(p, field), dtype=float), (B,))
                                      for p in params])
               for field in ("mass", "bandwidth", "reaching_rate", "static_friction", "presliding_uncertainty",
                             "sliding_uncertainty", "presliding_velocity")}
    smc = dataclasses.replace(params[0], **stacked)
    plant = config.book_plant()
    result = simulate(plant, SlidingMode(smc), ref.take(np.tile(np.arange(B), len(names))),
                      substeps=settings.substeps, record=("control",))
    measures = summary(result, config.reference.transient).reset_index(drop=True)
    table = pd.DataFrame({"variant": np.repeat(names, B), "seed": np.tile(seeds, len(names)),
                          "F_s_N": stacked["static_friction"], "f_p_N": stacked["sliding_uncertainty"],
                          "f_s_N": stacked["presliding_uncertainty"], "v1_m_per_s": stacked["presliding_velocity"]})
    return pd.concat([table, measures], axis=1)
