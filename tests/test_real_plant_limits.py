"""Chapter 9's plant limits: each variant changes what it says and nothing else; the stored table's verdicts
follow from its intervals; its first row is the chapter's own plant."""
import dataclasses

import numpy as np
import pytest

from frictionlib import stats, verdicts
from frictionlib.book.config import BookConfig
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings
from frictionlib.book.ch09_real_friction import limits
from frictionlib.book.ch09_real_friction import loop as real_plant
from frictionlib.friction import GMS

CONFIG = BookConfig.load()
SETTINGS = CONFIG.section("real_friction", limits.PlantLimitSettings, key="plant_limits")
TOLERANCE = CONFIG.section("scorecard")["tolerance"]


@pytest.fixture(scope="module")
def loop():
    return real_plant.real_loop(CONFIG, real_plant.load_loop_settings(CONFIG))


@pytest.fixture(scope="module")
def variants(loop):
    return limits.plant_variants(loop.plant.friction.params, loop.friction_estimate.params, 2.0, 2.5e-4, 1.6e-2,
                                 SETTINGS)


def test_every_limit_has_its_variants_and_the_identified_plant_comes_first(variants, loop):
    assert [v.limit for v in variants][0] == "as identified"
    assert {v.limit for v in variants} == set(limits.LIMITS)
    assert variants[0].plant is loop.plant.friction.params and variants[0].smc_scale == 1.0


def test_each_variant_changes_what_it_says(variants, loop):
    plant, ff = loop.plant.friction.params, loop.friction_estimate.params
    by = {v.name: v for v in variants}
    only, both = by["forces x2, the plant only"], by["forces x2, the plant and the design"]
    for v in (only, both):
        np.testing.assert_allclose([v.plant.Fc, v.plant.Fs, v.plant.C], [2 * plant.Fc, 2 * plant.Fs, 2 * plant.C])
        np.testing.assert_allclose(v.plant.k, 2 * plant.k)
        np.testing.assert_array_equal(v.plant.alpha, plant.alpha)
    assert only.feedforward is ff and only.smc_scale == 1.0
    assert both.feedforward.Fc == 2 * ff.Fc and both.smc_scale == 2.0
    x = np.linspace(0, 3e-4, 301)        # the force-displacement curve scaled in force, its distances kept
    np.testing.assert_allclose(GMS(both.plant).drive(x, 1e-3), 2 * GMS(plant).drive(x, 1e-3), rtol=1e-12)
    stiff = by["stiffness x5"]
    np.testing.assert_allclose(stiff.plant.k, 5 * plant.k)
    assert (stiff.plant.Fc, stiff.plant.C, stiff.feedforward) == (plant.Fc, plant.C, ff)
    assert by["C = 1000 N/s"].plant.C == 1000.0 and by["C = 1000 N/s"].plant.Fc == plant.Fc


def test_the_extrapolations_hold_the_identified_level_at_the_identified_speed(variants, loop):
    level = loop.plant.friction.params.Fc
    by = {v.name: v for v in variants}
    weak = by[f"weakening to {SETTINGS.weakening_fraction:g} of the level"].plant
    assert abs(float(weak.steady_sliding(2.5e-4)) / level - 1) < 0.03        # within 3 % where identified
    assert float(weak.steady_sliding(1.6e-2)) == pytest.approx(SETTINGS.weakening_fraction * level, rel=1e-6)
    strong = by[f"strengthening by {SETTINGS.strengthening_fraction:g} of the level at the references' speed"].plant
    assert float(strong.steady_sliding(1.6e-2)) == pytest.approx((1 + SETTINGS.strengthening_fraction) * level,
                                                                 rel=1e-6)
    assert abs(float(strong.steady_sliding(2.5e-4)) / level - 1) < 0.01


def test_bad_readings_are_refused(loop):
    plant, ff = loop.plant.friction.params, loop.friction_estimate.params
    with pytest.raises(ValueError, match="load_ratio"):
        limits.plant_variants(plant, ff, 0.0, 2.5e-4, 1.6e-2, SETTINGS)
    with pytest.raises(ValueError, match="flat"):
        limits.plant_variants(dataclasses.replace(plant, Fs=2 * plant.Fc), ff, 2.0, 2.5e-4, 1.6e-2, SETTINGS)
    with pytest.raises(ValueError, match="seeds"):
        dataclasses.replace(SETTINGS, seeds=5)
    with pytest.raises(ValueError, match="stiffness_factors"):
        dataclasses.replace(SETTINGS, stiffness_factors=(0.5,))
    with pytest.raises(ValueError, match="weakening_fraction"):
        dataclasses.replace(SETTINGS, weakening_fraction=1.0)


def test_on_a_flat_curve_the_attraction_constant_cannot_act(variants, loop):
    tuned = real_plant.tuned_sets(CONFIG.results)
    seeds = Table2Settings.from_config(CONFIG).seeds[:3]
    by = {v.name: v for v in variants}
    chosen = [variants[0], by["C = 1 N/s"], by["C = 1000 N/s"], by["stiffness x5"]]
    table = limits.limit_table(loop, tuned, chosen, seeds, CONFIG.paper["table2"], TOLERANCE)
    cols = ["P/SMC", "P/SMC low", "P/SMC high", "P+FF/SMC", "SMC rms"]
    np.testing.assert_array_equal(table.loc[1, cols].to_numpy(float), table.loc[0, cols].to_numpy(float))
    np.testing.assert_array_equal(table.loc[2, cols].to_numpy(float), table.loc[0, cols].to_numpy(float))
    assert table.loc[3, "P/SMC"] != table.loc[0, "P/SMC"]                   # the stiffness does act
    assert not table.loc[1:2, "P/SMC verdict changed"].any()


def test_the_stored_table_decides_by_the_verdict_rule_and_starts_from_the_chapters_plant():
    table = CONFIG.results.read_csv(limits.PRODUCT)
    assert list(table["limit"].unique()) == list(limits.LIMITS) and (table["seeds"] >= 20).all()
    paper = CONFIG.paper["table2"]
    for key, name in limits.CLAIMS.items():
        target = paper["P" if key == "P" else "P+FF"]["rms_error_mm"] / paper["SMC"]["rms_error_mm"]
        for _, r in table.iterrows():
            estimate = verdicts.Estimate(r[name], r[f"{name} low"], r[f"{name} high"])
            assert r[f"{name} verdict"] == verdicts.equivalence(estimate, target, TOLERANCE)
            assert r[f"{name} verdict changed"] == (r[f"{name} verdict"] != table.loc[0, f"{name} verdict"])
    # the identified plant's row is chapter 9's Table 2 on the same references
    runs = CONFIG.results.read_csv("real_table2_runs.csv")
    seeds = Table2Settings.from_config(CONFIG).seeds[:SETTINGS.seeds]
    pick = lambda key: runs[(runs["scheme"] == key) & runs["seed"].isin(seeds)].sort_values("seed")["rms"]
    for key, name in limits.CLAIMS.items():
        ratio = stats.paired_ratio(pick(key).to_numpy(), pick("SMC").to_numpy())
        np.testing.assert_allclose([table.loc[0, name], table.loc[0, f"{name} low"], table.loc[0, f"{name} high"]],
                                   ratio, rtol=1e-9)
