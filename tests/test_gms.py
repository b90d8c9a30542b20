"""GMS: steady sliding, presliding stiffness, memory, slip law, step size, batching, validation."""
import numpy as np
import pytest

from frictionlib.friction import GMS, GMSParams
from frictionlib.plant import simulate_open_loop
from frictionlib.params import read_json, write_json

PARAMS = GMSParams(k=[4e4, 3e4, 2e4, 1e4], alpha=[0.1, 0.2, 0.3, 0.4], Fc=1.0, Fs=1.4, Vs=1e-3,
                   delta=2.0, C=50.0, sigma2=0.4)
# a second set: other exponent, velocity strengthening (Fs < Fc), micro-damping on
OTHER = GMSParams(k=[9e4, 1e4], alpha=[0.7, 0.3], Fc=1.2, Fs=0.9, Vs=3e-4, delta=0.7, C=200.0,
                  sigma2=0.0, sigma1=[5.0, 1.0])


def triangle(points, dx):
    """Piecewise-linear path through ``points`` with increments of exactly ``dx`` (points on the grid)."""
    path = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = int(round(abs(b - a) / dx))
        path.extend(a + np.sign(b - a) * dx * np.arange(1, n + 1))
    return np.array(path)


@pytest.mark.parametrize("params", [PARAMS, OTHER], ids=["delta2", "delta0.7"])
def test_steady_sliding_is_stribeck_plus_viscous(params):
    # six decades of speed, both signs, one batched call (rows = speeds)
    speeds = np.concatenate([np.logspace(-6, 0, 13), -np.logspace(-6, 0, 13)])
    h, n = 2e-3, 50_001  # 100 s: even the slowest row slides 100 um, past every break point (56 um)
    x = speeds[:, None] * h * np.arange(n)[None, :]
    force = GMS(params).drive(x, h)
    np.testing.assert_allclose(force[:, -1], params.steady_sliding(speeds), rtol=1e-12)
    assert np.ptp(force[:, -1]) > 1.0  # the speeds span a real range of forces


def test_initial_presliding_stiffness_is_sum_k():
    h, dx = 1e-4, 1e-10
    x = dx * np.arange(200)  # 20 nm, far below the first break point (3.5 um)
    force = GMS(PARAMS).drive(x, h)
    stiffness = (force - PARAMS.sigma2 * dx / h)[1:] / x[1:]
    np.testing.assert_allclose(stiffness, PARAMS.k.sum(), rtol=1e-9)


def test_presliding_natural_frequency_through_the_plant():
    # a small step force keeps every element stuck: mass-spring with K = sum(k), m = 1 kg
    h, n, u0 = 1e-5, 40_000, 0.05
    run = simulate_open_loop(GMS(PARAMS), np.full(n, u0), 1.0, h)
    y = run["x"] - u0 / PARAMS.k.sum()
    crossings = np.flatnonzero(np.diff(np.sign(y)) > 0)
    period = np.diff(crossings).mean() * h
    np.testing.assert_allclose(1 / period, np.sqrt(PARAMS.k.sum()) / (2 * np.pi), rtol=2e-3)
    assert np.abs(run["f"]).max() < PARAMS.alpha[0] * PARAMS.Fs * 1.0001 + 2 * u0  # stayed in presliding


