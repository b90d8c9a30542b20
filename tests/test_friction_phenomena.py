"""Each friction phenomenon claimed for the asperity plant in chapter 2, checked on the plant itself.

Runs are shortened where the claim allows it (fewer speeds, shorter travel)
to keep the file well under a minute.
"""
import dataclasses

import numpy as np
import pytest

from frictionlib.book.config import BookConfig
from frictionlib.book.ch02_friction_models import phenomena as fp
from frictionlib.friction import CoulombViscous, CoulombViscousParams


@pytest.fixture(scope="module")
def config():
    return BookConfig.load()


@pytest.fixture(scope="module")
def plant(config):
    return config.plant


# --- presliding memory -------------------------------------------------------

@pytest.fixture(scope="module")
def memory(plant):
    return fp.presliding_memory(plant)


def test_minor_loop_is_a_real_hysteresis_loop_and_closes(memory):
    i = memory.corner_index
    up = slice(i[2], i[3] + 1)       # -10 -> 12 um
    down = slice(i[3], i[4] + 1)     # 12 -> -10 um
    mid = 0.5 * (memory.corners[2] + memory.corners[3])
    gap = (np.interp(mid, memory.x[up], memory.force[up])
           - np.interp(mid, memory.x[down][::-1], memory.force[down][::-1]))
    assert gap > 0.05             # friction is higher moving up than down: a loop, not a line
    assert memory.minor_loop_closure < 1e-4   # N, the loop closes


def test_wiping_out_after_minor_and_major_loops(memory):
    # after the minor loop the curve continues on the branch it left ...
    assert memory.wiping_out_error < 1e-3
    # ... and after the big loop closes, on the virgin curve
    assert memory.virgin_return_error < 1e-3


def test_memory_check_detects_broken_junctions(plant):
    # negative control: contacts smaller than the loop break inside it, memory is lost
    small = dataclasses.replace(plant, contact_size=10e-6)
    res = fp.presliding_memory(small, step=0.1e-6)
    assert res.wiping_out_error > 1e-2


# --- steady sliding ------------------------------------------------------------

@pytest.fixture(scope="module")
def steady(plant):
    mags = np.array([0.1e-3, 0.3e-3, 1e-3, 3e-3, 10e-3])
    return fp.steady_sliding(plant, speeds=np.concatenate([-mags[::-1], mags]), travel=2e-3,
                             averaged_from=0.8e-3)


def test_steady_sliding_weakens_with_speed_in_the_stribeck_range(steady):
    pos = steady.speed > 0
    f = steady.force[pos] - steady.viscous[pos]
    assert np.all(np.diff(f) < 0)                 # decreasing at every step of the sweep
    assert f[0] - f[-1] > 0.2                     # by a Stribeck-size drop (N)
    assert 1.25 < f[0] < 1.5 and 0.9 < f[-1] < 1.15


def test_steady_sliding_is_odd_in_speed(steady):
    pos, neg = steady.speed > 0, steady.speed < 0
    np.testing.assert_array_equal(steady.force[neg][::-1], -steady.force[pos])
    v = np.array([0.2e-3, -0.2e-3, 5e-3])
    np.testing.assert_allclose(steady.curve(v)[:2], [steady.curve(v)[0], -steady.curve(v)[0]])


# --- frictional lag ------------------------------------------------------------

def test_frictional_lag_loop_has_lower_force_when_decelerating(plant):
    res = fp.frictional_lag(plant, periods=3, n_populations=4)
    assert res.loop_area > 0
    assert res.force_accelerating - res.force_decelerating > 0.02


# --- break-away ----------------------------------------------------------------

def test_break_away_force_rises_with_the_rate_of_applied_force(plant):
    res = fp.break_away_vs_rate(plant, rates=(1.0, 5.0, 25.0))
    assert np.all(np.diff(res.break_away_force) > 0.02)
    # a slow ramp breaks away just above the quasi-static capacity of the surface
    assert 0 < res.break_away_force[0] - res.static_force < 0.1


# --- dwell time ----------------------------------------------------------------

def test_static_friction_rises_with_dwell_time(plant):
    res = fp.dwell_time(plant, dwell_times=(0.01, 0.1, 1.0), n_populations=2, slide=0.8e-3)
    assert np.all(np.diff(res.static_increase) > 0.01)
    assert res.static_increase[-1] > 0.08


