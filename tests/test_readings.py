"""Chapter 3b: the declared readings, what each changes, the verdicts across readings, the forensics."""
from __future__ import annotations

import copy
import json

import numpy as np
import pandas as pd
import pytest

from frictionlib import stability, verdicts
from frictionlib.book.config import BookConfig
from frictionlib.book.ch03b_readings import forensics, numbers
from frictionlib.book.ch03b_readings import readings as rd
from frictionlib.book.ch03b_readings.controllers import MeasuredFeedforward, MultiplicativeNoise
from frictionlib.book.ch03b_readings.experiments import noise_level, reading_loop
from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol
from frictionlib.controllers import PD, PDParams
from frictionlib.params import PACKAGE_DATA
from frictionlib.references import FilteredRandomParams, filtered_random


@pytest.fixture(scope="module")
def config():
    return BookConfig.load()


@pytest.fixture(scope="module")
def raw():
    return json.loads((PACKAGE_DATA / "readings.json").read_text())


@pytest.fixture(scope="module")
def declared(config):
    return rd.load_readings(config)


# --- the readings file --------------------------------------------------------------------------

def test_the_readings_file_is_complete_every_point_has_the_books_reading(declared):
    assert declared.readings[0].id == rd.BOOK
    assert declared.references >= 20
    for point in rd.POINTS:
        ids = [r.id for r in declared.of_point(point)]
        assert ids[0] == rd.BOOK and len(ids) >= 2, (point, ids)
    loop = {r.id for r in declared.of_point("loop")}
    assert {"fast_period", "presliding_damping", "gain_margin"} <= loop
    noise = {r.get("form") for r in declared.of_point("noise")}
    assert {"force", "multiplicative", "position"} <= noise
    assert {r.get("input") for r in declared.of_point("feedforward")} == {None, "measured"}


def test_every_reading_quotes_the_paper(declared):
    for r in declared:
        assert r.sentence.endswith(".") and len(r.sentence) > 40
        assert not any(c in r.label for c in "$\\")


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["readings"].pop(0), "book"),
    (lambda d: d["readings"][1].update(label="$T$ fast"), "plain text"),
    (lambda d: d["readings"][1].update(point="sampling"), "point"),
    (lambda d: d["readings"][1]["parameters"].update(signal="rms_u_ff"), "not parameters"),
    (lambda d: d["readings"][4]["parameters"].update(signal="control"), "multiplicative"),
    (lambda d: d["readings"][1].update(id="book"), "unique"),
    (lambda d: d.update(references=1), "at least 2"),
    (lambda d: d["readings"][0]["parameters"].update(period=1e-4), "book"),
])
def test_a_bad_readings_file_is_refused_naming_the_problem(raw, edit, match):
    bad = copy.deepcopy(raw)
    edit(bad)
    with pytest.raises((ValueError, TypeError), match=match):
        rd.parse_readings(bad)


def test_families_follow_the_point(declared):
    assert declared.get("book").families == rd.FAMILIES
    assert declared.get("fast_period").families == rd.FAMILIES
    assert declared.get("gain_margin").families == ("table2", "table3")   # the SMC and its layer are the book's
    assert declared.get("rms_u").families == ("table3",)
    assert declared.get("measured_ff").families == ("table2", "table3")


# --- a reading changes what it says it changes ------------------------------------------------------

def test_the_fast_period_loop_is_linearly_stable_with_the_books_gains_and_the_books_is_not(config, declared):
    tuned = config.results.tuned_controllers()
    fast = rd.loop_variant(config, tuned, declared.get("fast_period"), 2.0)
    book = rd.loop_variant(config, tuned, declared.get("book"), 2.0)
    for variant, stable in ((fast, True), (book, False)):
        setup = variant.config.setup
        for key in ("P", "P_feedforward"):
            kp = float(variant.tuned[key].proportional_gain)
            assert kp == float(tuned[key].proportional_gain)                 # the same tuned gains
            radius = stability.spectral_radius(kp, 0.0, mass=setup.plant_mass, viscous=0.4,
                                               period=setup.control_period, substeps=setup.substeps)
            assert (radius < 1.0) == stable, (key, setup.control_period, radius)
    assert fast.config.setup.plant_step <= config.setup.plant_step


