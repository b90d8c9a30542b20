"""LuGre: steady sliding, initial stiffness, exact presliding solution, stiff stability, step size, validation."""
import numpy as np
import pytest

from frictionlib.friction import LuGre, LuGreParams
from frictionlib.plant import simulate_open_loop
from frictionlib.book.config import BookConfig

TABLE1 = BookConfig.load().section("lugre_canudas1995", LuGreParams)


def test_table1_file_is_the_benchmark_set():
    # Canudas de Wit et al. 1995, Table 1: sigma1 = sqrt(sigma0), Fs/Fc = 1.5
    assert TABLE1.sigma0 == 1e5 and TABLE1.sigma1 == pytest.approx(np.sqrt(1e5), rel=1e-15)
    assert (TABLE1.sigma2, TABLE1.Fc, TABLE1.Fs, TABLE1.vs, TABLE1.delta) == (0.4, 1.0, 1.5, 1e-3, 2.0)


def test_steady_sliding_is_g_sign_plus_viscous():
    speeds = np.concatenate([np.logspace(-6, 0, 13), -np.logspace(-6, 0, 13)])
    h, n = 1e-2, 50_001  # slowest row slides 500 um, 33 bristle lengths Fs/sigma0 = 15 um
    x = speeds[:, None] * h * np.arange(n)[None, :]
    force = LuGre(TABLE1).drive(x, h)
    np.testing.assert_allclose(force[:, -1], TABLE1.steady_sliding(speeds), rtol=1e-9)
    assert np.ptp(force[:, -1]) > 1.0


def test_initial_stiffness_is_sigma0():
    h, dx = 1e-4, 1e-12
    x = dx * np.arange(1000)  # 1 nm: z/z_ss < 1e-4
    force = LuGre(TABLE1).drive(x, h)
    v = dx / h
    stiffness = (force - (TABLE1.sigma1 + TABLE1.sigma2) * v)[1:] / x[1:]
    np.testing.assert_allclose(stiffness, TABLE1.sigma0, rtol=1e-3)


def test_constant_speed_loading_matches_the_closed_form():
    # from z = 0 at constant v > 0: z(x) = z_ss * (1 - exp(-sigma0 * x / g(v)))
    h, v = 1e-4, 5e-4
    x = v * h * np.arange(400)
    force = LuGre(TABLE1).drive(x, h)
    g = TABLE1.g(v)
    z = g / TABLE1.sigma0 * (1 - np.exp(-TABLE1.sigma0 * x / g))
    dzdt = np.diff(z, prepend=0.0) / h
    expected = TABLE1.sigma0 * z + TABLE1.sigma1 * dzdt + TABLE1.sigma2 * v
    np.testing.assert_allclose(force[1:], expected[1:], rtol=1e-10)


@pytest.mark.parametrize("h", [1e-4, 1e-5])
def test_stiff_bristles_stay_bounded_in_fast_sliding(h):
    # 0.2 m/s peak speed: sigma0*|v|*h/g reaches 13 at h = 0.1 ms (explicit Euler would blow up)
    n = int(round(0.5 / h))
    t = h * np.arange(n)
    model = LuGre(TABLE1)
    state = model.initial_state(1)
    f = model.drive(0.01 * np.sin(2 * np.pi * 3.2 * t), h, state=state)
    assert np.all(np.isfinite(f))
    assert abs(state[0][0]) <= TABLE1.Fs / TABLE1.sigma0 * (1 + 1e-12)


def test_plant_runs_at_both_steps_agree():
    # mass driven into sliding and back through the plant at 0.1 ms and 10 us
    runs = {}
    for h in (1e-4, 1e-5):
        n = int(round(1.0 / h))
        t = h * np.arange(1, n + 1)
        runs[h] = simulate_open_loop(LuGre(TABLE1), 2.0 * np.sin(2 * np.pi * t), 1.0, h)
    coarse, fine = runs[1e-4]["x"], runs[1e-5]["x"][9::10]
    assert np.abs(fine).max() > 1e-2  # it really slides (cm)
    assert np.abs(coarse - fine).max() < 2e-3 * np.abs(fine).max()


def test_step_size_convergence_of_a_presliding_loop():
    tolerance = 1e-4  # relative to the largest force of the loop
    runs = []
    for h in (1e-4, 5e-5):
        t = h * np.arange(int(round(2.0 / h)) + 1)
        runs.append(LuGre(TABLE1).drive(12e-6 * np.sin(2 * np.pi * t), h))
    coarse, fine = runs[0], runs[1][::2]
    assert np.abs(coarse - fine).max() / np.abs(fine).max() < tolerance
    assert np.abs(fine).max() > 1.0


def test_per_run_rows_and_symmetry():
    h = 1e-4
    x = 2e-5 * np.sin(2 * np.pi * 5 * h * np.arange(4000))
    other = LuGreParams(sigma0=1e4, sigma1=10.0, sigma2=0.0, Fc=0.5, Fs=0.8, vs=1e-2, delta=1.0)
    batch = LuGre([TABLE1, other]).drive(np.stack([x, x]), h)
    np.testing.assert_array_equal(batch[1], LuGre(other).drive(x, h))
    np.testing.assert_allclose(LuGre(TABLE1).drive(-x, h), -batch[0], rtol=0, atol=1e-14)


@pytest.mark.parametrize("change, name", [
    (dict(sigma0=-1.0), "sigma0"),
    (dict(sigma1=-1.0), "sigma1"),
    (dict(sigma2=float("nan")), "sigma2"),
    (dict(vs=0.0), "vs"),
    (dict(Fc=0.0), "Fc"),
    (dict(Fs=float("inf")), "Fs"),
    (dict(delta=0.0), "delta"),
])
def test_validation_names_the_parameter(change, name):
    with pytest.raises(ValueError, match=name):
        LuGreParams(**{**TABLE1.to_dict(), **change})
