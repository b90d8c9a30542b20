"""Identification of the SMC variables from measured records: known answers, uncertainty, input checks.

The synthetic "stage" below is independent of the library: a 1 kg mass whose friction is a
static Stribeck curve in sliding plus a slow known ripple, an elastic presliding branch of
stiffness K_PRE after every reversal, and a break-away peak F_b under a force ramp. From its
parameters the answers are known: the sliding band over a speed range (the curve is monotone
there, so its extremes are at the range ends, widened by the ripple's quantile), the break-away
peaks, and the speed at which the friction comes within the tolerance of the sliding curve after
each reversal (solved from the kinematics with brentq).
"""
import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

from frictionlib.book.config import BookConfig
from frictionlib.controllers import SlidingModeParams
from frictionlib.book import ch07_identification as idn
from frictionlib.book.ch07_identification import numbers
from frictionlib.book.results import MissingResultError
from frictionlib.identification.smc_variables import (IdentificationSettings, MeasuredRuns, acceleration_noise_std,
                                                      estimate_friction, identify_smc_variables)
from frictionlib.uncertainty_band import V1Law, design_v1, equivalent_sinusoid

from configs import copied_config

T = 1e-3                                   # sampling period [s]
MASS = 1.0
FC, FS, VS, SIGMA2 = 1.0, 1.4, 1e-3, 0.05  # Stribeck (delta = 1) + viscous [N, N, m/s, N s/m]
RIPPLE, RIPPLE_PERIOD = 0.03, 0.25         # known sliding fluctuation [N], [s]
K_PRE = 4.8e4                              # presliding stiffness after a reversal [N/m]
BREAK_AWAY = np.array([1.45, 1.50, 1.42, 1.48])   # peak of each ramp [N]
NOISE_X, RESOLUTION, NOISE_F = 1e-7, 1e-7, 0.01   # encoder noise and resolution [m], force noise [N]
SPEEDS = np.array([1e-3, 2e-3, 4e-3, 8e-3])
AMPLITUDES = np.array([0.5e-3, 1e-3, 2e-3])
FREQUENCIES = np.array([0.5, 1.0, 2.0])
SETTINGS = IdentificationSettings(mass=MASS, n_bootstrap=100, bootstrap_seed=5, v1_tolerance=0.4)


def sliding_curve(v):
    v = np.asarray(v, dtype=float)
    return np.sign(v) * (FC + (FS - FC) * np.exp(-np.abs(v) / VS)) + SIGMA2 * v


def measured(x, u, seed):
    if seed is None:                                       # noise-free record
        return x, u
    rng = np.random.default_rng(seed)
    xm = RESOLUTION * np.round((x + NOISE_X * rng.standard_normal(x.shape)) / RESOLUTION)
    return xm, u + NOISE_F * rng.standard_normal(u.shape)


def sliding_runs(speeds=SPEEDS, duration=3.5, seed=1):
    signed = np.concatenate([speeds, -speeds])
    t = np.arange(int(round(duration / T)) + 1) * T
    x = signed[:, None] * t
    phase = np.arange(signed.size)[:, None]
    F = sliding_curve(signed)[:, None] + RIPPLE * np.sin(2 * np.pi * t / RIPPLE_PERIOD + phase)
    return MeasuredRuns(*measured(x, F, seed), T)       # constant speed: u = F