def test_the_presliding_damping_reading_runs_the_lugre_plant_whose_linear_loop_is_damped(config, declared):
    variant = rd.loop_variant(config, config.results.tuned_controllers(), declared.get("presliding_damping"), 2.0)
    friction = variant.config.friction_model()
    assert type(friction).__name__ == "LuGre"
    sigma1 = float(variant.config.plant.sigma1)
    assert sigma1 > 100.0
    kp = float(variant.tuned["P"].proportional_gain)
    setup = variant.config.setup
    damped = stability.spectral_radius(kp, 0.0, mass=setup.plant_mass, viscous=sigma1 + variant.config.plant.sigma2,
                                       period=setup.control_period, substeps=setup.substeps)
    assert damped < 1.0


def test_the_gain_margin_reading_leaves_the_linear_p_loop_a_gain_margin_of_two(config, declared):
    margin = TuningProtocol.from_config(config).gain_margin
    variant = rd.loop_variant(config, config.results.tuned_controllers(), declared.get("gain_margin"), margin)
    kp = float(variant.tuned["P"].proportional_gain)
    assert kp == float(variant.tuned["P_feedforward"].proportional_gain)
    loop = {"mass": 1.0, "viscous": 0.4, "period": config.setup.control_period, "substeps": config.setup.substeps}
    assert stability.spectral_radius(kp, 0.0, **loop) < 1.0
    assert stability.spectral_radius(margin * kp * 0.999, 0.0, **loop) < 1.0
    assert stability.spectral_radius(margin * kp * 1.001, 0.0, **loop) > 1.0
    with pytest.raises(ValueError, match="margin"):
        rd.gain_margin_gain(0.5, **loop)


def test_the_noise_readings_set_the_levels_they_name(config, declared):
    rl = reading_loop(config, declared.get("book"), 3)
    nl = rl.noise
    assert noise_level(nl, declared.get("book")) == ("force", nl.disturbance_std)
    form, si = noise_level(nl, declared.get("position_si"))
    _, mm = noise_level(nl, declared.get("position_mm"))
    assert form == "force" and mm == pytest.approx(1e3 * si)
    mean_x = np.mean(np.abs(nl.references.position))
    assert si == pytest.approx(nl.noise.disturbance_fraction * mean_x)
    form, std = noise_level(nl, declared.get("measurement"))
    assert form == "position" and std == pytest.approx(si)
    assert noise_level(nl, declared.get("max_u"))[1] > noise_level(nl, declared.get("rms_u"))[1] > 0
    assert noise_level(nl, declared.get("multiplicative")) == ("multiplicative", nl.noise.disturbance_fraction)


def test_multiplicative_noise_scales_with_the_control():
    ref = filtered_random(FilteredRandomParams(cutoff_frequency=2.0, order=4, rms_amplitude=1e-3, duration=0.05,
                                              transient=0.0, ramp_duration=0.01, seeds=(1,)), seeds=[1, 2],
                          period=1e-3)
    xi = np.random.default_rng(0).standard_normal((2, ref.n_samples))
    noisy = MultiplicativeNoise(PD(PDParams(1000.0, 0.0)), 0.05, xi)
    noisy.reset(2, ref)
    for k, x in ((3, np.array([0.0, 1e-3])), (10, np.array([2e-3, -1e-3]))):
        u = noisy(k, x, np.zeros(2), ref)
        clean = noisy.last_clean
        np.testing.assert_allclose(u, clean * (1 + 0.05 * xi[:, k]))
        big = noisy(k, 10 * x - 9 * ref.position[:, k], np.zeros(2), ref)          # ten times the error
        np.testing.assert_allclose(big - noisy.last_clean, 10 * (u - clean), rtol=1e-9)
    with pytest.raises(ValueError, match="unit_noise"):
        MultiplicativeNoise(PD(PDParams(1.0, 0.0)), 0.05, xi[:, :5]).reset(2, ref)


