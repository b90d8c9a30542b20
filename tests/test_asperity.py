"""The asperity-level plant model: parameter checks, analytical properties, reproducibility, symmetry."""
import dataclasses

import numpy as np
import pytest

from frictionlib.book.config import BookConfig
from frictionlib.friction import AsperityModel, AsperityParams
from frictionlib.params import read_json, write_json


@pytest.fixture(scope="module")
def plant_params():
    return BookConfig.load().plant


@pytest.mark.parametrize("field, value", [
    ("stiffness_total", -1e5),
    ("stiffness_cv", -0.1),
    ("aging_time", float("nan")),
    ("aging_time", 0.0),
    ("contact_size", 0.0),
    ("contact_size_spread", 1.0),
    ("gap_mean", -1e-6),
    ("sigma2", float("inf")),
    ("strength_gain", -0.5),
    ("yield_deflection_min", 0.0),
    ("yield_deflection_max", 1e-6),   # below the minimum
    ("n_junctions", 2.5),
    ("n_junctions", 0),
    ("seed", -1),
    ("seed", 1.5),
    ("initial_age", -1.0),
])
def test_bad_parameters_raise_naming_the_parameter(plant_params, field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(plant_params, **{field: value})


@pytest.mark.parametrize("value, error", [(None, TypeError), ("3", TypeError), (True, TypeError),
                                          (float("nan"), ValueError), (2 ** 53, ValueError)])
def test_a_bad_seed_raises_naming_the_seed(plant_params, value, error):
    with pytest.raises(error, match="seed"):
        AsperityParams(**{**BookConfig.load().plant.to_dict(), "seed": value})
    with pytest.raises(error, match=r"seeds\[1\]"):
        AsperityModel.from_seeds(plant_params, [plant_params.seed, value])


def test_population_seeds_are_validated_once_and_may_repeat(plant_params):
    model = AsperityModel.from_seeds(plant_params, np.array([4, 4, 7]))
    assert [p.seed for p in model.rows] == [4, 4, 7]
    with pytest.raises(TypeError, match="seeds"):
        AsperityModel.from_seeds(plant_params, 4)
    with pytest.raises(ValueError, match="seeds"):
        AsperityModel.from_seeds(plant_params, [])
    with pytest.raises(TypeError, match="params"):
        AsperityModel.from_seeds(plant_params.to_dict(), [1])


def test_unknown_key_and_mismatched_rows_are_refused(plant_params):
    with pytest.raises(ValueError, match="unknown parameter"):
        AsperityParams.from_dict({**plant_params.to_dict(), "stiffnes_total": 1.0})
    with pytest.raises(ValueError, match="n_junctions"):
        AsperityModel([plant_params, dataclasses.replace(plant_params, n_junctions=10)])
    model = AsperityModel.from_seeds(plant_params, [1, 2, 3])
    with pytest.raises(ValueError, match="batch"):
        model.initial_state(2)
    with pytest.raises(ValueError, match="h"):
        model.drive(np.zeros((3, 5)), np.array([1e-4, -1e-4, 1e-4]))


def test_plant_file_round_trip_and_magnitudes(plant_params, tmp_path):
    path = write_json(tmp_path / "p.json", plant_params.to_dict())
    assert AsperityParams.from_dict(read_json(path)) == plant_params
    model = AsperityModel(plant_params)
    # the physical setup asks for ~1e5 N/m and a static force of ~1.3-1.5 N
    assert 0.8e5 < model.virgin_stiffness()[0] < 1.2e5
    assert 1.3 < model.virgin_static_force()[0] < 1.6


def test_initial_stiffness_is_the_sum_of_junction_stiffnesses(plant_params):
    model = AsperityModel(plant_params)
    state = model.initial_state(1)
    k_sum = model.state_dict(state)["stiffness"].sum()
    assert model.virgin_stiffness()[0] == pytest.approx(k_sum, rel=1e-12)
    # a displacement far below the smallest elastic limit: purely elastic
    h, dx = 1e-3, 1e-9
    x = np.arange(101) * dx
    f = model.drive(x, h, state=state)
    viscous = plant_params.sigma2 * dx / h
    stiffness = (f[1:] - viscous) / x[1:]
    np.testing.assert_allclose(stiffness, k_sum, rtol=1e-9)


def test_virgin_curve_matches_the_analytical_elastoplastic_sum(plant_params):
    model = AsperityModel(plant_params)
    step, speed = 0.02e-6, 1e-3
    x = np.arange(0, 30e-6 + step / 2, step)
    f = model.drive(x, step / speed)
    expected = model.virgin_curve(x)[0] + plant_params.sigma2 * speed
    # ageing during the 30 ms of loading of 10 s old contacts is far below this
    np.testing.assert_allclose(f[1:], expected[1:], atol=1e-4)
    # and the curve saturates at the static capacity, with no junction broken yet
    assert f[-1] == pytest.approx(model.virgin_static_force()[0] + plant_params.sigma2 * speed, abs=1e-4)


def test_reproducible_from_seed_and_independent_of_the_batch(plant_params):
    t = np.arange(6000) * 1e-4
    x = 0.3e-3 * np.sin(2 * np.pi * 2.0 * t)
    single = AsperityModel(dataclasses.replace(plant_params, seed=11)).drive(x, 1e-4)
    again = AsperityModel(dataclasses.replace(plant_params, seed=11)).drive(x, 1e-4)
    batch = AsperityModel.from_seeds(plant_params, [7, 11, 13]).drive(np.tile(x, (3, 1)), 1e-4)
    np.testing.assert_array_equal(single, again)
    np.testing.assert_array_equal(batch[1], single)   # a run does not depend on its neighbours
    assert np.max(np.abs(batch[0] - batch[1])) > 0.01  # another seed is another surface


def test_friction_is_odd_in_the_motion(plant_params):
    # the model has no preferred direction: mirrored motion gives the negated force exactly
    model = AsperityModel.from_seeds(plant_params, [plant_params.seed] * 2)
    t = np.arange(4000) * 1e-4
    x = 0.2e-3 * (1 - np.cos(2 * np.pi * 3 * t)) + 1e-3 * t
    f = model.drive(np.vstack([x, -x]), 1e-4)
    np.testing.assert_array_equal(f[1], -f[0])


def test_junctions_renew_in_sliding_and_force_stays_bounded(plant_params):
    model = AsperityModel(plant_params)
    state = model.initial_state(1)
    step, speed = 0.25e-6, 1e-3
    x = np.arange(int(2e-3 / step)) * step
    f = model.drive(x, step / speed, state=state)
    st = model.state_dict(state)
    # 2 mm of sliding is ~25 contact sizes: every slot has been renewed many times
    assert st["generation"].min() >= 5
    # the force is the sum over the junctions of the state plus the viscous term
    p = plant_params
    assert f[-1] == pytest.approx((st["stiffness"] * st["deflection"]).sum() + p.sigma2 * speed, rel=1e-12)
    # no junction is loaded beyond its aged elastic limit or slipped beyond its contact size
    lim = st["yield_deflection"] * p.aging_factor(st["age"])
    assert np.all(np.abs(st["deflection"]) <= lim + 1e-18)
    assert np.all(np.abs(st["plastic_slip"][st["attached"]]) < st["contact_size"][st["attached"]])
    # detached slots carry no force
    assert np.all(st["deflection"][~st["attached"]] == 0.0)


def test_per_run_step_equals_the_shared_step(plant_params):
    model = AsperityModel.from_seeds(plant_params, [3, 4])
    x = np.tile(np.linspace(0, 0.2e-3, 2001), (2, 1))
    shared = model.drive(x, 1e-4)
    per_run = model.drive(x, np.array([1e-4, 1e-4]))
    np.testing.assert_array_equal(shared, per_run)


def test_steady_sliding_agrees_with_the_renewal_reward_estimate(plant_params):
    # independent check of the sliding regime: simulation vs the closed-form estimate
    speeds = np.array([0.1e-3, 1e-3, 10e-3])
    step, travel = 0.25e-6, 3e-3
    x = np.arange(int(travel / step) + 1) * step
    model = AsperityModel.from_seeds(plant_params, [plant_params.seed] * speeds.size)
    f = model.drive(np.tile(x, (speeds.size, 1)), step / speeds)[:, int(1e-3 / step):].mean(axis=1)
    np.testing.assert_allclose(f, plant_params.steady_sliding_estimate(speeds), rtol=0.03)
    # and the estimate itself is a Stribeck-like curve with the viscous term on top
    est = plant_params.steady_sliding_estimate(np.array([1e-6, 1e-3, 1.0]))
    assert est[0] > est[1] and est[2] > est[1]
    assert plant_params.steady_sliding_estimate(-1e-3) == -plant_params.steady_sliding_estimate(1e-3)