# --- stick-slip ----------------------------------------------------------------

def test_stick_slip_at_low_drive_speed_gone_at_high(plant):
    res = fp.stick_slip(plant, drive_speeds=(0.3e-3, 30e-3), dampings=(10.0,), duration=3.0, settle=1.5)
    assert res.stick_slip[0, 0] and res.stick_fraction[0, 0] > 0.2
    assert not res.stick_slip[0, 1] and res.speed_swing[0, 1] < 0.5
    # the stick-slip oscillation is large: the slider stops and then runs ahead of the drive
    assert res.speed_swing[0, 0] > 5
    assert res.last_sticking_speed(10.0) == pytest.approx(0.3e-3) and res.first_steady_speed(10.0) == 30e-3
    # the averaging window is one period of the presliding resonance
    assert res.window == pytest.approx(1 / res.presliding_frequency, rel=0.05)


def test_spring_drive_integrator_matches_the_undamped_oscillator():
    # no friction: x = V t + P/k - (V/w) sin(w t) - (P/k) cos(w t), w = sqrt(k/m)
    model = CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0))
    k, m, speed, preload, h = 400.0, 1.0, 2e-3, 0.5, 1e-5
    r = fp.simulate_spring_drive(model, [speed], k, 1.0, mass=m, h=h, preload=preload, record_every=100)
    w = np.sqrt(k / m)
    t = r["t"]
    exact = speed * t + preload / k - speed / w * np.sin(w * t) - preload / k * np.cos(w * t)
    np.testing.assert_allclose(r["x"][0], exact, atol=2e-3 * np.ptp(exact))


# --- friction vs velocity at small displacement (paper's Figure 2) --------------

def test_presliding_band_lies_inside_the_motion_and_grows_with_frequency(plant):
    slow = fp.presliding_band(plant, 0.4, amplitude=0.5e-3, frequency=1.0)
    fast = fp.presliding_band(plant, 0.4, amplitude=0.5e-3, frequency=2.0)
    assert slow.band_present and fast.band_present
    assert 0.1 * slow.peak_speed < slow.v1 < 0.9 * slow.peak_speed
    # with a fixed presliding travel after each reversal, v1 scales with f
    assert fast.v1 / slow.v1 == pytest.approx(2.0, rel=0.25)
    # below v1 the force is far from the steady curve; well above it, it is close
    above = np.abs(slow.v) > 1.5 * slow.v1
    assert np.median(slow.departure[above]) < slow.tolerance
    # every complete branch after the first period, alternating in sign
    assert slow.branch_v1.size == 5 and np.all(slow.branch_sign[1:] == -slow.branch_sign[:-1])


def test_the_band_check_fails_when_the_band_does_not_close_or_does_not_open(plant):
    # a motion inside the presliding range never reaches the sliding curve: the band does not close
    small = fp.presliding_band(plant, 0.4, amplitude=10e-6, frequency=1.0)
    assert not small.band_present and np.all(small.branch_v1 == small.branch_peak)
    # a tolerance wider than the whole force swing: nothing departs, no band opens
    wide = fp.presliding_band(plant, 3.0)
    assert not wide.band_present and np.all(wide.branch_v1 == 0.0)


def test_figure2_uses_the_v1_tolerance_of_chapter_4_and_the_stored_settings(config):
    band = fp.figure2(config)
    settings = config.section("friction_phenomena", fp.Figure2Settings, key="figure2")
    assert band.tolerance == config.section("v1_design")["tolerance"]
    assert (band.amplitude, band.frequency) == (settings.amplitude, settings.frequency)
    table = band.table()
    assert table["$v_1$ (mm/s)"].iloc[0] == band.v1 * 1e3
    assert table["band closes on both sides"].iloc[0] == band.band_present


def test_chapter_settings_are_checked_by_name():
    with pytest.raises(ValueError, match="speed"):
        fp.PreslidingRangeSettings(speed=2e-3, speeds=(1e-3, 3e-3), leg=1e-3, reversals=4, step=1e-7)
    with pytest.raises(ValueError, match="reversals"):
        fp.PreslidingRangeSettings(speed=1e-3, speeds=(1e-3,), leg=1e-3, reversals=0, step=1e-7)
    with pytest.raises(ValueError, match="periods"):
        fp.Figure2Settings(amplitude=5e-4, frequency=1.0, periods=2, h=1e-4)
    with pytest.raises(ValueError, match="amplitude"):
        fp.Figure2Settings(amplitude=-5e-4, frequency=1.0, periods=4, h=1e-4)
    with pytest.raises(TypeError, match="params"):
        fp.steady_sliding(None)
    with pytest.raises(ValueError, match="tolerance"):
        fp.presliding_band(BookConfig.load().plant, float("nan"))