def test_the_measured_feedforward_drives_its_estimate_by_the_measured_motion(config):
    from frictionlib.friction.gms import GMS
    from frictionlib.controllers import PFeedforwardParams
    gms = GMS(config.results.identified_gms())
    ref = filtered_random(config.reference, seeds=[1], duration=2.0, period=1e-3)
    c = MeasuredFeedforward(PFeedforwardParams(0.0, mass=1.0, friction_substeps=4), gms)
    c.reset(1, ref)
    for k in range(ref.n_samples):          # following the reference exactly: the estimate is the reference's
        c(k, ref.position[:, k], ref.velocity[:, k], ref)
    expected = gms.drive(ref.position[0], 1e-3)
    np.testing.assert_allclose(c.measured_friction[0, 200:], expected[200:], atol=0.05)
    c.reset(1, ref)
    for k in range(ref.n_samples):          # standing still: no friction is estimated
        c(k, np.zeros(1), np.zeros(1), ref)
    assert np.all(c.measured_friction == 0.0)


# --- verdicts across readings --------------------------------------------------------------------

def _fake(declared, values):
    """Quantities of every reading of Table 3's P+FF claim (value, low, high) from ``values``."""
    return {f"reading.{rid}.table3.P+FF.ratio_rms": v for rid, v in values.items()}


def test_the_across_readings_summary_follows_from_the_per_reading_verdicts(config, declared):
    spec = config.section("scorecard")
    claim = next(c for c in spec["claims"] if c["id"] == "t3_ff")
    from frictionlib.book.scorecard import paper_value
    target = paper_value(config.paper, claim["paper"])
    runs3 = [r.id for r in declared if "table3" in r.families]
    values = {rid: (1.0, 0.98, 1.02) for rid in runs3}
    values["multiplicative"] = (target, 0.99 * target, 1.01 * target)          # reproduces
    values["max_u"] = (0.8 * target, 0.6 * target, target)                     # straddles the band
    quantities = _fake(declared, values)
    only = {"claims": [claim], "tolerance": spec["tolerance"]}
    table = numbers.verdict_table(only, quantities, declared, "table3", config.paper)
    words = dict(zip(table.reading, table.verdict))
    assert words["multiplicative"] == verdicts.REPRODUCES
    assert words["max_u"] == verdicts.UNDECIDED
    assert words["book"] == verdicts.DOES_NOT
    summary = numbers.across(table, "t3_ff")
    assert summary.kind == "some" and summary.holds == ("multiplicative",)
    assert summary.undecided == ("max_u",)
    assert set(summary.fails) == set(runs3) - {"multiplicative", "max_u"}
    assert summary.text(declared.labels()).startswith("holds only under " + declared.get("multiplicative").label)
    quantities = _fake(declared, {rid: (1.0, 0.98, 1.02) for rid in runs3})
    table = numbers.verdict_table(only, quantities, declared, "table3", config.paper)
    assert numbers.across(table, "t3_ff").text() == "holds under no reading tried"


def test_a_diverged_scheme_does_not_reproduce_and_a_missing_quantity_is_an_error(config, declared):
    spec = config.section("scorecard")
    claim = next(c for c in spec["claims"] if c["id"] == "t2_ff_equal")
    word, est = numbers.reading_verdict(claim, {"reading.measured_ff.table2.P+FF.diverged": (1.0, np.nan, np.nan)},
                                        "measured_ff", "book", True, config.paper, 0.3)
    assert word == verdicts.DOES_NOT and est is None
    with pytest.raises(KeyError, match="fast_period"):
        numbers.reading_verdict(claim, {}, "fast_period", "book", True, config.paper, 0.3)


# --- forensics ------------------------------------------------------------------------------------

def test_the_most_consistent_reading_is_the_one_nearest_the_papers_shapes_and_levels():
    paper = pd.DataFrame({"artefact": ["a", "b"], "rms": [1.0, 2.0], "shape": [3.0, 3.0]})
    ours = pd.DataFrame({"reading": ["far", "far", "near", "near", "shape_only", "shape_only", "lost", "lost"],
                         "artefact": ["a", "b"] * 4,
                         "rms": [4.0, 8.0, 1.1, 1.8, 10.0, 20.0, np.inf, 2.0],
                         "shape": [6.0, 6.0, 3.1, 2.9, 3.0, 3.0, np.nan, 3.0]})
    scores = forensics.consistency(ours, paper).set_index("reading")
    assert scores.loc["far", "shape_distance"] == pytest.approx(np.log(2))
    assert scores.loc["far", "level_distance"] == pytest.approx(np.log(4))
    assert scores.loc["shape_only", "shape_distance"] == 0.0
    assert not np.isfinite(scores.loc["lost", "distance"])
    scores = scores.reset_index()
    assert forensics.most_consistent(scores) == "near"
    assert forensics.most_consistent(scores, by="shape_distance") == "shape_only"
    with pytest.raises(ValueError, match="by"):
        forensics.most_consistent(scores, by="rms")
    with pytest.raises(ValueError, match="column"):
        forensics.consistency(ours.drop(columns="shape"), paper)


