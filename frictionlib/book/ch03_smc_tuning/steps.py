"""The pipeline steps of chapter 3: ``tuning`` and ``table2`` (and the products they write).

``tuning`` (needs ``gms_identified`` and ``v1_law``, chapter 4's design law):

- ``controllers_tuned.json``: the tuned parameter sets, the registry's JSON
  (``name -> {"type": ..., params}``), read by chapters 4-9 through
  ``config.results.tuned(key)``;
- ``tuning_trace.csv``: every objective evaluation of the four gain searches;
- ``tuning_gain_lines.csv``: the error along lines through the tuned gains;
- ``tuning_smc_sweeps.csv``: the SMC's ``lambda`` and ``eta`` sweeps;
- ``smc_variables.json``: the SMC's friction variables and the data behind them.

``table2`` (needs ``tuning``):

- ``table2_runs.csv``: every scheme on every seed at every plant step of the check;
- ``table2.csv``: the paper's Table 2, ours beside theirs (:func:`.table2.summary`);
- ``smc_band.csv``: how often the plant's friction leaves the SMC's band;
- ``initial_offset.csv``: the tuned loops started off the reference;
- ``scorecard_tracking.csv``: the scorecard's quantities of chapter 3;
- ``figure7.png``: the paper's Figure 7 redone (the README's picture).
"""
from __future__ import annotations

import pandas as pd

from frictionlib.book import pipeline
from frictionlib.book import scorecard
from frictionlib import stability
from frictionlib.friction.gms import GMS
from frictionlib.book.pipeline import Product
from frictionlib.book.ch03_smc_tuning.checks import figure_run, offset_sweep
from frictionlib.book.loop import TrackingLoop
from frictionlib.book.schemes import label
from frictionlib.book.ch03_smc_tuning.smc_design import SMCVariables, plant_smc_variables
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings, run_schemes, scorecard_rows, summary
from frictionlib.book.ch03_smc_tuning.tuning import GAIN_SCHEMES, CandidateRuns, TuningProtocol, gain_lines, smc_sweep_table, trace_table, tune_all, tuned_entries
from frictionlib.book.ch03_smc_tuning import figures as draw

__all__ = ["TUNED", "SMC_VARIABLES", "read_smc_variables", "tracking_loop", "produce_tuning",
           "produce_table2"]

TUNED = "controllers_tuned.json"
SMC_VARIABLES = "smc_variables.json"


def read_smc_variables(store) -> SMCVariables:
    """The SMC's friction variables of the tuning step (``smc_variables.json``)."""
    return SMCVariables.from_dict(store.read_json(SMC_VARIABLES), source=str(store.path(SMC_VARIABLES)))


def tracking_loop(config, substeps: int | None = None) -> TrackingLoop:
    """The chapter's loop with the feedforward's friction estimate read from the store (the identified GMS)."""
    return TrackingLoop.from_config(config, GMS(config.results.identified_gms()), substeps=substeps)


@pipeline.step("tuning", needs=["gms_identified", "v1_law"],
               produces=[TUNED, "tuning_trace.csv", "tuning_gain_lines.csv", "tuning_smc_sweeps.csv", SMC_VARIABLES])
def produce_tuning(config) -> None:
    """The tuned gains of every scheme and the SMC variables (chapter 3), from the identified GMS and the v1 law."""
    loop = tracking_loop(config)
    protocol = TuningProtocol.from_config(config)
    seeds = loop.design_seeds
    if protocol.n_tuning_seeds > len(seeds):
        raise ValueError(f"tracking.json: n_tuning_seeds ({protocol.n_tuning_seeds}) exceeds the {len(seeds)} "
                         "design seeds of reference_random.json")
    variables = plant_smc_variables(config.friction_model(), config.results.v1_law(), loop.reference(seeds), seeds,
                                    loop.transient, protocol.speed_points, protocol.fluctuation_sigmas)
    runs = CandidateRuns(loop, seeds[:protocol.n_tuning_seeds])
    results = tune_all(runs, variables, protocol)
    lines = gain_lines(runs, {k: results[k].params for k in GAIN_SCHEMES}, protocol)
    config.results.write_json(TUNED, tuned_entries(results, protocol, loop, runs.seeds, config.setup.plant))
    config.results.write_csv("tuning_trace.csv", trace_table(results))
    config.results.write_csv("tuning_gain_lines.csv", lines)
    config.results.write_csv("tuning_smc_sweeps.csv", smc_sweep_table(results["SMC"], runs.seeds))
    config.results.write_json(SMC_VARIABLES, {
        "description": f"The SMC's friction variables derived from the {config.setup.plant} plant by the pipeline step "
                       "'tuning' (frictionlib.book.ch03_smc_tuning.smc_design; SI units): v1 from the v1 law at "
                       "the design references, F_s and f_p from the steady-sliding envelope, f_s from the "
                       "break-away capacity.",
        **variables.to_dict()})


@pipeline.step("table2", needs=["tuning"],
               produces=["table2_runs.csv", "table2.csv", "smc_band.csv", "initial_offset.csv",
                         "scorecard_tracking.csv", Product("figure7.png", atol=0.0)])
def produce_table2(config) -> None:
    """The paper's Table 2 over the seeds, the step-size check, the offset check and the Figure 7 run."""

    settings = Table2Settings.from_config(config)
    loop = tracking_loop(config)
    tuned = config.results.tuned_controllers()
    runs, band = run_schemes(loop, tuned, settings.seeds)
    frames = [runs]
    for check in settings.step_checks:
        finer, _ = run_schemes(loop.with_substeps(check.substeps), tuned, settings.seeds[:check.seeds],
                               check.schemes)
        frames.append(finer)
    runs = pd.concat(frames, ignore_index=True)
    table = summary(runs, config.paper["table2"])
    offsets = offset_sweep(loop, tuned, settings.offsets, settings.seeds[:settings.offset_seeds],
                           settings.offset_window)
    figure = figure_run(loop, tuned, settings.figure_seed)
    config.results.write_csv("table2_runs.csv", runs)
    config.results.write_csv("table2.csv", table)
    config.results.write_csv("smc_band.csv", band)
    config.results.write_csv("initial_offset.csv", offsets)
    rows = scorecard_rows(table) + [("fig7.drawn", float(figure.p_largest))]
    for key in ("P", "P_feedforward"):
        p = tuned[key]
        rows.append((f"tuning.{label(key)}.spectral_radius",
                     float(stability.spectral_radius(p.proportional_gain, p.derivative_gain, **loop.linear_loop))))
    rows.append(("tuning.SMC.bandwidth_period", float(tuned["SMC"].bandwidth) * loop.period))
    config.results.write_csv("scorecard_tracking.csv", scorecard.quantity_table(rows))
    draw.save_figure7(figure, config.results.figure_path("figure7.png"))


