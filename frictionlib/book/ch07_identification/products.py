"""Chapter 7's pipeline step ``identification`` and the reader of its products.

The step runs the whole study (:mod:`.study`: the protocol on fresh surfaces,
five identifications with their bootstraps, the noise-free one, the premise
check, the closed loop) and writes, through ``config.results``:

- ``smc_identified.json``: the identified SMC for the paper's reference (an
  ``"SMC"`` entry that :meth:`~frictionlib.book.results.ResultStore.identified_smc`
  reads, with the consistent ``f_p``), the identified law, ``v1`` per seed,
  and every estimate with its bootstrap uncertainty;
- ``identification.csv`` (identified against repeats, noise-free and
  model-derived), ``identification_uncertainty.csv``,
  ``identification_speed_range.csv``, ``identification_break_away.csv``,
  ``identification_premise.csv`` and ``identification_premise_profile.csv``,
  ``identification_protocol.csv``, ``identification_smc_runs.csv`` (closed
  loop, per run);
- the data behind the figures: ``identification_sliding_runs.csv``,
  ``identification_ramps.csv``, ``identification_loop.csv``,
  ``identification_sliding_curve.csv``, ``identification_v1_points.csv``;
- ``scorecard_identification.csv``: ``ident.F_s``, ``ident.f_p`` (the
  consistent band), ``ident.f_p_steady``, ``ident.f_s`` [N] with their
  bootstrap intervals, and ``ident.rms_ratio`` (closed-loop RMS error with the
  identified over the model-derived variables, paired over the seeds).

:func:`load_results` reads them back for the chapter, which computes nothing
expensive.
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from frictionlib.book import pipeline
from frictionlib import stats
from frictionlib.book.scorecard import quantity_table
from frictionlib.book.ch07_identification import study as st
from frictionlib.book.ch07_identification.protocol import load_settings
from frictionlib.controllers import SlidingModeParams

__all__ = ["CSV_PRODUCTS", "PRODUCTS", "paired_ratios", "produce_identification",
           "IdentificationResults", "load_results"]

CSV_PRODUCTS = ("identification.csv", "identification_uncertainty.csv", "identification_speed_range.csv",
                "identification_break_away.csv", "identification_premise.csv", "identification_premise_profile.csv",
                "identification_protocol.csv", "identification_sliding_runs.csv", "identification_ramps.csv",
                "identification_loop.csv", "identification_sliding_curve.csv", "identification_v1_points.csv")
PRODUCTS = ("smc_identified.json",) + CSV_PRODUCTS + (
    "identification_smc_runs.csv",
    "scorecard_identification.csv")


def _estimate_dict(e, confidence: float) -> dict:
    return {"value": e.value, "std": e.std, "ci_low": e.ci_low, "ci_high": e.ci_high, "confidence": confidence}


def paired_ratios(runs: pd.DataFrame, versus: str = st.MODEL) -> pd.DataFrame:
    """Per variant: mean and 95 % interval over seeds of the RMS and maximum error, and the paired ratio
    (mean of the per-seed ratios, :func:`frictionlib.stats.paired_ratio`) to ``versus``."""
    base = runs[runs["variant"] == versus].sort_values("seed")
    rows = []
    for name in st.VARIANTS:
        g = runs[runs["variant"] == name].sort_values("seed")
        if g.empty:
            continue
        row = {"variant": name, "runs": len(g)}
        for measure in ("rms_error_m", "max_error_m"):
            row[measure], row[measure + "_low"], row[measure + "_high"] = stats.interval(g[measure].to_numpy())
            ratio = stats.paired_ratio(g[measure].to_numpy(), base[measure].to_numpy())
            row[measure + "_ratio"], row[measure + "_ratio_low"], row[measure + "_ratio_high"] = ratio
        rows.append(row)
    return pd.DataFrame(rows)


@pipeline.step("identification", produces=PRODUCTS, needs=["tuning", "v1_law"])
def produce_identification(config) -> None:
    """Chapter 7: the SMC variables identified from simulated measurements, checked and run in closed loop."""
    settings = load_settings(config)
    exp = settings.experiments
    template = config.results.tuned(exp.smc_key)
    model_law = config.results.v1_law()
    study = st.identification_study(config, settings)
    steady_set = st.identified_smc(study, template)
    premise = st.premise_check(study, steady_set)
    consistent_set = st.identified_smc(study, template, premise.consistent.value)
    runs = st.smc_comparison(config, settings, {st.MODEL: template, st.STEADY: steady_set,
                                                st.CONSISTENT: consistent_set})
    results = config.results
    rv, per_seed = study.for_reference(), study.for_reference(per_run=True)
    conf = settings.analysis.confidence
    estimates = {"static_friction": rv.static_friction, "sliding_uncertainty": premise.consistent,
                 "sliding_uncertainty_steady": premise.steady, "presliding_uncertainty": rv.presliding_uncertainty,
                 "presliding_velocity": rv.v1_estimates[0], **study.result.law_estimates()}
    results.write_json("smc_identified.json", {
        "description": (
            "SMC friction variables identified from simulated measurements on the asperity plant (chapter 7, "
            "pipeline step 'identification', frictionlib.book.ch07_identification): protocol and analysis in "
            "data/identification.json, v1 defined as in data/v1_design.json, identification by "
            "frictionlib.identification.smc_variables.identify_smc_variables on repeat 0. SI units. 'SMC': the "
            "tuned SMC of controllers_tuned.json with F_s (static_friction) the centre of the identified sliding "
            "band from v1 to the reference's largest speed, f_p (sliding_uncertainty) the consistent band (the "
            "smallest f_p for which |f - F_s sign v| <= f_p holds above v1 on every identification record; "
            "'estimates.sliding_uncertainty_steady' is the band of the constant-velocity runs alone), f_s "
            "(presliding_uncertainty) the largest break-away friction, v1 (presliding_velocity) the largest over "
            "the seeds of reference_random.json of the identified law at each seed's equivalent sinusoid. "
            "'v1_law': the identified law; 'v1_per_seed': the law's v1 per seed; 'estimates': value, bootstrap "
            "std and percentile interval."),
        "SMC": {"type": "SlidingMode", **consistent_set.to_dict()},
        "v1_law": study.result.law.to_dict(),
        "v1_per_seed": {"seeds": list(config.reference.seeds),
                        "v1": per_seed.v1.tolist()},
        "estimates": {k: _estimate_dict(e, conf) for k, e in estimates.items()},
    })
    record, curve = st.loop_record(study)
    tables = {
        "identification.csv": st.comparison_table(study, template, model_law, premise),
        "identification_uncertainty.csv": st.uncertainty_check(study),
        "identification_speed_range.csv": st.speed_range_table(study),
        "identification_break_away.csv": st.break_away_table(config, study),
        "identification_premise.csv": premise.runs,
        "identification_premise_profile.csv": premise.profile,
        "identification_protocol.csv": st.protocol_table(study),
        "identification_sliding_runs.csv": st.sliding_runs_table(study),
        "identification_ramps.csv": st.ramp_traces(study),
        "identification_loop.csv": record,
        "identification_sliding_curve.csv": curve,
        "identification_v1_points.csv": st.v1_points(study),
        "identification_smc_runs.csv": runs,
    }
    for name, df in tables.items():
        results.write_csv(name, df)
    ratio = paired_ratios(runs).set_index("variant").loc[st.CONSISTENT]
    F_s, f_s = rv.static_friction, rv.presliding_uncertainty
    c, s = premise.consistent, premise.steady
    results.write_csv("scorecard_identification.csv", quantity_table([
        ("ident.F_s", F_s.value, F_s.ci_low, F_s.ci_high),
        ("ident.f_p", c.value, c.ci_low, c.ci_high),
        ("ident.f_p_steady", s.value, s.ci_low, s.ci_high),
        ("ident.f_s", f_s.value, f_s.ci_low, f_s.ci_high),
        ("ident.rms_ratio", ratio["rms_error_m_ratio"], ratio["rms_error_m_ratio_low"],
         ratio["rms_error_m_ratio_high"]),
    ]))


# ---------------------------------------------------------------------------------------------
# reading the products back (the chapter)

@dataclass(frozen=True, eq=False)
class IdentificationResults:
    """Chapter 7's products, read from ``config.results`` (see the module docstring); ``stored`` is
    ``smc_identified.json``; ``model_law`` chapter 4's law; ``tolerance`` chapter 4's ``v1`` tolerance [N]."""

    stored: dict
    comparison: pd.DataFrame
    uncertainty: pd.DataFrame
    speed_range: pd.DataFrame
    break_away: pd.DataFrame
    premise: pd.DataFrame
    premise_profile: pd.DataFrame
    protocol: pd.DataFrame
    sliding_runs: pd.DataFrame
    ramps: pd.DataFrame
    loop: pd.DataFrame
    sliding_curve: pd.DataFrame
    v1_points: pd.DataFrame
    smc_runs: pd.DataFrame
    model_law: object
    tolerance: float
    settings: object

    def value(self, variable: str, column: str = "identified") -> float:
        """One cell of the comparison table (SI units)."""
        row = self.comparison.set_index("variable")
        return float(row.loc[variable, column])

    @property
    def identified(self):
        """The identified SMC (:class:`~frictionlib.controllers.SlidingModeParams`)."""
        entry = {k: v for k, v in self.stored["SMC"].items() if k != "type"}
        return SlidingModeParams.from_dict(entry, source="smc_identified.json['SMC']")

    def estimate(self, name: str) -> dict:
        return self.stored["estimates"][name]

    def smc_table(self) -> pd.DataFrame:
        return paired_ratios(self.smc_runs)


def load_results(config) -> IdentificationResults:
    """Every product of the step ``identification`` (a missing one names the step and ``make results``)."""
    r = config.results
    settings = load_settings(config)
    csv = {name: r.read_csv(name) for name in CSV_PRODUCTS + ("identification_smc_runs.csv",)}
    return IdentificationResults(
        stored=r.read_json("smc_identified.json"), comparison=csv["identification.csv"],
        uncertainty=csv["identification_uncertainty.csv"], speed_range=csv["identification_speed_range.csv"],
        break_away=csv["identification_break_away.csv"], premise=csv["identification_premise.csv"],
        premise_profile=csv["identification_premise_profile.csv"], protocol=csv["identification_protocol.csv"],
        sliding_runs=csv["identification_sliding_runs.csv"], ramps=csv["identification_ramps.csv"],
        loop=csv["identification_loop.csv"], sliding_curve=csv["identification_sliding_curve.csv"],
        v1_points=csv["identification_v1_points.csv"], smc_runs=csv["identification_smc_runs.csv"],
        model_law=r.v1_law(), tolerance=settings.analysis.v1_tolerance, settings=settings)