def test_nearest_mechanism_and_implied_gains():
    assert forensics.nearest_mechanism(2.9, {"v_d": 2.8, "oscillation": 5.0, "spikes": 7.2}) == "v_d"
    assert forensics.nearest_mechanism(6.5, {"v_d": 2.8, "oscillation": 5.0, "spikes": 7.2}) == "spikes"
    with pytest.raises(ValueError, match="shape"):
        forensics.nearest_mechanism(-1.0, {"v_d": 2.8})
    paper = pd.DataFrame({"artefact": ["x"], "rms": [1e-4]})
    reference = pd.DataFrame({"signal": ["x_d", "v_d", "a_d"], "rms": [1e-3, 1e-2, 0.1]})
    gains = forensics.implied_gains(paper, reference, mass=2.0).iloc[0]
    assert gains["lambda_v"] == pytest.approx(100.0)
    assert gains["omega_a"] == pytest.approx(np.sqrt(1000.0))
    assert gains["kp_a"] == pytest.approx(2000.0)


def test_the_reference_derivative_shapes_are_those_of_a_smooth_signal(config):
    shapes = forensics.reference_shapes(config.reference, range(1, 6), config.setup.control_period)
    by = shapes.set_index("signal")
    assert by.loc["x_d", "rms"] == pytest.approx(config.reference.rms_amplitude, rel=0.2)
    for s in ("x_d", "v_d", "a_d"):
        assert 2.0 < by.loc[s, "shape"] < 4.5            # a Gaussian-like signal over a 9 s record
    assert by.loc["v_d", "rms"] / by.loc["x_d", "rms"] > 2 * np.pi * 0.5   # a 2 Hz low-pass


# --- the stored products of the step ------------------------------------------------------------

@pytest.fixture(scope="module")
def stored(config):
    return numbers.ReadingsResult.read(config.results)


def test_the_stored_quantities_carry_the_books_own_names(config, declared, stored):
    import glob
    book_names = set()
    for path in glob.glob(str(config.results.folder / "scorecard_*.csv")):
        if not path.endswith("scorecard_readings.csv"):
            book_names |= set(pd.read_csv(path).quantity)
    for name in stored.quantities:
        prefix, rid, rest = name.split(".", 2)
        assert prefix == "reading" and rid in declared.ids, name
        assert rest in book_names or rest.endswith(".diverged"), name
    for reading in declared:                     # every family a reading changes is in the table
        for family in reading.families:
            assert any(n.startswith(f"reading.{reading.id}.{family}.") for n in stored.quantities), (reading.id, family)


def test_every_stored_summary_follows_from_its_per_reading_verdicts(config, declared, stored):
    spec = config.section("scorecard")
    summaries = numbers.claim_summaries(spec, stored.quantities, declared, config.paper).set_index("claim_id")
    for family in rd.FAMILIES:
        table = numbers.verdict_table(spec, stored.quantities, declared, family, config.paper)
        for claim_id, part in table.groupby("claim_id"):
            words = dict(zip(part.reading, part.verdict))
            s = summaries.loc[claim_id]
            assert s.book == words["book"]
            holds = [r for r, w in words.items() if w == verdicts.REPRODUCES]
            assert s.holds == ",".join(holds)
            assert s.kind == ("all" if len(holds) == len(words) else "none" if not holds else "some")


def test_a_reading_that_leaves_a_family_takes_the_books_errors_there(declared, stored):
    errors = forensics.reading_errors(stored.runs, declared.ids).set_index(["reading", "artefact"])
    assert not errors.loc[("rms_u", "table2.P"), "own"]
    assert errors.loc[("rms_u", "table2.P"), "rms"] == errors.loc[("book", "table2.P"), "rms"]
    assert errors.loc[("rms_u", "table3.P+FF"), "own"]
    assert not np.isfinite(errors.loc[("measured_ff", "table2.P+FF"), "rms"])
