"""Every reading through the book's own Table 2, Table 3 and layer comparison (the pipeline step ``readings``).

Each reading (:mod:`.readings`) runs the claim families it changes with the
same code as the book's tables: Table 2 through
:func:`frictionlib.book.ch03_smc_tuning.table2.run_schemes` and
:func:`~frictionlib.book.ch03_smc_tuning.table2.summary` (the paper's three
schemes), Table 3 through chapter 5's batched runs
(:func:`~frictionlib.book.ch05_noise_robustness.common.run_blocks`,
:func:`~frictionlib.book.ch05_noise_robustness.table3.table3_summary`), the
layer through chapter 6's
:func:`~frictionlib.book.ch06_boundary_layer.experiments.paper_width_comparison`.
Every reading runs on the first ``references`` seeds of each family
(``data/readings.json``): the same references, disturbance and measurement
seeds for every reading (common random numbers), so two readings differ only
in what they read differently. Intervals: :mod:`frictionlib.stats`, as in the
book's tables.

Products (``data/results/``): ``readings_table2.csv``, ``readings_table3.csv``,
``readings_layer.csv`` (per reading and scheme: means, ratios and the error
shape max/RMS with their intervals), ``readings_runs.csv`` (every run's RMS
and maximum error) and ``scorecard_readings.csv`` (quantities
``reading.<id>.<the book's quantity name>``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import stats
from frictionlib.book import pipeline
from frictionlib.book.ch03_smc_tuning import table2 as t2
from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol
from frictionlib.book.ch05_noise_robustness import common as ch5
from frictionlib.book.ch05_noise_robustness import table3 as t3
from frictionlib.book.ch06_boundary_layer import experiments as ch6
from frictionlib.book.loop import TrackingLoop
from frictionlib.book.schemes import PAPER_KEYS, label
from frictionlib.book.scorecard import quantity_table
from frictionlib.controllers import PFeedforwardParams
from frictionlib.estimators import KalmanVelocity
from frictionlib.friction.gms import GMS
from frictionlib.units import MM
from frictionlib.book.ch03b_readings.controllers import MeasuredFeedforward, MultiplicativeNoise
from frictionlib.book.ch03b_readings.readings import Reading, Readings, load_readings, loop_variant

__all__ = ["TABLE2", "TABLE3", "LAYER", "RUNS", "SCORECARD", "REFERENCE_KEYS", "MeasuredFeedforwardLoop", "ReadingLoop",
           "reading_loop", "noise_signals", "noise_level", "table2_rows", "table3_rows", "layer_rows",
           "shape_interval", "run_reading", "scorecard_rows", "run_all", "produce_readings"]

TABLE2, TABLE3, LAYER, RUNS, SCORECARD = ("readings_table2.csv", "readings_table3.csv", "readings_layer.csv",
                                          "readings_runs.csv", "scorecard_readings.csv")


@dataclass(frozen=True, eq=False)
class MeasuredFeedforwardLoop(TrackingLoop):
    """The book's loop whose feedforward schemes drive their friction estimate by the measured motion."""

    def controller(self, params):
        if isinstance(params, PFeedforwardParams):
            return MeasuredFeedforward(params, self.friction_estimate)
        return super().controller(params)


@dataclass(frozen=True, eq=False)
class ReadingLoop:
    """What one reading runs: the tracking loop, the chapter 5 loop on the same plant, the parameter sets."""

    reading: Reading
    config: object
    tracking: TrackingLoop
    noise: ch5.NoiseLoop
    tuned: dict
    changes: dict


def reading_loop(config, reading: Reading, n_references: int) -> ReadingLoop:
    """The loops of ``reading`` on the first ``n_references`` pairs of chapter 5 (loop and feedforward applied)."""
    tuned, gms = config.results.tuned_controllers(), config.results.identified_gms()
    margin = TuningProtocol.from_config(config).gain_margin
    variant = loop_variant(config, tuned, reading, margin)
    cls = MeasuredFeedforwardLoop if reading.get("input") == "measured" else TrackingLoop
    tracking = cls.from_config(variant.config, GMS(gms))
    settings = config.section(ch5.SECTION, ch5.NoiseExperimentSettings)
    settings = dataclasses.replace(settings, reference_seeds=settings.reference_seeds[:n_references],
                                   sweep_pairs=min(settings.sweep_pairs, n_references))
    noise = ch5.noise_loop(variant.config, variant.tuned, gms, settings)
    noise = dataclasses.replace(noise, loop=tracking)
    return ReadingLoop(reading, variant.config, tracking, noise, variant.tuned, variant.changes)


