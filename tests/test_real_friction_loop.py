"""Chapter 9's closed loop on real friction: the plant and the designs come from the stored identification,
the tables use the book's definitions, the scorecard gets every quantity it asks for."""
import numpy as np
import pytest

from frictionlib.book import scorecard
from frictionlib.book.config import BookConfig
from frictionlib.book import ch09_real_friction as rf
from frictionlib.book.ch09_real_friction import loop as real_plant
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings

CONFIG = BookConfig.load()
SETTINGS = real_plant.load_loop_settings(CONFIG)
#: the quantities the scorecard reads from scorecard_real.csv (the assignment of chapter 9)
QUANTITIES = [f"real.table2.{s}.{m}" for s in ("P", "P+FF", "SMC") for m in ("rms", "max")] + [
    "real.table2.ratio.P/SMC.rms", "real.table2.ratio.P+FF/SMC.rms", "real.table3.P+FF.ratio_rms",
    "real.table3.SMC.ratio_rms", "real.table3.ratio.P+FF/SMC", "real.bl.rms", "real.bl.max", "real.bl.ratio_rms",
    "real.bl.ratio_max"]


@pytest.fixture(scope="module")
def loop():
    return real_plant.real_loop(CONFIG, SETTINGS)


def test_the_real_loop_is_the_books_loop_with_the_records_friction(loop):
    assert loop.mass == CONFIG.setup.plant_mass and loop.period == CONFIG.setup.control_period
    assert loop.substeps == CONFIG.setup.substeps and loop.reference_params == CONFIG.reference
    plant = rf.stored_model(CONFIG.results, "GMS", SETTINGS.plant_part)
    design = rf.stored_model(CONFIG.results, "GMS", SETTINGS.design_part)
    x = np.linspace(0.0, 3e-4, 300)
    # the plant is the first half's GMS without its offset; the feedforward's model is the second half's
    np.testing.assert_allclose(loop.plant.friction.drive(x, 1e-3), plant.predict(x, 1e-3) - plant.offset)
    np.testing.assert_allclose(loop.friction_estimate.drive(x, 1e-3), design.predict(x, 1e-3) - design.offset)
    mismatch = real_plant.model_mismatch(loop, rf.tribometer_record(CONFIG, rf.load_settings(CONFIG)[0]))
    assert 0 < mismatch["rms"] < mismatch["max"] < 0.2 * mismatch["plant_Fc"]


def test_the_smc_is_designed_from_the_other_half(loop):
    tuned = real_plant.tuned_sets(CONFIG.results)
    design = real_plant.smc_design(CONFIG.results, SETTINGS.design_part)
    smc = tuned["SMC"]
    assert float(smc.static_friction) == design.static_friction
    assert float(smc.presliding_velocity) == design.presliding_velocity
    # the identified band covers the plant's sliding level, and f_s its largest force
    fc = float(loop.plant.friction.params.Fc)
    assert abs(fc - design.static_friction) <= design.sliding_uncertainty < fc
    assert design.presliding_uncertainty >= fc
    layered = tuned["SMC_boundary_layer"]
    assert float(layered.boundary_layer) == pytest.approx(float(layered.bandwidth) * 2e-5)


def test_the_stored_tables_use_the_books_seeds_and_the_scorecard_gets_every_quantity():
    runs = CONFIG.results.read_csv("real_table2_runs.csv")
    seeds = Table2Settings.from_config(CONFIG).seeds
    for scheme in real_plant.SCHEMES + ("SMC_boundary_layer",):
        assert list(runs[runs["scheme"] == scheme]["seed"]) == list(seeds)
    assert not runs["diverged"].any()
    quantities = scorecard.read_quantities(CONFIG.results)
    for name in QUANTITIES:
        q = quantities[name]
        assert q.has_interval and q.low <= q.value <= q.high, name
    t3 = CONFIG.results.read_csv("real_table3_runs.csv")
    assert (t3["run"] == -1).sum() == 2 and (t3["run"] >= 0).sum() == 2 * SETTINGS.table3_runs


def test_a_perfect_model_helps_the_feedforward_but_does_not_close_the_gap():
    check = CONFIG.results.read_csv("real_feedforward_check.csv")
    mismatched = check[check["model"] == "feedforward's GMS"]["rms"].to_numpy()
    perfect = check[check["model"] == "the plant's GMS"]["rms"].to_numpy()
    assert np.mean(perfect) < np.mean(mismatched)
    smc = CONFIG.results.read_csv("real_table2.csv").set_index("scheme").loc["SMC", "rms"]
    assert np.mean(perfect) > smc


def test_the_error_traces_of_one_reference(loop):
    traces = real_plant.error_traces(loop, real_plant.tuned_sets(CONFIG.results), SETTINGS.figure_seed,
                                     schemes=("P", "SMC"))
    rms = {k: np.sqrt(np.mean(e[traces.t >= loop.transient] ** 2)) for k, e in traces.errors.items()}
    assert rms["SMC"] < rms["P"]
    assert traces.t.shape == traces.reference.shape == traces.errors["P"].shape