def break_away_runs(seed=2, rate=5.0, h=1e-4, duration=0.45, with_friction=False):
    """Force ramps on the mass: elastic stick (stiffness K_PRE) up to the peak, then the sliding curve.

    With ``with_friction`` also returns the true friction at the samples (R, n)."""
    signs = np.array([1.0, -1.0, 1.0, -1.0])
    n = int(round(duration / h))
    x, v, F = np.zeros(4), np.zeros(4), np.zeros(4)
    stuck = np.ones(4, dtype=bool)
    xs, us, fs = [], [], []
    every = int(round(T / h))
    for k in range(n):
        u = signs * rate * T * (k // every)                  # held over each sampling period
        if k % every == 0:
            xs.append(x.copy())
            us.append(u)
            fs.append(F.copy())
        v = v + h * (u - F) / MASS
        dx = h * v
        x = x + dx
        F = np.where(stuck, F + K_PRE * dx, sliding_curve(v))
        broke = stuck & (np.abs(F) >= BREAK_AWAY)
        F = np.where(broke, np.sign(F) * BREAK_AWAY, F)
        stuck &= ~broke
    runs = MeasuredRuns(*measured(np.array(xs).T, np.array(us).T, seed), T)
    return (runs, np.array(fs).T) if with_friction else runs


def sinusoid_friction(A, f, t):
    """Friction along x = A sin(2 pi f t): elastic from the reversal force -/+S(0+) until it meets S(v)."""
    w = 2 * np.pi * f
    x, v = A * np.sin(w * t), A * w * np.cos(w * t)
    reversal = np.floor(t * 2 * f - 0.5)                     # index of the last reversal (t = (k + 1/2)/(2f))
    after = reversal >= 0
    x_rev = np.where(reversal % 2 == 0, A, -A)               # reversal 0 is at the top (x = A)
    direction = -np.sign(x_rev)
    delta = np.abs(x - x_rev)
    rising = -FS + K_PRE * delta                             # force along the new direction, from -S(0+)
    F = np.where(after, direction * np.minimum(rising, np.abs(sliding_curve(v))), sliding_curve(v))
    return x, v, F


def sinusoid_runs(seed=3, periods=3):
    groups = []
    for i, f in enumerate(FREQUENCIES):
        t = np.arange(int(round(periods / f / T)) + 1) * T
        x, v, F = zip(*(sinusoid_friction(A, f, t) for A in AMPLITUDES))
        x, F = np.array(x), np.array(F)
        u = MASS * (-(2 * np.pi * f) ** 2 * x) + F
        groups.append(MeasuredRuns(*measured(x, u, seed + i), T))
    return groups


def true_v1(A, f, tolerance):
    """Speed after a reversal where |F - S(v)| = tolerance: S(v) + S(0+) - K_PRE*delta = tolerance."""
    w = 2 * np.pi * f

    def gap(s):                                            # s: time since the reversal

        delta = A * (1 - np.cos(w * s))
        speed = A * w * np.sin(w * s)
        return abs(sliding_curve(speed)) + FS - K_PRE * delta - tolerance
    s = brentq(gap, 1e-9, 0.25 / f)
    return A * w * np.sin(w * s)


@pytest.fixture(scope="module")
def identified():
    return identify_smc_variables(sliding_runs(), break_away_runs(), sinusoid_runs(), settings=SETTINGS,
                                  amplitude=np.tile(AMPLITUDES, FREQUENCIES.size),
                                  frequency=np.repeat(FREQUENCIES, AMPLITUDES.size))


# --------------------------------------------------------------------------------------------- known answers

def test_sliding_band_is_recovered(identified):
    # the curve falls monotonically over 1..8 mm/s, so the band's edges are its end values widened by
    # the ripple's q-quantile
    q = SETTINGS.band_quantile
    widen = RIPPLE * np.cos(np.pi * q)
    upper, lower = sliding_curve(SPEEDS[0]) + widen, sliding_curve(SPEEDS[-1]) - widen
    exact = identify_smc_variables(sliding_runs(seed=None), break_away_runs(), sinusoid_runs(), settings=SETTINGS)
    F_s, f_p = exact.sliding_estimates(SPEEDS[0], SPEEDS[-1])
    assert F_s.value == pytest.approx(0.5 * (upper + lower), abs=1e-3)
    assert f_p.value == pytest.approx(0.5 * (upper - lower), abs=1e-3)
    # with noise the band is that of the measured friction: F_s unbiased, f_p wider by the estimate's
    # noise, at most 3 of its std (force noise smoothed plus m * acceleration noise, < 10 mN here)
    F_s, f_p = identified.sliding_estimates(SPEEDS[0], SPEEDS[-1])
    noise = np.std(identified_noise())
    assert 0.003 < noise < 0.01
    assert F_s.value == pytest.approx(0.5 * (upper + lower), abs=3e-3)
    assert 0.5 * (upper - lower) - 1e-3 < f_p.value < 0.5 * (upper - lower) + 3 * noise
    # a narrower range at higher speeds: the lower end interpolated in log speed between 2 and 4 mm/s
    F_s3, f_p3 = exact.sliding_estimates(3e-3, 8e-3)
    w = np.log(3 / 2) / np.log(2)
    upper3 = (1 - w) * sliding_curve(2e-3) + w * sliding_curve(4e-3) + widen
    assert f_p3.value == pytest.approx(0.5 * (upper3 - lower), abs=1e-3)
    # the sliding curve used for v1 is the runs' mean friction (the ripple averages out)
    np.testing.assert_allclose(identified.sliding.curve(SPEEDS), sliding_curve(SPEEDS), atol=5e-3)
    np.testing.assert_allclose(identified.sliding.curve(-SPEEDS), sliding_curve(-SPEEDS), atol=5e-3)


def identified_noise():
    """The noise of the friction estimate alone: noisy minus noise-free estimate of the sliding runs."""
    noisy, clean = (estimate_friction(sliding_runs(seed=s), MASS) for s in (1, None))
    w = noisy.window
    return (noisy.friction - clean.friction)[:, w:-w]


def test_break_away_peaks_and_f_s_are_recovered(identified):
    b = identified.break_away
    np.testing.assert_array_equal(b.direction, [1, -1, 1, -1])
    # the friction drops after break-away (to S(v), which falls as the mass speeds up); the smoother's
    # second derivative averages the acceleration with a positive kernel, half of it after the peak,
    # so the estimated peak is low by at most half the drop within half a window (module docstring);
    # 10 mN for the noise
    _, friction = break_away_runs(with_friction=True)
    half = SETTINGS.window_samples(T) // 2
    k_peak = np.argmax(np.abs(friction), axis=1)
    drop = np.array([BREAK_AWAY[r] - np.abs(friction[r, k + 1:k + 1 + half]).min() for r, k in enumerate(k_peak)])
    assert np.all(drop > 0.05)                                # the test case has a sharp drop
    assert np.all(b.peak <= BREAK_AWAY + 0.01)
    assert np.all(b.peak >= BREAK_AWAY - 0.5 * drop - 0.01)
    # f_s is the largest of them; the ramp with the largest F_b has the largest estimate here
    assert identified.presliding_uncertainty.value == b.peak.max() == b.peak[np.argmax(BREAK_AWAY)]
    # elastic stick up to the peak: the peak sits at about F_b / K_PRE from the start
    np.testing.assert_allclose(b.peak_displacement, BREAK_AWAY / K_PRE, rtol=0.15)


def test_v1_per_run_and_the_law_are_recovered(identified):
    expected = np.array([true_v1(A, f, SETTINGS.v1_tolerance) for f in FREQUENCIES for A in AMPLITUDES])
    s = identified.sinusoids
    # per run within 5 % (speed change over one sample ~ 3 % at 2 Hz, 2 mm; smoothing of the kink)
    np.testing.assert_allclose(s.v1, expected, rtol=0.05)
    z = s.frequency * np.sqrt(s.amplitude)
    kappa_expected = np.sum(z * expected) / np.sum(z * z)
    assert identified.law.kappa == pytest.approx(kappa_expected, rel=0.03)
    # the power law's exponents match the ones of the exact v1 values
    power = identify_smc_variables(sliding_runs(), break_away_runs(), sinusoid_runs(),
                                   settings=dataclasses.replace(SETTINGS, v1_form="power"))
    X = np.stack([np.ones_like(z), np.log(s.frequency), np.log(s.amplitude)], axis=1)
    coef = np.linalg.lstsq(X, np.log(expected), rcond=None)[0]
    assert power.law.frequency_exponent == pytest.approx(coef[1], abs=0.05)
    assert power.law.amplitude_exponent == pytest.approx(coef[2], abs=0.05)
    # amplitude and frequency estimated from the measured position agree with the commanded ones
    np.testing.assert_allclose(power.sinusoids.amplitude, s.amplitude, rtol=0.01)
    np.testing.assert_allclose(power.sinusoids.frequency, s.frequency, rtol=0.01)


def test_friction_estimate_removes_inertia_and_has_the_stated_noise():
    # frictionless sinusoid: u = m*xddot exactly, so the estimate is the smoothed noise only
    f, A = 2.0, 1e-3
    t = np.arange(4001) * T
    x = A * np.sin(2 * np.pi * f * t)
    u = MASS * -(2 * np.pi * f) ** 2 * x
    noise = 1e-7 * np.random.default_rng(7).standard_normal((20, t.size))
    est = estimate_friction(MeasuredRuns(x + noise, np.tile(u, (20, 1)), T), MASS, smoothing_window=0.011)
    N = est.window
    stated = 1e-7 / T ** 2 * np.sqrt(720.0 / (N * (N ** 2 - 1) * (N ** 2 - 4)))
    assert acceleration_noise_std(1e-7, T, N) == pytest.approx(stated, rel=1e-12)
    inner = slice(N, -N)
    assert np.std(est.friction[:, inner]) == pytest.approx(stated * MASS, rel=0.1)
    assert abs(np.mean(est.friction[:, inner])) < 3 * stated / np.sqrt(est.friction[:, inner].size / N)
    # a wrong mass leaves the inertia in the estimate: (m - m_true) * xddot
    wrong = estimate_friction(MeasuredRuns(x, u, T), 1.1 * MASS)
    np.testing.assert_allclose(wrong.friction[0, inner], -0.1 * u[inner], atol=2e-3)
    speed = 2 * np.pi * f * A * np.cos(2 * np.pi * f * t[inner])
    np.testing.assert_allclose(est.velocity[:, inner].mean(axis=0), speed, atol=2e-5)


# --------------------------------------------------------------------------------------------- uncertainty

def test_bootstrap_is_seeded_and_brackets_the_estimate(identified):
    again = identify_smc_variables(sliding_runs(), break_away_runs(), sinusoid_runs(), settings=SETTINGS,
                                   amplitude=identified.sinusoids.amplitude, frequency=identified.sinusoids.frequency)
    other = identify_smc_variables(sliding_runs(), break_away_runs(), sinusoid_runs(),
                                   settings=dataclasses.replace(SETTINGS, bootstrap_seed=6),
                                   amplitude=identified.sinusoids.amplitude, frequency=identified.sinusoids.frequency)
    table, table_again, table_other = identified.table(), again.table(), other.table()
    assert table.equals(table_again)                                     # same seed, same replicates
    np.testing.assert_array_equal(table["value"], table_other["value"])  # the estimates do not depend on it
    assert not np.allclose(table["bootstrap std"], table_other["bootstrap std"], rtol=1e-12, atol=0)
    assert np.all(table["bootstrap std"] > 0)
    assert np.all(table["ci low"] <= table["value"]) and np.all(table["value"] <= table["ci high"])
    # f_s is a maximum over the ramps: its bootstrap cannot go above the largest ramp
    assert table.set_index("variable").loc["f_s", "ci high"] == identified.break_away.peak.max()


def test_more_noise_gives_a_wider_interval():
    loud = sliding_runs(seed=1)
    noisy = MeasuredRuns(loud.position, loud.force + 0.05 * np.random.default_rng(9).standard_normal(loud.force.shape),
                         T)
    quiet_res = identify_smc_variables(loud, break_away_runs(), sinusoid_runs(), settings=SETTINGS)
    noisy_res = identify_smc_variables(noisy, break_away_runs(), sinusoid_runs(), settings=SETTINGS)
    assert noisy_res.sliding_estimates()[1].std > quiet_res.sliding_estimates()[1].std


def test_for_reference_designs_v1_and_sets_the_speed_range(identified):
    t = np.arange(6001) * T
    x = np.stack([1e-3 * np.sin(2 * np.pi * 1.0 * t), 0.5e-3 * np.sin(2 * np.pi * 1.5 * t)])
    v = np.stack([1e-3 * 2 * np.pi * np.cos(2 * np.pi * t), 0.5e-3 * 3 * np.pi * np.cos(3 * np.pi * t)])
    rv = identified.for_reference(x, T, velocity=v)
    np.testing.assert_allclose(rv.v1, design_v1(identified.law, x, T, velocity=v))
    A, f = equivalent_sinusoid(x, T, velocity=v)
    np.testing.assert_allclose(rv.v1, identified.law.kappa * f * np.sqrt(A))
    F_s, f_p = identified.sliding_estimates(rv.v1.min(), np.abs(v).max())
    assert rv.static_friction == F_s and rv.sliding_uncertainty == f_p
    one = identified.for_reference(x, T, velocity=v, per_run=False)
    np.testing.assert_allclose(one.v1, rv.v1.max())
    assert one.sliding_uncertainty.value <= rv.sliding_uncertainty.value   # a narrower speed range
    params = one.sliding_mode_params(SlidingModeParams(1.0, 200.0, 0.5, 1.0, 1.0, 0.1, 1e-3), per_run_v1=False)
    assert params.presliding_velocity == pytest.approx(rv.v1.max())
    assert params.static_friction == one.static_friction.value
    assert params.presliding_uncertainty == identified.presliding_uncertainty.value
    # a reference faster than the fastest constant-velocity run cannot be covered
    with pytest.raises(ValueError, match="above the fastest"):
        identified.for_reference(10 * x, T, velocity=10 * v)


# --------------------------------------------------------------------------------------------- input checks

def test_measured_runs_validation():
    x = np.zeros((2, 50))
    with pytest.raises(ValueError, match="one shape"):
        MeasuredRuns(x, np.zeros((2, 49)), T)
    with pytest.raises(ValueError, match="one shape"):
        MeasuredRuns(x, np.zeros((3, 50)), T)
    bad = x.copy()
    bad[1, 7] = np.nan
    with pytest.raises(ValueError, match="position must be finite"):
        MeasuredRuns(bad, x, T)
    with pytest.raises(ValueError, match="force must be finite"):
        MeasuredRuns(x, bad, T)
    for period in (0.0, -1e-3, np.nan):
        with pytest.raises(ValueError, match="period"):
            MeasuredRuns(x, x, period)
    with pytest.raises(ValueError, match="shape"):
        MeasuredRuns(np.zeros((2, 3, 4)), np.zeros((2, 3, 4)), T)
    one = MeasuredRuns(np.arange(10.0), np.ones(10), T)
    assert one.position.shape == (1, 10) and one.n_runs == 1


def test_settings_validation():
    for kwargs, name in (({"smoothing_order": 1}, "smoothing_order"), ({"band_quantile": 0.6}, "band_quantile"),
                         ({"n_bootstrap": 5}, "n_bootstrap"), ({"mass": 0.0}, "mass"),
                         ({"v1_statistic": "mode"}, "v1_statistic"), ({"v1_form": "cubic"}, "v1_form"),
                         ({"sliding_blocks": 1}, "sliding_blocks"), ({"confidence": 1.0}, "confidence"),
                         ({"law_resampling": "runs"}, "law_resampling"), ({"v1_tolerance": -0.1}, "v1_tolerance")):
        with pytest.raises(ValueError, match=name):
            IdentificationSettings(**kwargs)


def test_experiment_content_is_checked():
    sl, ba, si = sliding_runs(), break_away_runs(), sinusoid_runs()
    with pytest.raises(ValueError, match="sliding must be MeasuredRuns"):
        identify_smc_variables((sl.position, sl.force), ba, si, settings=SETTINGS)
    with pytest.raises(ValueError, match="samples after the settle travel"):
        identify_smc_variables(sliding_runs(duration=1.05), ba, si, settings=SETTINGS)
    accelerating = MeasuredRuns(sl.position * (1 + np.linspace(0, 1, sl.n_samples)), sl.force, T)
    with pytest.raises(ValueError, match="not at constant velocity"):
        identify_smc_variables(accelerating, ba, si, settings=SETTINGS)
    with pytest.raises(ValueError, match="never breaks away"):
        identify_smc_variables(sl, MeasuredRuns(ba.position[:, :20], ba.force[:, :20], T), si, settings=SETTINGS)
    with pytest.raises(ValueError, match="at least 2 ramps"):
        identify_smc_variables(sl, ba.take([0]), si, settings=SETTINGS)
    short = [MeasuredRuns(g.position[:, :400], g.force[:, :400], T) for g in si]
    with pytest.raises(ValueError, match="no complete branch"):
        identify_smc_variables(sl, ba, short, settings=SETTINGS)
    with pytest.raises(ValueError, match="one value per sinusoid run"):
        identify_smc_variables(sl, ba, si, settings=SETTINGS, amplitude=[1e-3, 2e-3], frequency=[1.0, 2.0])
    with pytest.raises(ValueError, match="both amplitude and frequency"):
        identify_smc_variables(sl, ba, si, settings=SETTINGS, amplitude=1e-3)
    with pytest.raises(ValueError, match="smoothing window"):
        estimate_friction(MeasuredRuns(np.zeros(5), np.zeros(5), T), MASS)
    res = identify_smc_variables(sl, ba, si, settings=SETTINGS)
    with pytest.raises(ValueError, match="below the slowest"):
        res.sliding_estimates(0.5e-3)
    with pytest.raises(ValueError, match="must be >= speed_min"):
        res.sliding_estimates(4e-3, 2e-3)


# --------------------------------------------------------------------------------------------- chapter 7's experiments

def _inputs(tmp_path, edit=None, products=("controllers_tuned.json", "v1_law.json")):
    return copied_config(tmp_path, edit, products)


def _small(settings, **over):
    """A reduced protocol (seconds instead of a minute) on the book's plant."""
    exp = dataclasses.replace(settings.experiments, **{
        "sliding_speeds": (1e-3, 4e-3, 32e-3), "ramps_per_direction": 1, "sinusoid_amplitudes": (0.5e-3, 1e-3),
        "sinusoid_frequencies": (2.0, 4.0), "sinusoid_periods": 2, "repeats": 2, "speed_min_scan": (2e-3,),
        "closed_loop_seeds": (1, 2), "figure_amplitude": 1e-3, "figure_frequency": 2.0, **over})
    return dataclasses.replace(settings, experiments=exp,
                               analysis=dataclasses.replace(settings.analysis, n_bootstrap=40))


def test_settings_take_the_v1_tolerance_and_mass_from_their_own_files(tmp_path):
    def edit(name, d):
        if name == "v1_design":
            d["tolerance"] = 0.3
        if name == "setup":
            d["plant_mass"] = 2.0
    settings = idn.load_settings(_inputs(tmp_path, edit, products=()))
    assert settings.analysis.v1_tolerance == 0.3 and settings.analysis.mass == 2.0
    stored = idn.load_settings(BookConfig.load())
    assert stored.analysis.v1_tolerance == BookConfig.load().section("v1_design")["tolerance"]
    assert stored.design_method == BookConfig.load().section("v1_design")["design_method"]
    assert stored.period == BookConfig.load().setup.control_period


@pytest.mark.parametrize("name", ["v1_tolerance", "mass"])
def test_a_copied_constant_in_the_analysis_settings_is_refused(tmp_path, name):
    def edit(stem, d):
        if stem == "identification":
            d["analysis"][name] = 0.4
    with pytest.raises(ValueError, match=name):
        idn.load_settings(_inputs(tmp_path, edit, products=()))


def test_experiment_settings_are_checked():
    exp = idn.load_settings(BookConfig.load()).experiments
    with pytest.raises(ValueError, match="figure_amplitude"):
        dataclasses.replace(exp, figure_amplitude=3e-3)
    with pytest.raises(ValueError, match="repeats"):
        dataclasses.replace(exp, repeats=1)
    with pytest.raises(ValueError, match="closed_loop_seeds"):
        dataclasses.replace(exp, closed_loop_seeds=(3,))
    with pytest.raises((ValueError, TypeError), match="closed_loop_seeds"):
        dataclasses.replace(exp, closed_loop_seeds=(1, -2))


def test_missing_products_name_the_file_and_the_command(tmp_path):
    # the store's manifest (written by the pipeline) names the step that produces a missing file
    config = _inputs(tmp_path, products=("manifest.json",))
    missing = r"identification[.]csv is missing.*step .identification.*make results"
    with pytest.raises(MissingResultError, match=missing):
        idn.load_results(config)
    with pytest.raises(MissingResultError, match="controllers_tuned.json.*make results"):
        idn.produce_identification(config)


def test_stored_identified_smc_is_the_consistent_set():
    config = BookConfig.load()
    res = idn.load_results(config)
    smc = config.results.identified_smc()
    est = res.stored["estimates"]
    assert smc.sliding_uncertainty == est["sliding_uncertainty"]["value"]
    assert res.value("f_p consistent") == pytest.approx(smc.sliding_uncertainty, rel=1e-9)   # CSV: 10 figures
    assert smc.sliding_uncertainty >= est["sliding_uncertainty_steady"]["value"]
    assert res.value("f_p") == pytest.approx(est["sliding_uncertainty_steady"]["value"], rel=1e-9)
    assert smc.presliding_velocity == pytest.approx(max(res.stored["v1_per_seed"]["v1"]))
    assert V1Law.from_dict(res.stored["v1_law"]).kappa == est["kappa"]["value"]
    for e in est.values():
        assert e["ci_low"] <= e["value"] <= e["ci_high"] and e["std"] > 0
    # the scorecard quotes the same numbers
    card = config.results.read_csv("scorecard_identification.csv").set_index("quantity")
    assert card.loc["ident.f_p", "value"] == pytest.approx(smc.sliding_uncertainty, rel=1e-9)
    assert card.loc["ident.F_s", "value"] == pytest.approx(smc.static_friction, rel=1e-9)
    assert (card["low"] <= card["value"]).all() and (card["value"] <= card["high"]).all()


@pytest.fixture(scope="module")
def small_study():
    config = BookConfig.load()
    settings = _small(idn.load_settings(config))
    return config, settings, idn.identification_study(config, settings)


def test_small_protocol_on_the_plant(small_study):
    # the noisy identification agrees with the noise-free one, and the records are what they claim
    config, settings, study = small_study
    sines = study.records["sinusoids"][0]
    frequency = np.tile(sines.commanded["frequency"], settings.experiments.repeats)
    xdd = -(2 * np.pi * frequency[:, None]) ** 2 * sines.position
    np.testing.assert_allclose(sines.force - config.setup.plant_mass * xdd, sines.friction, atol=1e-12)
    noisy, clean = study.result, study.noise_free
    np.testing.assert_allclose(noisy.break_away.peak, clean.break_away.peak, rtol=0.02)
    # the break-away peak of the estimate matches the plant's own friction before break-away
    true_peak = np.max(np.abs(study.records["break_away"][0].friction[:2, :400]), axis=1)
    np.testing.assert_allclose(clean.break_away.peak, true_peak, rtol=0.02)
    assert noisy.law.kappa == pytest.approx(clean.law.kappa, rel=0.05)
    F_n, f_n = noisy.sliding_estimates()
    F_c, f_c = clean.sliding_estimates()
    assert F_n.value == pytest.approx(F_c.value, abs=0.02) and f_n.value == pytest.approx(f_c.value, abs=0.02)
    # every run has its own surface and its own noise
    kinds = ("sliding", "break_away", "sinusoids")
    seeds = np.concatenate([g.surface_seeds for k in kinds for g in study.records[k]])
    assert np.unique(seeds).size == seeds.size


def test_premise_check_and_the_consistent_band(small_study):
    config, settings, study = small_study
    template = config.results.tuned(settings.experiments.smc_key)
    steady = idn.identified_smc(study, template)
    check = idn.premise_check(study, steady)
    runs = check.runs
    c = check.consistent.value
    # the consistent band covers the steady band and every sinusoid above its designed v1 ...
    assert c >= check.steady.value and c == pytest.approx(max(check.steady.value, runs["sliding_max_error_N"].max()))
    assert check.consistent.ci_low <= c <= check.consistent.ci_high
    again = idn.premise_check(study, idn.identified_smc(study, template, c))
    assert (again.runs["sliding_outside_fraction"] == 0).all()
    # ... and, since v1 lets the friction be the tolerance away from the sliding curve, it exceeds the steady
    # band by about that tolerance (physics: the friction has not finished crossing after a reversal)
    assert c > settings.analysis.v1_tolerance and c > 2 * check.steady.value
    # the profile has an edge at |v| = v1, so no bin mixes the two regimes
    edges = np.concatenate([check.profile["ratio_low"], check.profile["ratio_high"]])
    assert np.any(np.isclose(edges, 1.0, rtol=0, atol=1e-12))
    assert check.profile["samples"].sum() == sum(
        int(np.sum(np.arange(v.size) > np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))[0]))
        for v in study.result.sinusoids.velocity)
    with pytest.raises(TypeError, match="smc"):
        idn.premise_check(study, "SMC")