def noise_signals(loop: ch5.NoiseLoop) -> dict:
    """The signals a noise reading takes its fraction of [N, or m read as N]: chapter 5's readings of the
    nominal force (:func:`~frictionlib.book.ch05_noise_robustness.table3.disturbance_readings`) and the mean
    ``|x_d|`` over every sample of every pair, in m and in mm."""
    readings = t3.disturbance_readings(loop).set_index("reading")["signal_N"]
    mean_x = float(np.mean(np.abs(loop.references.position)))
    return {"mean_abs_u_ff": float(readings["mean_abs_u_ff"]), "rms_u_ff": float(readings["rms_u_ff"]),
            "max_abs_u_ff": float(readings["max_abs_u_ff"]), "mean_abs_x_d_si": mean_x,
            "mean_abs_x_d_mm": mean_x * MM}


def noise_level(loop: ch5.NoiseLoop, reading: Reading) -> tuple[str, float]:
    """``(form, level)``: the disturbance of Table 3 under ``reading`` (the book's for a non-noise reading).

    ``force``: the std [N]; ``multiplicative``: the relative std; ``position``: the position noise std [m].
    """
    form = reading.get("form", "force")
    if form == "multiplicative":
        return form, loop.noise.disturbance_fraction
    signal = reading.get("signal", "mean_abs_u_ff")
    if form == "force" and signal == "mean_abs_u_ff":
        return form, loop.disturbance_std          # the book's level, its one computation
    return form, loop.noise.disturbance_fraction * noise_signals(loop)[signal]


def shape_interval(rms, mx) -> tuple:
    """The error shape max/RMS: the mean of the per-run ratios with its 95 % interval."""
    return stats.interval(np.asarray(mx, dtype=float) / np.asarray(rms, dtype=float))


# ---------------------------------------------------------------------------------------------
# the three families of one reading

def _diverged_rows(family: str, runs: pd.DataFrame, scheme_column: str, names) -> list[tuple]:
    """``<family>.<label>.diverged``: the share of diverged runs of each scheme that has any."""
    rows = []
    for key, name in names.items():
        share = float(runs[runs[scheme_column] == key]["diverged"].mean())
        if share > 0:
            rows.append((f"{family}.{name}.diverged", share))
    return rows


#: the conventional loops run beside the paper's schemes in every reading's Table 2 (a reference, not a claim:
#: the scorecard's "beyond the paper" table)
REFERENCE_KEYS = ("PD", "PD_feedforward")


def table2_rows(rl: ReadingLoop, seeds, paper) -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """Table 2 of the reading (the paper's schemes and the PD references of :data:`REFERENCE_KEYS`): the book's
    summary plus the shape, the per-run rows and the scorecard rows (the paper's schemes only). A scheme with diverged runs gets a row of its divergence only (no mean of an infinite error)."""
    every = PAPER_KEYS + REFERENCE_KEYS
    runs, _ = t2.run_schemes(rl.tracking, rl.tuned, seeds, schemes=every)
    diverged = _diverged_rows("table2", runs, "scheme", {k: label(k) for k in PAPER_KEYS})
    finite = [k for k in every if not runs[runs.scheme == k].diverged.any()]
    if "SMC" not in finite:
        raise ValueError(f"reading {rl.reading.id!r}: the SMC diverged, no ratio to it")
    table = t2.summary(runs, paper["table2"], schemes=finite)
    table["shape"], table["shape_low"], table["shape_high"] = np.array(
        [shape_interval(*(runs[runs.scheme == k][m].to_numpy() for m in ("rms", "max"))) for k in finite]).T
    lost = [{"scheme": k, "seeds": int((runs.scheme == k).sum()), "diverged": int(runs[runs.scheme == k].diverged.sum())}
            for k in every if k not in finite]
    table = pd.concat([table, pd.DataFrame(lost)], ignore_index=True) if lost else table
    rows = _scorecard_finite(table, [k for k in finite if k in PAPER_KEYS])
    per_run = pd.DataFrame({"family": "table2", "scheme": [label(k) for k in runs.scheme], "seed": runs.seed,
                            "condition": "noise-free", "rms": runs["rms"], "max": runs["max"],
                            "diverged": runs["diverged"]})
    return table, per_run, rows + diverged


