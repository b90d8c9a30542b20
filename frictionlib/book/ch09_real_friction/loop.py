"""The paper's comparison rerun on real friction (chapter 9): the pipeline step ``real_friction``.

The plant is the book's loop (``config.setup``: mass, control period, plant
sub-steps) with one change: its friction is the GMS fitted to the first half
of the tribometer record (:mod:`.tribometer`), without the fit's constant
offset (the mean of the forces held in the dwells, not friction that follows
the motion). The controllers are designed from the *second* half, so that
design and plant differ as two measurements of one contact do:

- P and P+FF (and PD, PD+FF): tuned by chapter 3's procedure
  (:func:`frictionlib.book.ch03_smc_tuning.tuning.tune_all`: objective, margins,
  searches, ``data/tracking.json``) on this plant; the feedforward's friction
  model is the GMS fitted to the second half;
- the SMC: ``F_s``, ``f_p``, ``f_s`` identified from the second half
  (:mod:`frictionlib.identification.record_smc`), ``v1`` by chapter 4's rule with
  that half's presliding distance at the design references (the largest, as
  chapter 3 takes it), ``lambda`` by chapter 3's sweep, ``eta`` stated; the
  boundary-layer SMC is chapter 3's starting layer ``Phi = lambda * 0.02 mm``.

The three tables use the book's definitions:

- Table 2 (chapter 3): every scheme on every seed of ``table2.seeds`` of
  ``data/tracking.json``; means with their 95 % intervals, ratios to the SMC as
  paired per-seed ratios (:func:`frictionlib.book.ch03_smc_tuning.table2.summary`);
- Table 3 (chapter 5): the paper's single reference (the first design seed),
  a white Gaussian force added to the control input with a standard deviation
  of ``disturbance_fraction`` (``data/noise.json``) times the mean ``|u_ff|`` of
  the P+FF's feedforward ``m xddot_d + f_GMS(x_d)``, one run per disturbance
  seed; per run the RMS error over the noise-free run's (exact: one run), the
  mean with its interval; ``P+FF/SMC`` the per-run ratio of the two noise
  ratios (the schemes share each disturbance);
- the boundary layer (chapter 6): the SMC with the layer against the switching
  SMC on the Table 2 seeds, per-seed paired ratios of the RMS and of the
  maximum error.

Every interval is the Student-t 95 % interval of :mod:`frictionlib.stats`.

This module runs on the book's loop (:class:`frictionlib.book.loop.TrackingLoop`) and chapter 3's
package ``frictionlib.book.ch03_smc_tuning`` (``tuning.tune_all``, ``table2.run_schemes``/``summary``). Chapter 9 reads the step's products and shows them with
:mod:`.tables` (:func:`~.tables.table2_comparison`, :func:`~.tables.table3_display`,
:func:`~.tables.layer_display`, :func:`~.tables.verdict_display`) and
:func:`feedforward_summary`; it reruns only :func:`error_traces` for its figure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import metrics
from frictionlib.book import pipeline
from frictionlib.book import scorecard
from frictionlib import stats
from frictionlib.controllers import PFeedforward, SlidingModeParams
from frictionlib.disturbances import disturbance_std_from_nominal_force, gaussian_input_disturbance
from frictionlib.friction.gms import GMS, GMSParams
from frictionlib.params import ParameterSet
from frictionlib.plant import Plant
from frictionlib.validation import one_of, positive_int
from frictionlib.book.ch09_real_friction.settings import SECTION
from frictionlib.book.ch03_smc_tuning.smc_design import sliding_mode_params
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings, run_schemes, summary
from frictionlib.book.ch03_smc_tuning.table2 import scorecard_rows as table2_rows
from frictionlib.book.ch03_smc_tuning.tuning import CandidateRuns, tune_all
from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol, tuned_entries
from frictionlib.book.loop import SETTINGS, LoopSettings, TrackingLoop
from frictionlib.book.loop import run_guarded
from frictionlib.controllers import load_parameter_sets
from frictionlib.book.schemes import label, labels as scheme_labels, parameters, table2_keys
from frictionlib.book.ch09_real_friction.tribometer import MODELS_FILE, stored_model

__all__ = ["SCHEMES", "TUNED_FILE", "PARTS", "RealPlantSettings", "load_loop_settings", "plant_gms",
           "RecordSMCDesign", "smc_design", "real_loop", "tuned_sets", "tuned_display", "tune",
           "model_mismatch", "feedforward_check", "FEEDFORWARD_MODELS", "feedforward_summary", "ErrorTraces",
           "error_traces", "nominal_control_force", "table3_runs", "table3_summary",
           "boundary_layer_summary", "scorecard_rows", "LOOP_PRODUCTS", "produce_real_comparison"]

#: the schemes of the comparison (the keys of chapter 3's tuned sets)
SCHEMES = table2_keys()
TUNED_FILE = "controllers_real.json"
PARTS = ("first half", "second half")


@dataclass(frozen=True)
class RealPlantSettings(ParameterSet):
    """The closed loop on real friction (``data/real_friction.json``, entry ``real_plant``).

    plant_part, design_part : the halves of the tribometer record the plant's GMS and the controllers'
        models come from (different halves)
    table3_runs : disturbance seeds of Table 3 (the first of ``noise.json``'s)
    figure_seed : the reference seed of the error traces the chapter draws (one of the Table 2 seeds)
    """

    plant_part: str = "first half"
    design_part: str = "second half"
    table3_runs: int = 20
    figure_seed: int = 1

    def __post_init__(self):
        one_of("plant_part", self.plant_part, PARTS)
        one_of("design_part", self.design_part, PARTS)
        if self.plant_part == self.design_part:
            raise ValueError(f"plant_part and design_part must be different halves, got {self.plant_part!r} twice")
        if positive_int("table3_runs", self.table3_runs) < 2:
            raise ValueError(f"table3_runs must be >= 2 for an interval, got {self.table3_runs}")
        positive_int("figure_seed", self.figure_seed)


def load_loop_settings(config) -> RealPlantSettings:
    return config.section(SECTION, RealPlantSettings, key="real_plant")


def plant_gms(store, part: str) -> GMSParams:
    """The GMS fitted to ``part`` of the tribometer record (its offset left out: module docstring)."""
    return stored_model(store, "GMS", part).params


@dataclass(frozen=True)
class RecordSMCDesign:
    """The SMC's friction variables identified from a record (SI): ``F_s``, ``f_p``, ``f_s``, ``v1``.

    ``params`` gives the parameter sets, as chapter 3's :class:`~frictionlib.book.ch03_smc_tuning.SMCVariables`
    does, so chapter 3's SMC tuning runs on it.
    """

    static_friction: float
    sliding_uncertainty: float
    presliding_uncertainty: float
    presliding_velocity: float

    def params(self, mass: float, bandwidth, reaching_rate, boundary_layer=None) -> SlidingModeParams:

        return sliding_mode_params(self, mass, bandwidth, reaching_rate, boundary_layer)

    def to_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


def smc_design(store, part: str) -> RecordSMCDesign:
    """``F_s, f_p, f_s`` identified from ``part`` and the largest ``v1`` of chapter 4's rule at the design seeds
    (the products ``real_smc_variables.csv`` and ``real_v1_design.csv``)."""
    one_of("part", part, PARTS)
    smc = store.read_csv("real_smc_variables.csv").set_index(["set", "variable"])["value"]
    design = store.read_csv("real_v1_design.csv")
    name = f"tribometer {part}"
    return RecordSMCDesign(static_friction=float(smc[(name, "F_s")]), sliding_uncertainty=float(smc[(name, "f_p")]),
                           presliding_uncertainty=float(smc[(name, "f_s")]),
                           presliding_velocity=float(design["v1"].max()))


def real_loop(config, settings: RealPlantSettings):
    """Chapter 3's :class:`~frictionlib.book.ch03_smc_tuning.TrackingLoop` with the plant of the module docstring."""

    loop_settings = config.section(SETTINGS, LoopSettings, key="loop")
    store = config.results
    return TrackingLoop(plant=Plant(config.setup.plant_mass, GMS(plant_gms(store, settings.plant_part))),
                        friction_estimate=GMS(plant_gms(store, settings.design_part)),
                        reference_params=config.reference, period=config.setup.control_period,
                        substeps=config.setup.substeps, divergence_limit=loop_settings.divergence_limit,
                        threads=loop_settings.threads)


def tuned_sets(store) -> dict:
    """The controller parameter sets tuned on the real plant (``controllers_real.json``), ``{key: ParameterSet}``."""
    return load_parameter_sets(store.require(TUNED_FILE))


def tuned_display(real: dict, book: dict) -> pd.DataFrame:
    """The tuned P, P+FF and SMC on the real plant beside the book plant's: the values that differ."""
    rows = [("P", "$K_p$", "N/m", "proportional_gain", 1.0), ("P_feedforward", "$K_p$", "N/m", "proportional_gain", 1.0),
            ("SMC", "$\\lambda$", "1/s", "bandwidth", 1.0), ("SMC", "$\\eta$", "m/s²", "reaching_rate", 1.0),
            ("SMC", "$F_s$", "N", "static_friction", 1.0), ("SMC", "$f_p$", "N", "sliding_uncertainty", 1.0),
            ("SMC", "$f_s$", "N", "presliding_uncertainty", 1.0), ("SMC", "$v_1$", "mm/s", "presliding_velocity", 1e3)]
    labels = scheme_labels(("P", "P_feedforward", "SMC"))
    out = [{"scheme": labels[key], "parameter": symbol, "unit": unit,
            "real friction": float(np.max(getattr(real[key], field))) * scale,
            "book's plant": float(np.max(getattr(book[key], field))) * scale}
           for key, symbol, unit, field, scale in rows]
    return pd.DataFrame(out).astype({"scheme": object, "parameter": object, "unit": object})


def tune(loop, design: RecordSMCDesign, protocol) -> dict:
    """Chapter 3's searches on the real plant: ``{key: TuningResult}`` and ``"SMC": SMCTuning``."""

    runs = CandidateRuns(loop, loop.design_seeds[:protocol.n_tuning_seeds])
    return tune_all(runs, design, protocol), runs.seeds


def model_mismatch(loop, record) -> dict:
    """How far the feedforward's GMS is from the plant's along the tribometer's measured path (both from a
    virgin state): the RMS and the largest difference of the two forces [N], and the two Coulomb levels."""
    plant = loop.plant.friction.drive(record.position, record.period)
    estimate = loop.friction_estimate.drive(record.position, record.period)
    diff = estimate - plant
    return {"rms": float(np.sqrt(np.mean(diff ** 2))), "max": float(np.max(np.abs(diff))),
            "plant_Fc": float(np.max(loop.plant.friction.params.Fc)),
            "feedforward_Fc": float(np.max(loop.friction_estimate.params.Fc))}


def feedforward_check(loop, tuned: dict, seeds) -> pd.DataFrame:
    """The tuned P+FF with its own (mismatched) GMS and with the plant's GMS as the feedforward's model, on the
    same references: one row per model and seed, RMS and maximum error [m]. How much of the P+FF's error the
    model mismatch explains."""
    import dataclasses

    reference = loop.reference(tuple(seeds))
    rows = []
    for model, the_loop in (("feedforward's GMS", loop),
                            ("the plant's GMS", dataclasses.replace(loop, friction_estimate=loop.plant.friction))):
        result, diverged = the_loop.run(the_loop.controller(tuned["P_feedforward"]), reference)
        rms, mx = the_loop.errors(result, diverged)
        rows += [{"model": model, "seed": s, "rms": r, "max": m} for s, r, m in zip(seeds, rms, mx)]
    return pd.DataFrame(rows).astype({"model": object})


FEEDFORWARD_MODELS = ("feedforward's GMS", "the plant's GMS")


def feedforward_summary(check: pd.DataFrame, runs: pd.DataFrame) -> pd.DataFrame:
    """:func:`feedforward_check` summarised: per model (its own GMS, the plant's) the mean RMS and maximum error
    with their intervals, the per-seed ratio of the RMS error to the P+FF's with its own model and to the
    switching SMC's on the same seed (``runs``: the Table 2 runs, ``real_table2_runs.csv``), each with its
    interval. Errors in m."""
    smc = runs[runs["scheme"] == "SMC"].set_index("seed")["rms"]
    own = check[check["model"] == FEEDFORWARD_MODELS[0]].set_index("seed")["rms"]
    rows = []
    for model in FEEDFORWARD_MODELS:
        c = check[check["model"] == model].set_index("seed")
        if len(c) < 2:
            raise ValueError(f"the feedforward check has {len(c)} run(s) with {model!r}; an interval needs 2")
        missing = sorted(set(c.index) - set(smc.index))
        if missing:
            raise ValueError(f"the Table 2 runs lack the SMC on the seed(s) {missing} of the feedforward check")
        row = {"model": model, "seeds": len(c)}
        for measure in ("rms", "max"):
            row[measure], row[f"{measure}_low"], row[f"{measure}_high"] = stats.interval(c[measure].to_numpy())
        row["over_own"], row["over_own_low"], row["over_own_high"] = stats.paired_ratio(
            c["rms"].to_numpy(), own.loc[c.index].to_numpy())
        row["over_smc"], row["over_smc_low"], row["over_smc_high"] = stats.paired_ratio(
            c["rms"].to_numpy(), smc.loc[c.index].to_numpy())
        rows.append(row)
    return pd.DataFrame(rows).astype({"model": object})


@dataclass(frozen=True, eq=False)
class ErrorTraces:
    """One reference run with every scheme on the real plant: time ``t`` (n,), the reference position (n,) and
    ``errors`` scheme label -> tracking error (n,) [m]."""

    t: np.ndarray
    reference: np.ndarray
    errors: dict

    def measures(self, period: float, transient: float) -> dict[str, tuple[float, float]]:
        """Scheme label -> (RMS, maximum) tracking error after ``transient`` [m] (:mod:`frictionlib.metrics`)."""
        return {label: (float(metrics.rms_error(e, period, transient)), float(metrics.max_error(e, period, transient)))
                for label, e in self.errors.items()}


def error_traces(loop, tuned: dict, seed: int, schemes=("P", "P_feedforward", "SMC", "SMC_boundary_layer")
                 ) -> ErrorTraces:
    """The tracking error of each scheme on one reference seed (the run behind the chapter's figure)."""

    reference = loop.reference([int(seed)])
    errors = {}
    for key in schemes:
        result, diverged = loop.run(loop.controller(parameters(key, tuned)), reference)
        if diverged[0]:
            raise RuntimeError(f"{key} diverged on seed {seed} on the real plant")
        errors[label(key)] = result.error[0]
    return ErrorTraces(t=reference.t, reference=reference.position[0], errors=errors)


# ---------------------------------------------------------------------------------------------
# Table 3 and the boundary layer on the real plant

def nominal_control_force(loop, params, reference) -> np.ndarray:
    """The P+FF's feedforward ``m xddot_d + f_GMS(x_d)`` along one reference run (n,) [N] (chapter 5's force)."""
    controller = PFeedforward(params, loop.friction_estimate)
    controller.reset(1, reference)
    return controller.feedforward[0].copy()


def table3_runs(loop, tuned: dict, noise, runs: int) -> pd.DataFrame:
    """P+FF and SMC with and without the input disturbance (module docstring): one row per scheme and run
    (run -1 the noise-free one), RMS and maximum error after the transient [m]."""

    reference = loop.reference([loop.design_seeds[0]])
    std = float(disturbance_std_from_nominal_force(noise.disturbance_fraction,
                                                   nominal_control_force(loop, tuned["P_feedforward"],
                                                                         reference))[0])
    seeds = tuple(noise.disturbance_seeds[:runs])
    if len(seeds) < runs:
        raise ValueError(f"noise.json holds {len(noise.disturbance_seeds)} disturbance seeds, table3_runs is {runs}")
    disturbance = gaussian_input_disturbance(std, reference.n_samples, loop.period, seeds,
                                             bandwidth=noise.disturbance_bandwidth,
                                             order=noise.disturbance_filter_order)
    rows = []
    for key in ("P_feedforward", "SMC"):
        controller = loop.controller(parameters(key, tuned))
        free, free_diverged = loop.run(controller, reference)
        rms, mx = loop.errors(free, free_diverged)
        rows.append({"scheme": key, "run": -1, "seed": -1, "std_N": 0.0, "rms": rms[0], "max": mx[0]})
        batch = reference.take(np.zeros(len(seeds), dtype=int))
        result, diverged = run_guarded(loop.plant, loop.controller(parameters(key, tuned)), batch, loop.divergence_limit,
                                       loop.substeps, input_disturbance=disturbance, record=(),
                                       threads=loop.threads)
        rms, mx = loop.errors(result, diverged)
        rows += [{"scheme": key, "run": i, "seed": s, "std_N": std, "rms": r, "max": m}
                 for i, (s, r, m) in enumerate(zip(seeds, rms, mx))]
    return pd.DataFrame(rows).astype({"scheme": object})


def table3_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per scheme and measure: the noise-free error, the mean disturbed error with its interval, the mean
    per-run ratio with its interval; and the row ``P+FF/SMC`` of the ratio of the two RMS ratios."""
    rows, ratios = [], {}
    for key in ("P_feedforward", "SMC"):
        r = runs[runs["scheme"] == key]
        free, noisy = r[r["run"] == -1].iloc[0], r[r["run"] >= 0].sort_values("run")
        for measure in ("rms", "max"):
            mean, low, high = stats.interval(noisy[measure].to_numpy())
            ratio = noisy[measure].to_numpy() / free[measure]
            rm, rl, rh = stats.interval(ratio)
            rows.append({"scheme": key, "measure": measure, "noise_free": free[measure], "disturbed": mean,
                         "disturbed_low": low, "disturbed_high": high, "ratio": rm, "ratio_low": rl,
                         "ratio_high": rh})
            if measure == "rms":
                ratios[key] = ratio
    rm, rl, rh = stats.interval(ratios["P_feedforward"] / ratios["SMC"])
    rows.append({"scheme": "P+FF/SMC", "measure": "rms", "noise_free": np.nan, "disturbed": np.nan,
                 "disturbed_low": np.nan, "disturbed_high": np.nan, "ratio": rm, "ratio_low": rl, "ratio_high": rh})
    return pd.DataFrame(rows).astype({"scheme": object, "measure": object})


def boundary_layer_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """The SMC with the layer against the switching SMC on the same seeds: the layer's mean errors and the
    paired ratios (layer over switching), each with its interval."""
    layer = runs[runs["scheme"] == "SMC_boundary_layer"].sort_values("seed")
    switching = runs[runs["scheme"] == "SMC"].sort_values("seed")
    if list(layer["seed"]) != list(switching["seed"]):
        raise ValueError("the layer and the switching SMC were not run on the same seeds")
    rows = []
    for measure in ("rms", "max"):
        mean, low, high = stats.interval(layer[measure].to_numpy())
        rm, rl, rh = stats.paired_ratio(layer[measure].to_numpy(), switching[measure].to_numpy())
        rows.append({"measure": measure, "layer": mean, "layer_low": low, "layer_high": high,
                     "switching": float(switching[measure].mean()), "ratio": rm, "ratio_low": rl, "ratio_high": rh})
    return pd.DataFrame(rows).astype({"measure": object})


def scorecard_rows(table2: pd.DataFrame, table3: pd.DataFrame, layer: pd.DataFrame) -> list[tuple]:
    """The scorecard's ``real.`` quantities (the names of chapters 3, 5 and 6 with the prefix)."""

    rows = [(f"real.{name}", *values) for name, *values in table2_rows(table2)]
    t3 = table3.set_index(["scheme", "measure"])
    for key, name in scheme_labels(("P_feedforward", "SMC")).items():
        r = t3.loc[(key, "rms")]
        rows.append((f"real.table3.{name}.ratio_rms", r["ratio"], r["ratio_low"], r["ratio_high"]))
    r = t3.loc[("P+FF/SMC", "rms")]
    rows.append(("real.table3.ratio.P+FF/SMC", r["ratio"], r["ratio_low"], r["ratio_high"]))
    bl = layer.set_index("measure")
    for measure in ("rms", "max"):
        r = bl.loc[measure]
        rows.append((f"real.bl.{measure}", r["layer"], r["layer_low"], r["layer_high"]))
        rows.append((f"real.bl.ratio_{measure}", r["ratio"], r["ratio_low"], r["ratio_high"]))
    return rows


# ---------------------------------------------------------------------------------------------
# the step

LOOP_PRODUCTS = (TUNED_FILE, "real_smc_design.json", "real_table2_runs.csv", "real_table2.csv",
                 "real_table3_runs.csv", "real_table3.csv", "real_boundary_layer.csv", "real_smc_band.csv",
                 "real_feedforward_check.csv", "scorecard_real.csv")


@pipeline.step("real_friction", needs=["real_friction_identification"], produces=list(LOOP_PRODUCTS))
def produce_real_comparison(config) -> None:
    """The paper's comparison on the plant with the tribometer's friction (chapter 9): Tables 2 and 3, the layer."""

    config.results.require(MODELS_FILE)
    settings = load_loop_settings(config)
    loop = real_loop(config, settings)
    protocol = TuningProtocol.from_config(config)
    design = smc_design(config.results, settings.design_part)
    results, tuning_seeds = tune(loop, design, protocol)
    entries = tuned_entries(results, protocol, loop, tuning_seeds)
    entries["description"] = (
        "Controller parameter sets tuned on the plant with the tribometer's friction (chapter 9; SI units) by "
        "chapter 3's procedure (frictionlib.book.ch03_smc_tuning.tuning, data/tracking.json): m = "
        f"{loop.mass:g} kg, T = {loop.period:g} s, {loop.substeps} plant steps per period, the friction the GMS "
        f"fitted to the tribometer record's {settings.plant_part}, the feedforward's the GMS fitted to its "
        f"{settings.design_part}; objective the mean RMS error over the reference seeds {list(tuning_seeds)}.")
    entries["SMC"]["description"] = (
        f"switching SMC: F_s, f_p, f_s identified from the tribometer record's {settings.design_part}, v1 by "
        "chapter 4's rule with its presliding distance (the largest over the design references), lambda the "
        f"least-error lambda*T in {list(protocol.bandwidth_period_range)} of chapter 3's sweep, eta stated")
    config.results.write_json(TUNED_FILE, entries)
    tuned = load_parameter_sets(config.results.require(TUNED_FILE))
    seeds = Table2Settings.from_config(config).seeds
    runs, band = run_schemes(loop, tuned, seeds, table2_keys())
    layer_runs, _ = run_schemes(loop, tuned, seeds, ("SMC_boundary_layer",))
    table2 = summary(runs, config.paper["table2"])
    runs = pd.concat([runs, layer_runs], ignore_index=True)
    t3_runs = table3_runs(loop, tuned, config.noise, settings.table3_runs)
    table3 = table3_summary(t3_runs)
    layer = boundary_layer_summary(runs)
    config.results.write_json("real_smc_design.json", {
        "description": ("The SMC's friction variables identified from the tribometer record's "
                        f"{settings.design_part} (F_s, f_p, f_s) and v1 from chapter 4's rule with its presliding "
                        "distance (the largest over the design references); SI units."), **design.to_dict()})
    config.results.write_csv("real_table2_runs.csv", runs)
    config.results.write_csv("real_table2.csv", table2)
    config.results.write_csv("real_table3_runs.csv", t3_runs)
    config.results.write_csv("real_table3.csv", table3)
    config.results.write_csv("real_boundary_layer.csv", layer)
    config.results.write_csv("real_smc_band.csv", band)
    config.results.write_csv("real_feedforward_check.csv", feedforward_check(loop, tuned, seeds))
    config.results.write_csv("scorecard_real.csv", scorecard.quantity_table(scorecard_rows(table2, table3, layer)))