def test_closed_loop_comparison_contract(small_study):
    config, settings, study = small_study
    template = config.results.tuned(settings.experiments.smc_key)
    runs = idn.smc_comparison(config, settings, {"a": template, "b": template,
                                                 "c": dataclasses.replace(template, sliding_uncertainty=0.6)})
    assert len(runs) == 3 * len(settings.experiments.closed_loop_seeds)
    a, b = (runs[runs["variant"] == v].reset_index(drop=True) for v in ("a", "b"))
    # the same controller on the same references in one batch: identical runs
    np.testing.assert_array_equal(a["rms_error_m"], b["rms_error_m"])
    assert (runs.loc[runs["variant"] == "c", "f_p_N"] == 0.6).all()
    table = idn.paired_ratios(runs.assign(variant=runs["variant"].map({"a": idn.MODEL, "b": idn.STEADY,
                                                                       "c": idn.CONSISTENT})))
    row = table.set_index("variant").loc[idn.STEADY]
    assert row["rms_error_m_ratio"] == 1.0 and row["rms_error_m_ratio_low"] == row["rms_error_m_ratio_high"] == 1.0
    with pytest.raises(ValueError, match="variants"):
        idn.smc_comparison(config, settings, {})
    with pytest.raises(TypeError, match="variants"):
        idn.smc_comparison(config, settings, {"x": "SMC"})