def _scorecard_finite(table: pd.DataFrame, finite) -> list[tuple]:
    """:func:`~frictionlib.book.ch03_smc_tuning.table2.scorecard_rows` of the schemes that did not diverge."""
    full = table.set_index("scheme")
    stand_in = full.loc[finite[0]]
    filled = pd.DataFrame([full.loc[k] if k in finite else stand_in for k in PAPER_KEYS]).assign(scheme=list(PAPER_KEYS))
    keep = {f"table2.{label(k)}." for k in finite} | {f"table2.ratio.{label(k)}/SMC." for k in finite}
    return [r for r in t2.scorecard_rows(filled.reset_index(drop=True)) if any(r[0].startswith(n) for n in keep)]


def table3_rows(rl: ReadingLoop) -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """Table 3 of the reading: chapter 5's summary plus the disturbed shape; the per-run rows; the scorecard rows."""
    nl = rl.noise
    form, level = noise_level(nl, rl.reading)
    pairs = np.arange(nl.n_pairs)
    clean_blocks, noisy_blocks = [], []
    unit = nl.unit_disturbance(pairs)
    for key, lab in ch5.SCHEMES.items():
        params = rl.tuned[key]
        zero, labels = ch5.disturbance_cells(nl, [(0.0, ch5.WHITE)], scheme=lab)
        clean_blocks.append(ch5.RunBlock(rl.tracking.controller(params), labels, zero))
        _, noisy = ch5.disturbance_cells(nl, [(1.0, ch5.WHITE)], scheme=lab)
        noisy["std_N"] = level if form == "force" else np.nan
        controller, disturbance, estimator = rl.tracking.controller(params), np.zeros_like(unit), None
        if form == "force":
            disturbance = level * unit
        elif form == "multiplicative":
            controller = MultiplicativeNoise(controller, level, unit)
        else:
            sensor = dataclasses.replace(nl.noise, position_noise_std=level)
            estimator = KalmanVelocity.from_noise(sensor, rl.tracking.mass, unmodelled_force_state=True)
        noisy_blocks.append(ch5.RunBlock(controller, noisy, disturbance, estimator))
    _, clean = ch5.run_blocks(nl, clean_blocks)
    if form == "position":
        _, noisy = ch5.run_blocks(nl, noisy_blocks, measurement=(level, nl.noise.encoder_resolution))
    else:
        _, noisy = ch5.run_blocks(nl, noisy_blocks)
    runs = pd.concat([clean, noisy], ignore_index=True)
    per_run = pd.DataFrame({"family": "table3", "scheme": runs.scheme, "seed": runs.reference_seed,
                            "condition": np.where(runs.level == 0, "noise-free", "disturbed"),
                            "rms": runs.rms_error_m, "max": runs.max_error_m, "diverged": runs.diverged})
    diverged = _diverged_rows("table3", runs, "scheme", {lab: lab for lab in ch5.SCHEMES.values()})
    if diverged:      # a noise ratio of a diverged loop is undefined: the reading states its divergence only
        table = pd.DataFrame([{"scheme": lab, "n_pairs": nl.n_pairs, "form": form, "level": level,
                               "n_diverged": int(runs[runs.scheme == lab].diverged.sum())}
                              for lab in ch5.SCHEMES.values()])
        return table, per_run, diverged
    runs = ch5.paired_ratios(runs, ["scheme"], runs["level"] == 0)
    table = t3.table3_summary(runs)
    table.insert(2, "form", form)
    table.insert(3, "level", level)
    shapes = {lab: shape_interval(*(runs[(runs.scheme == lab) & (runs.level == 1)][f"{m}_error_m"].to_numpy()
                                    for m in ("rms", "max"))) for lab in ch5.SCHEMES.values()}
    for i, name in enumerate(("disturbed_shape", "disturbed_shape_low", "disturbed_shape_high")):
        table[name] = [shapes[s][i] for s in table.scheme]
    rows = [r for r in t3.scorecard_rows(nl, runs) if r[0].startswith("table3.")]
    return table, per_run, rows