def test_minor_loop_closes_and_wipes_out():
    dx, h = 1e-8, 1e-4  # constant speed 0.1 mm/s on every segment
    A, a, b = 25e-6, 15e-6, 10e-6
    model = GMS(PARAMS)
    with_loop = model.drive(triangle([0.0, A, A - a, A, A + b], dx), h)
    direct = model.drive(triangle([0.0, A + b], dx), h)
    i_A = int(round(A / dx))
    n_loop = 2 * int(round(a / dx))
    # the minor loop is a real hysteresis loop: down and up branches differ at mid-loop
    down = with_loop[i_A + n_loop // 4]
    up = with_loop[i_A + n_loop - n_loop // 4]
    assert up - down > 0.05
    # it closes at its starting point ...
    assert abs(with_loop[i_A + n_loop] - with_loop[i_A]) < 1e-12
    # ... and the curve then continues on the virgin branch as if the loop never happened
    np.testing.assert_allclose(with_loop[i_A + n_loop:], direct[i_A:], rtol=0, atol=1e-12)


def test_nested_loops_return_to_the_branch_they_left():
    dx, h = 1e-8, 1e-4
    model = GMS(PARAMS)
    # big reversal, then on the way down a nested minor loop, then continue down
    path = triangle([0.0, 30e-6, 10e-6, 16e-6, 10e-6, -20e-6], dx)
    plain = triangle([0.0, 30e-6, -20e-6], dx)
    f_path, f_plain = model.drive(path, h), model.drive(plain, h)
    i_split = int(round((30e-6 + 20e-6) / dx))  # index of x = 10 um on the descending branch
    n_loop = 2 * int(round(6e-6 / dx))
    np.testing.assert_allclose(f_path[i_split + n_loop:], f_plain[i_split:], rtol=0, atol=1e-12)


def test_slip_relaxation_is_the_exact_exponential():
    h, n1, n2 = 1e-4, 5000, 2000
    v1, v2 = 2e-4, 3e-3
    x = np.concatenate([v1 * h * np.arange(n1 + 1), v1 * h * n1 + v2 * h * np.arange(1, n2 + 1)])
    force = GMS(PARAMS).drive(x, h)
    t = h * np.arange(1, n2 + 1)
    s1, s2 = PARAMS.stribeck(v1), PARAMS.stribeck(v2)
    expected = s2 + PARAMS.sigma2 * v2 + (s1 - s2) * np.exp(-PARAMS.C * t / abs(s2))
    np.testing.assert_allclose(force[n1 + 1:], expected, rtol=1e-10)
    assert s1 - s2 > 0.2  # the step moves the force visibly


def test_odd_symmetry_and_element_bound_under_irregular_motion():
    h = 1e-4
    t = h * np.arange(30_000)
    x = 40e-6 * np.sin(2 * np.pi * 0.7 * t) + 15e-6 * np.sin(2 * np.pi * 3.1 * t + 1.0) \
        + 2e-6 * np.sin(2 * np.pi * 17.0 * t)
    model = GMS(PARAMS)
    state = model.initial_state(1)
    f = model.drive(x, h, state=state)
    np.testing.assert_allclose(model.drive(-x, h), -f, rtol=0, atol=1e-14)
    # the drive left the state where it ended: every element within its largest capacity
    assert np.all(np.abs(state[0][0]) <= PARAMS.alpha * max(PARAMS.Fs, PARAMS.Fc) * (1 + 1e-12))
    v = np.diff(x, prepend=x[0]) / h
    assert np.abs(f - PARAMS.sigma2 * v).max() <= max(PARAMS.Fs, PARAMS.Fc) * (1 + 1e-12)


@pytest.mark.parametrize("through_plant", [False, True], ids=["prescribed", "plant"])
def test_step_size_convergence_of_a_presliding_loop(through_plant):
    # halving h from 0.1 ms changes the loop by less than the stated tolerance
    tolerance = 5e-3 if through_plant else 1e-4  # relative to the largest force of the loop
    runs = []
    for h in (1e-4, 5e-5):
        n = int(round(2.0 / h))
        t = h * np.arange(1, n + 1)
        if through_plant:
            runs.append(simulate_open_loop(GMS(PARAMS), 1.2 * np.sin(2 * np.pi * t), 1.0, h)["f"])
        else:
            runs.append(GMS(PARAMS).drive(np.concatenate([[0.0], 20e-6 * np.sin(2 * np.pi * t)]), h)[1:])
    coarse, fine = runs[0], runs[1][1::2]
    change = np.abs(coarse - fine).max() / np.abs(fine).max()
    assert change < tolerance
    assert np.abs(fine).max() > 1.0  # the loop reaches well into partial slip


def test_per_run_parameter_rows_match_single_runs():
    h = 1e-4
    t = h * np.arange(5000)
    x = 30e-6 * np.sin(2 * np.pi * 2 * t)
    rows = [PARAMS, GMSParams(k=[1e5, 5e4, 2e4, 1e4], alpha=[0.25, 0.25, 0.25, 0.25], Fc=0.8, Fs=1.6,
                               Vs=2e-3, delta=1.5, C=20.0, sigma2=0.1)]
    batch = GMS(rows).drive(np.stack([x, x]), h)
    for b, p in enumerate(rows):
        np.testing.assert_array_equal(batch[b], GMS(p).drive(x, h))
    assert np.abs(batch[0] - batch[1]).max() > 0.1
    with pytest.raises(ValueError, match="batch"):
        GMS(rows).initial_state(3)


def test_json_round_trip(tmp_path):
    path = write_json(tmp_path / "gms.json", OTHER.to_dict())
    back = GMSParams.from_dict(read_json(path))
    for name in ("k", "alpha", "sigma1"):
        np.testing.assert_array_equal(getattr(back, name), getattr(OTHER, name))
    assert (back.Fc, back.Fs, back.Vs, back.delta, back.C, back.sigma2) == \
        (OTHER.Fc, OTHER.Fs, OTHER.Vs, OTHER.delta, OTHER.C, OTHER.sigma2)


GOOD = dict(k=[1e4, 2e4], alpha=[0.5, 0.5], Fc=1.0, Fs=1.5, Vs=1e-3, delta=2.0, C=10.0, sigma2=0.4)


@pytest.mark.parametrize("change, name", [
    (dict(k=[-1e4, 2e4]), "k"),
    (dict(k=[0.0, 2e4]), "k"),
    (dict(alpha=[0.5, 0.6]), "alpha"),
    (dict(alpha=[1.5, -0.5]), "alpha"),
    (dict(alpha=[0.5, 0.25, 0.25]), "alpha"),
    (dict(Vs=0.0), "Vs"),
    (dict(Vs=-1e-3), "Vs"),
    (dict(C=0.0), "C"),
    (dict(Fc=float("nan")), "Fc"),
    (dict(k=[np.nan, 1e4]), "k"),
    (dict(delta=-1.0), "delta"),
    (dict(sigma2=-0.1), "sigma2"),
    (dict(sigma1=[1.0]), "sigma1"),
    (dict(k=[[1e4, 2e4]]), "k"),
])
def test_validation_names_the_parameter(change, name):
    with pytest.raises(ValueError, match=name):
        GMSParams(**{**GOOD, **change})


def test_model_rejects_mixed_element_counts():
    three = GMSParams(**{**GOOD, "k": [1e4, 1e4, 1e4], "alpha": [0.2, 0.3, 0.5]})
    with pytest.raises(ValueError, match="params"):
        GMS([GMSParams(**GOOD), three])


# --- an element that saturates while loaded against the motion (the clamp) ------------------

def _slow_then_fast_reversal(slow, fast, h, n_slow, n_fast):
    """Slide at -slow for n_slow steps, then at +fast: the capacity drops at the reversal."""
    v = np.concatenate([np.full(n_slow, -slow), np.full(n_fast, fast)])
    return v, v * h


def _element_history(model, v, dx, h):
    """Step the model by hand: element forces, slip flags and the capacity alpha_i |s(v)| per step."""
    state = model.initial_state(1)
    forces, slipping, capacity = [], [], []
    p = model.rows[0]
    for vk, dk in zip(v, dx):
        model.step(state, [dk], [vk], h)
        forces.append(state[0][0].copy())
        slipping.append(state[1][0].copy())
        capacity.append(p.alpha * abs(float(p.stribeck(vk))))
    return np.array(forces), np.array(slipping), np.array(capacity)


def test_the_clamp_keeps_an_unloading_element_stuck_at_its_capacity():
    h = 1e-5
    v, dx = _slow_then_fast_reversal(2e-4, 5e-3, h, 30_000, 2_000)   # |s| from 1.38 N to 1.0 N
    forces, slipping, capacity = _element_history(GMS(PARAMS), v, dx, h)
    after = slice(30_000, None)
    # never above its capacity ...
    assert np.all(np.abs(forces) <= capacity * (1 + 1e-12))
    # ... the capacity does clamp elements still loaded against the motion (the case exists here) ...
    against = forces[after] * v[after, None] < 0
    assert np.any(against & np.isclose(np.abs(forces[after]), capacity[after], rtol=1e-12))
    # ... and an element loaded against the motion never slips: it unloads elastically
    assert not np.any(slipping[after] & against)


def test_the_literal_readings_depart_from_the_clamp_as_their_equations_say():
    h = 1e-5
    v, dx = _slow_then_fast_reversal(2e-4, 5e-3, h, 30_000, 2_000)
    f_slip, s_slip, cap = _element_history(GMS(PARAMS, "slip"), v, dx, h)
    f_free, _, _ = _element_history(GMS(PARAMS, "unclamped"), v, dx, h)
    after = slice(30_000, None)
    # |F_i| reading: an element loaded against the motion is set slipping ...
    assert np.any(s_slip[after] & (f_slip[after] * v[after, None] < 0))
    # signed reading: no clamp, so an element's force exceeds the capacity the model gives it
    assert np.max(np.abs(f_free[after]) - cap[after]) > 0.01
    x = np.concatenate([[0.0], np.cumsum(dx)])
    clamp = GMS(PARAMS).drive(x, h)
    for reading in ("slip", "unclamped"):
        assert np.abs(GMS(PARAMS, reading).drive(x, h) - clamp).max() > 1e-3, reading


def test_the_three_readings_agree_where_the_capacity_does_not_change():
    flat = GMSParams(k=PARAMS.k, alpha=PARAMS.alpha, Fc=1.2, Fs=1.2, Vs=1e-3, delta=2.0, C=50.0, sigma2=0.4)
    h = 1e-5
    _, dx = _slow_then_fast_reversal(2e-4, 5e-3, h, 30_000, 2_000)
    x = np.concatenate([[0.0], np.cumsum(dx), np.cumsum(dx)[-1] - np.cumsum(dx[:5000])])
    forces = [GMS(flat, reading).drive(x, h) for reading in ("clamp", "slip", "unclamped")]
    np.testing.assert_array_equal(forces[1], forces[0])
    np.testing.assert_array_equal(forces[2], forces[0])


def test_an_unknown_reading_is_refused_by_name():
    with pytest.raises(ValueError, match="against_motion"):
        GMS(PARAMS, against_motion="literal")
    assert GMS(PARAMS).against_motion == "clamp"