def test_the_step_writes_consistent_products(tmp_path):
    config = _inputs(tmp_path, edit=lambda name, d: _shrink_identification(d) if name == "identification" else d)
    idn.produce_identification(config)
    res = idn.load_results(config)
    smc = config.results.identified_smc()
    assert res.value("f_p consistent") == pytest.approx(smc.sliding_uncertainty, rel=1e-9)
    assert smc.sliding_uncertainty >= res.value("f_p")
    assert res.value("F_s") == pytest.approx(smc.static_friction, rel=1e-9)
    assert res.value("f_s") == pytest.approx(smc.presliding_uncertainty, rel=1e-9)
    assert len(res.smc_runs) == 3 * 2 and set(res.smc_runs["variant"]) == set(idn.VARIANTS)
    card = config.results.read_csv("scorecard_identification.csv").set_index("quantity")
    assert set(card.index) >= {"ident.F_s", "ident.f_p", "ident.f_s", "ident.f_p_steady", "ident.rms_ratio"}
    groups = [numbers.recording_numbers(res, config.noise, config.setup.control_period),
              numbers.sliding_numbers(res), numbers.break_away_numbers(res), numbers.law_numbers(res),
              numbers.uncertainty_numbers(res), numbers.premise_numbers(res), numbers.closed_loop_numbers(res)]
    values = np.hstack([np.asarray(x, dtype=float).ravel() for g in groups for x in dataclasses.astuple(g)])
    assert np.all(np.isfinite(values)), groups
    law = numbers.law_numbers(res)
    assert 0 <= law.law_misfit and 0 <= law.v1_noise
    rec = numbers.recording_numbers(res, config.noise, config.setup.control_period)
    assert rec.band_low + rec.band_share + (1 - rec.band_high) == pytest.approx(1.0)


def _shrink_identification(d):
    d["experiments"].update(sliding_speeds=[1e-3, 4e-3, 32e-3], ramps_per_direction=1,
                            sinusoid_amplitudes=[0.5e-3, 1e-3], sinusoid_frequencies=[2.0, 4.0], sinusoid_periods=2,
                            repeats=2, speed_min_scan=[2e-3], closed_loop_seeds=[1, 2], figure_frequency=2.0)
    d["analysis"]["n_bootstrap"] = 40
    return d