# --- step-size convergence -------------------------------------------------------

def test_halving_the_plant_step_changes_the_loops_little(plant):
    res = fp.step_size_convergence(plant, steps=(1e-4, 5e-5), periods=1)
    presliding, sliding = res.loop_change[0]
    assert presliding < 1e-3   # relative to the peak-to-peak displacement
    assert sliding < 1e-2


# --- tables (the chapter displays these; they must restate the result fields) ---

def test_memory_table_restates_the_memory_checks(memory):
    table = memory.table()
    assert list(table.columns) == ["quantity", "value", "unit"]
    np.testing.assert_allclose(table["value"], [memory.virgin_stiffness, memory.static_force,
                                                1e6 * memory.minor_loop_closure, 1e6 * memory.wiping_out_error,
                                                1e6 * memory.virgin_return_error], rtol=1e-15)
    assert table["unit"].tolist() == ["N/m", "N", "µN", "µN", "µN"]


def test_steady_table_pairs_each_speed_with_its_opposite_in_mm_per_s(steady, plant):
    table = steady.table(plant)
    assert list(table.columns) == ["speed (mm/s)", "friction at $+v$ (N)", "friction at $-v$, sign flipped (N)",
                                   "junction noise, standard deviation (N)", "renewal estimate (N)"]
    pos = steady.speed > 0
    np.testing.assert_allclose(table["speed (mm/s)"], steady.speed[pos] * 1e3)
    # the row at +v holds the force measured at -v, sign flipped: equal for the odd model
    for v_mm, f_minus in zip(table["speed (mm/s)"], table["friction at $-v$, sign flipped (N)"]):
        assert f_minus == -steady.force[np.isclose(steady.speed, -v_mm * 1e-3)][0]
    np.testing.assert_allclose(table["renewal estimate (N)"], plant.steady_sliding_estimate(steady.speed[pos]))
    # velocity weakening: the mean slope between two speeds of the Stribeck range is negative
    assert steady.slope(0.3e-3, 3e-3) < 0
    with pytest.raises(ValueError, match="one sign"):
        steady.slope(-1e-3, 1e-3)


def test_stick_slip_table_has_one_column_pair_per_damping():
    speeds, dampings = np.array([1e-3, 10e-3, 100e-3]), np.array([0.0, 10.0])
    fraction = np.array([[0.6, 0.2, 0.0], [0.3, 0.0, 0.0]])
    res = fp.StickSlip(drive_speed=speeds, damping=dampings, spring_stiffness=2000.0, preload=1.0,
                       duration=5.0, mass=1.0,
                       stick_fraction=fraction, speed_swing=np.ones((2, 3)), stick_slip=fraction > 0.05,
                       t=np.zeros(1), mean_speed=np.zeros((2, 3, 1)), window=0.02, settle=1.0,
                       stick_speed_ratio=0.1, min_stick_fraction=0.05, presliding_stiffness=1e5, sigma2=0.4,
                       smallest_elastic_limit=5e-6)
    table = res.table()
    assert list(table.columns) == ["drive speed $V$ (mm/s)", "stuck share, $c$ = 0 N s/m",
                                   "speed swing, $c$ = 0 N s/m", "stuck share, $c$ = 10 N s/m",
                                   "speed swing, $c$ = 10 N s/m"]
    np.testing.assert_allclose(table["drive speed $V$ (mm/s)"], [1.0, 10.0, 100.0])
    np.testing.assert_array_equal(table["stuck share, $c$ = 10 N s/m"], fraction[1])
    assert res.last_sticking_speed(0.0) == 10e-3 and res.first_steady_speed(0.0) == 100e-3
    assert res.last_sticking_speed(10.0) == 1e-3 and res.first_steady_speed(10.0) == 10e-3
    assert res.spring_damping_ratio == pytest.approx(0.4 / (2 * np.sqrt(2000.0)))
    with pytest.raises(ValueError, match="damping"):
        res.index(5.0, 1e-3)