def layer_rows(rl: ReadingLoop, n_references: int) -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """The layer comparison of the reading (switching law against the paper's layer): chapter 6's runs."""
    config = rl.config
    settings = ch6.settings(config)
    settings = dataclasses.replace(settings, comparison_seeds=settings.comparison_seeds[:n_references])
    params = dataclasses.replace(rl.tuned["SMC"], boundary_layer=None)
    width = ch6.paper_boundary_layer(params, ch6.paper_thickness(config))
    comparison = ch6.paper_width_comparison(rl.tracking.plant, params, settings, config.reference,
                                            rl.tracking.period, rl.tracking.substeps, width)
    comparison = comparison[comparison.law.isin(["switching", "paper"])]
    rows = ch6.scorecard_rows(comparison)
    ratios = {name[len("bl."):]: values for name, *values in rows
              if name in ("bl.ratio_rms", "bl.ratio_max", "bl.chattering_ratio")}
    table = []
    for law in ("switching", "paper"):
        part = comparison[comparison.law == law]
        row = {"law": law, "seeds": len(part)}
        for m in ("rms", "max"):
            row[m], row[f"{m}_low"], row[f"{m}_high"] = stats.interval(part[f"{m}_error_m"].to_numpy())
        row["shape"], row["shape_low"], row["shape_high"] = shape_interval(part.rms_error_m, part.max_error_m)
        for name, (value, low, high) in ratios.items():     # the layer over the switching law: on its row
            row[name], row[f"{name}_low"], row[f"{name}_high"] = (value, low, high) if law == "paper" else (
                np.nan, np.nan, np.nan)
        table.append(row)
    table = pd.DataFrame(table)
    per_run = pd.DataFrame({"family": "bl", "scheme": np.where(comparison.law == "paper", "SMC, boundary layer",
                                                                 "SMC"),
                            "seed": comparison.seed, "condition": "noise-free", "rms": comparison.rms_error_m,
                            "max": comparison.max_error_m, "diverged": False})
    return table, per_run, rows


# ---------------------------------------------------------------------------------------------
# all readings

def run_reading(config, reading: Reading, n_references: int) -> dict:
    """The families :attr:`Reading.families` of one reading: ``{family: (table, per_run, scorecard rows)}``."""
    rl = reading_loop(config, reading, n_references)
    out = {}
    if "table2" in reading.families:
        seeds = t2.Table2Settings.from_config(config).seeds[:n_references]
        out["table2"] = table2_rows(rl, seeds, config.paper)
    if "table3" in reading.families:
        out["table3"] = table3_rows(rl)
    if "bl" in reading.families:
        out["bl"] = layer_rows(rl, n_references)
    return out


def scorecard_rows(reading_id: str, rows) -> list[tuple]:
    """The book's scorecard rows of one reading under ``reading.<id>.``."""
    return [(f"reading.{reading_id}.{name}", *values) for name, *values in rows]


def run_all(config, readings: Readings | None = None) -> dict[str, pd.DataFrame]:
    """Every reading: the products of the step ``readings`` as data frames (file name -> table)."""
    readings = load_readings(config) if readings is None else readings
    tables = {TABLE2: [], TABLE3: [], LAYER: [], RUNS: []}
    quantities = []
    for reading in readings:
        results = run_reading(config, reading, readings.references)
        for family, product in (("table2", TABLE2), ("table3", TABLE3), ("bl", LAYER)):
            if family in results:
                table, per_run, rows = results[family]
                tables[product].append(table.assign(reading=reading.id))
                tables[RUNS].append(per_run.assign(reading=reading.id))
                quantities += scorecard_rows(reading.id, rows)
    out = {}
    for name, parts in tables.items():
        frame = pd.concat(parts, ignore_index=True)
        out[name] = frame[["reading"] + [c for c in frame.columns if c != "reading"]]
    out[SCORECARD] = quantity_table(quantities)
    return out


@pipeline.step("readings", needs=["tuning", "gms_identified"],
               produces=[TABLE2, TABLE3, LAYER, RUNS, SCORECARD])
def produce_readings(config) -> None:
    """Every reading of data/readings.json through Table 2, Table 3 and the layer comparison (chapter 3b)."""
    for name, frame in run_all(config).items():
        config.results.write_csv(name, frame)

