"""The presliding range (frictionlib.uncertainty_band.presliding_range), the book's stated value, its store reader."""
import dataclasses
import json
import shutil

import numpy as np
import pytest

from frictionlib.book.config import BookConfig
from frictionlib.book.ch02_friction_models import phenomena as fp
from frictionlib.friction import GMS, AsperityModel, CoulombViscous, CoulombViscousParams, GMSParams
from frictionlib.book.results import MissingResultError
from frictionlib.uncertainty_band import presliding_range

#: a GMS with a flat Stribeck curve: rate independent, its reversal branch is the virgin curve doubled (Masing)
FLAT = GMSParams(k=[4e4, 3e4, 2e4, 1e4], alpha=[0.1, 0.2, 0.3, 0.4], Fc=1.2, Fs=1.2, Vs=1e-3, delta=2.0, C=50.0,
                 sigma2=0.4)


def masing_distance(params, tolerance):
    """Displacement after a reversal from -Fc at which the Masing branch reaches Fc - tolerance, exactly."""
    d = np.linspace(0.0, 4 * np.max(params.alpha * params.Fc / params.k), 400_001)
    branch = -params.Fc + np.minimum(params.k * d[:, None], 2 * params.alpha * params.Fc).sum(axis=1)
    return d[np.argmax(branch >= params.Fc - tolerance)]


@pytest.mark.parametrize("tolerance", [0.1, 0.4])
def test_a_rate_independent_gms_gives_the_masing_distance_at_every_speed(tolerance):
    step = 1e-8
    result = presliding_range(GMS(FLAT), tolerance, [1e-4, 3e-3], leg=2e-4, reversals=3, step=step)
    np.testing.assert_allclose(result.sliding_level, FLAT.Fc + FLAT.sigma2 * result.speeds, rtol=1e-9)
    # the viscous term flips with the velocity at the reversal and cancels against the level
    np.testing.assert_allclose(result.branches, masing_distance(FLAT, tolerance), atol=1.5 * step)
    assert result.at(3e-3) == pytest.approx(masing_distance(FLAT, tolerance), abs=1.5 * step)


def test_contact_ageing_makes_the_plants_range_fall_with_speed():
    plant = BookConfig.load().plant
    speeds = [1e-4, 1e-2]
    aged = presliding_range(AsperityModel(plant), 0.4, speeds, reversals=4)
    fresh = presliding_range(AsperityModel(dataclasses.replace(plant, strength_gain=0.0)), 0.4, speeds, reversals=4)
    # a slow reversal gives the junctions time to grow stronger, so they need longer to yield
    assert aged.distance[0] > aged.distance[1] + 3e-6
    # without ageing the model is rate independent: the same distance up to the junction noise
    assert abs(fresh.distance[0] - fresh.distance[1]) < 1e-6
    # both are of the size of the elastic limits of the junctions (tens of µm)
    assert 5e-6 < fresh.distance.min() and aged.distance.max() < 40e-6


def test_bad_input_is_refused_by_name():
    gms = GMS(FLAT)
    with pytest.raises(TypeError, match="model"):
        presliding_range(FLAT, 0.4, [1e-3])
    with pytest.raises(ValueError, match="model"):
        presliding_range(GMS([FLAT, FLAT]), 0.4, [1e-3])
    with pytest.raises(ValueError, match="tolerance"):
        presliding_range(gms, 0.0, [1e-3])
    with pytest.raises(ValueError, match="speeds"):
        presliding_range(gms, 0.4, [1e-3, -1e-3])
    with pytest.raises(ValueError, match="step"):
        presliding_range(gms, 0.4, [1e-3], leg=1e-6, step=1e-7)
    with pytest.raises(ValueError, match="lengthen the leg"):
        presliding_range(gms, 0.1, [1e-3], leg=2e-5, step=1e-8)
    with pytest.raises(ValueError, match="tolerance"):
        # a tolerance as wide as the force swing would make every reversal count as sliding at once
        presliding_range(CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.0)), 2.5, [1e-3], leg=1e-4)
    result = presliding_range(gms, 0.4, [1e-3], leg=2e-4, reversals=2, step=1e-8)
    with pytest.raises(ValueError, match="speed"):
        result.at(2e-3)


def _inputs_with_few_surfaces(tmp_path, surfaces=2):
    """A copy of the book's input files with the band check repeated on fewer surfaces (a faster step)."""
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for path in BookConfig.load().inputs.glob("*.json"):
        shutil.copy(path, inputs / path.name)
    settings = json.loads((inputs / "friction_phenomena.json").read_text())
    settings["figure2"]["surfaces"] = surfaces
    (inputs / "friction_phenomena.json").write_text(json.dumps(settings))
    return inputs


def test_the_book_states_one_range_and_the_store_gives_it(tmp_path):
    config = BookConfig.load(_inputs_with_few_surfaces(tmp_path), tmp_path / "results")
    store = config
    with pytest.raises(MissingResultError, match=r"presliding_range\.json is missing"):
        store.results.presliding_range()
    fp.steps.produce_friction_phenomena(store)
    scan, settings = fp.book_presliding_range(config)
    assert store.results.presliding_range() == scan.at(settings.speed)
    record = store.results.read_json("presliding_range.json")
    assert record["tolerance"] == fp.v1_tolerance(config) == config.section("v1_design")["tolerance"]
    quantities = store.results.read_csv("scorecard_friction.csv").set_index("quantity")["value"]
    assert quantities["presliding.range"] == pytest.approx(store.results.presliding_range(), rel=1e-9)
    assert quantities["fig2.band_present"] == 1.0
    # the band check repeated on other populations of the plant's distributions
    assert quantities["fig2.surfaces"] == 2 and quantities["fig2.band_share"] == 1.0
    np.testing.assert_array_equal(fp.figure2_surfaces(config), [True, True])
