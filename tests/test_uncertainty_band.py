"""The uncertainty band v1: extraction from friction-velocity loops, fitted laws, kinematics, design."""
from frictionlib.params import read_json, write_json
import numpy as np
import pytest

from frictionlib import uncertainty_band as ub
from frictionlib.friction.static import stribeck_curve
from frictionlib.uncertainty_band import V1LineFit, V1Law

DT = 1e-4                       # sample interval of the synthetic loops [s]
F_HZ, V_PEAK = 2.0, 1e-2        # velocity V_PEAK*sin(2*pi*F_HZ*t), 4 cycles
TIME = np.arange(int(round(4 / F_HZ / DT))) * DT
TOL = 0.05                      # N


def sliding(v):
    return stribeck_curve(v, 1.0, 1.4, 1e-3, 2.0) + 0.4 * v


def _loop(bands, lag=0.0):
    """Friction loops with a known band per run.

    After each reversal, while |v| < band, friction sits below the sliding curve
    by 0.1..0.7 N (a presliding transition); elsewhere it is on the curve,
    except a sliding-regime lag of ``lag`` N while decelerating above V_PEAK/2.
    """
    bands = np.asarray(bands, dtype=float)
    v = np.broadcast_to(V_PEAK * np.sin(2 * np.pi * F_HZ * TIME), (bands.size, TIME.size)).copy()
    accelerating = np.broadcast_to(np.cos(2 * np.pi * F_HZ * TIME) * np.sin(2 * np.pi * F_HZ * TIME) > 0, v.shape)
    inside = accelerating & (np.abs(v) < bands[:, None])
    departure = np.where(inside, 0.1 + 0.6 * (1 - (np.abs(v) / bands[:, None]) ** 2), 0.0)
    departure += np.where(~accelerating & (np.abs(v) > V_PEAK / 2), lag, 0.0)
    return v, sliding(v) - np.sign(v) * departure


def _speed_step():
    """Largest change of |v| between samples (the resolution of a measured v1)."""
    return V_PEAK * 2 * np.pi * F_HZ * DT


def test_synthetic_loop_gives_its_band_back():
    bands = np.array([1e-3, 2.5e-3, 4e-3])
    v, friction = _loop(bands)
    v1, branches = ub.measure_v1(v, friction, sliding, TOL, return_branches=True)
    assert v1.shape == (3,)
    # the last departing sample lies within one sample's speed step below the band
    assert np.all(v1 < bands) and np.all(v1 > bands - 1.01 * _speed_step())
    # 4 cycles from t = 0: 7 reversals; the stretch before the first and after the last are not branches
    assert np.all(np.sum(np.isfinite(branches), axis=1) == 6)
    # the same with the sliding force passed as an array, and with a relative tolerance
    np.testing.assert_array_equal(ub.measure_v1(v, friction, sliding(v), TOL), v1)
    np.testing.assert_array_equal(ub.measure_v1(v, friction, sliding, 0.05, relative=True), v1)
    # one run given as 1-D arrays
    np.testing.assert_array_equal(ub.measure_v1(v[1], friction[1], sliding, TOL), v1[1:2])


def test_deceleration_lag_is_not_part_of_the_band():
    bands = np.array([2e-3])
    v, friction = _loop(bands, lag=0.2)
    np.testing.assert_array_equal(ub.measure_v1(v, friction, sliding, TOL),
                                  ub.measure_v1(*_loop(bands), sliding, TOL))
    # over the whole branch the lag counts: v1 jumps to the speed where the lag is
    whole = ub.measure_v1(v, friction, sliding, TOL, part="whole")
    assert whole[0] > V_PEAK / 2


def test_branch_statistic_is_robust_and_transients_are_excluded():
    bands = np.array([2e-3])
    v, friction = _loop(bands)
    reference = ub.measure_v1(v, friction, sliding, TOL)
    spoiled = friction.copy()
    # a spike at high speed in the accelerating part of one branch (around t = 0.5 + 0.05 s) ...
    k = int(round((0.5 + 0.05) / DT))
    spoiled[0, k] -= np.sign(v[0, k]) * 1.0
    # ... and a large departure everywhere before the first reversal (the virgin start)
    first_reversal = int(round(0.25 / DT))
    spoiled[0, :first_reversal] += 2.0
    np.testing.assert_allclose(ub.measure_v1(v, spoiled, sliding, TOL), reference, rtol=1e-12)
    assert ub.measure_v1(v, spoiled, sliding, TOL, statistic="max")[0] == pytest.approx(abs(v[0, k]))
    assert ub.measure_v1(v, spoiled, sliding, TOL, statistic="mean")[0] > reference[0]


def test_hysteresis_ignores_chatter_at_zero_velocity():
    bands = np.array([2e-3])
    v, friction = _loop(bands)
    # velocity chatters in sign for about 8 samples while passing zero (e.g. stick oscillations)
    near_zero = np.abs(v) < 5e-5
    chattering = np.where(near_zero, 1e-6 * np.where(np.arange(v.shape[1]) % 2 == 0, 1.0, -1.0), v)
    with_chatter = ub.measure_v1(chattering, friction, sliding, TOL)
    assert with_chatter[0] < 1e-3         # spurious tiny branches pull the median down
    np.testing.assert_allclose(ub.measure_v1(chattering, friction, sliding, TOL, hysteresis=1e-5),
                               ub.measure_v1(v, friction, sliding, TOL))


def test_run_without_complete_branch_gives_nan():
    v = np.linspace(1e-3, 1e-2, 100)        # no reversal
    assert np.isnan(ub.measure_v1(v, sliding(v) - 0.5, sliding, TOL)[0])


@pytest.mark.parametrize("kwargs, name", [
    (dict(friction=np.zeros(5)), "friction"),
    (dict(velocity=np.full(10, np.nan)), "velocity"),
    (dict(tolerance=0.0), "tolerance"),
    (dict(tolerance=np.nan), "tolerance"),
    (dict(statistic="mode"), "statistic"),
    (dict(part="decelerating"), "part"),
    (dict(hysteresis=-1.0), "hysteresis"),
    (dict(sliding_curve=np.zeros(3)), "sliding_curve"),
    (dict(sliding_curve=lambda v: np.full(v.shape, np.nan)), "sliding_curve"),
])
def test_measure_v1_checks(kwargs, name):
    args = dict(velocity=np.linspace(-1, 1, 10), friction=np.zeros(10), sliding_curve=sliding, tolerance=0.1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        ub.measure_v1(**args)


def _maxwell_loops(amplitude, frequency, stiffness, coulomb, duration=2.0, dt=DT):
    """x = A sin(2 pi f t) driving one elastic-Coulomb (Maxwell-slip) element: an exact presliding regime."""
    t = np.arange(int(round(duration / dt))) * dt
    w = 2 * np.pi * frequency[:, None]
    x = amplitude[:, None] * np.sin(w * t)
    v = amplitude[:, None] * w * np.cos(w * t)
    force = np.zeros_like(x)
    for k in range(1, t.size):
        force[:, k] = np.clip(force[:, k - 1] + stiffness * (x[:, k] - x[:, k - 1]), -coulomb, coulomb)
    return v, force


def test_band_of_an_exact_presliding_element_follows_the_kinematic_law():
    # element: stiffness k, Coulomb level Fc; after a reversal the force climbs from -Fc with slope k,
    # so it is farther than TOL from +Fc until the distance d_tol = (2 Fc - TOL)/k from the turning point
    stiffness, coulomb = 1e5, 1.0
    d_tol = (2 * coulomb - TOL) / stiffness
    A, f = np.meshgrid(np.array([0.5, 1.0, 2.0, 4.0, 8.0]) * 1e-3, np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    A, f = A.ravel(), f.ravel()
    v, force = _maxwell_loops(A, f, stiffness, coulomb)
    v1 = ub.measure_v1(v, force, lambda u: coulomb * np.sign(u), TOL)
    exact = ub.speed_at_distance_from_reversal(A, f, d_tol)
    # sampled: up to one sample's speed step (about A*(2 pi f)^2*DT there) below the exact crossing
    assert np.all(v1 <= exact) and np.all(v1 > exact - 1.01 * A * (2 * np.pi * f) ** 2 * DT)
    law = ub.fit_v1_law(A, f, v1)
    assert law.r_squared > 0.999
    # the fitted law gives the element's presliding distance back (the small d/A terms cost ~1 %)
    assert law.presliding_distance == pytest.approx(d_tol, rel=0.03)
    free = ub.fit_v1_law(A, f, v1, form="power")
    assert free.frequency_exponent == pytest.approx(1.0, abs=0.02)
    assert free.amplitude_exponent == pytest.approx(0.5, abs=0.02)


def test_line_fits_are_exact_on_exact_data():
    f = np.array([0.5, 1.0, 2.0, 3.0, 5.0])
    fit = ub.fit_v1_frequency(f, 3e-4 * f)
    assert fit.slope == pytest.approx(3e-4, rel=1e-12) and fit.intercept == 0.0
    assert fit.r_squared == pytest.approx(1.0) and fit.slope_se < 1e-15
    fit = ub.fit_v1_frequency(f, 3e-4 * f + 1e-4, intercept=True)
    assert (fit.slope, fit.intercept) == pytest.approx((3e-4, 1e-4), rel=1e-10)
    A = np.array([0.25, 1.0, 2.25, 4.0]) * 1e-3
    fit = ub.fit_v1_amplitude(A, 0.05 * np.sqrt(A))
    assert fit.slope == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_allclose(fit(A), 0.05 * np.sqrt(A), rtol=1e-12)


def test_line_fit_recovers_coefficients_and_calibrated_errors_under_noise():
    rng = np.random.default_rng(20240605)
    # few points, so the (n - p) in s^2 = RSS/(n - p) matters (12-29 %) against a 2 % sampling error
    f = np.linspace(0.5, 5.0, 5)
    A = np.linspace(0.2, 3.0, 5) * 1e-3
    slopes, ses, amp_slopes, amp_ses = [], [], [], []
    for _ in range(1000):
        fit = ub.fit_v1_frequency(f, 4e-4 * f + rng.normal(0, 5e-5, f.size), intercept=True)
        slopes.append(fit.slope)
        ses.append(fit.slope_se)
        afit = ub.fit_v1_amplitude(A, 0.04 * np.sqrt(A) + rng.normal(0, 5e-5, A.size))
        amp_slopes.append(afit.slope)
        amp_ses.append(afit.slope_se)
    for estimates, errors, truth in [(slopes, ses, 4e-4), (amp_slopes, amp_ses, 0.04)]:
        estimates, errors = np.array(estimates), np.array(errors)
        # unbiased, and the reported standard error matches the spread over realisations
        assert abs(estimates.mean() - truth) < 4 * estimates.std() / np.sqrt(estimates.size)
        assert estimates.std() == pytest.approx(np.sqrt(np.mean(errors ** 2)), rel=0.07)


def test_joint_law_recovers_known_coefficients():
    rng = np.random.default_rng(7)
    A, f = np.meshgrid(np.array([0.5, 1.0, 2.0, 4.0, 8.0]) * 1e-3, np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    A, f = A.ravel(), f.ravel()
    kappa = 2 * np.pi * np.sqrt(2 * 15e-6)
    exact = kappa * f * np.sqrt(A)
    assert ub.fit_v1_law(A, f, exact).kappa == pytest.approx(kappa, rel=1e-12)
    power = ub.fit_v1_law(A, f, 0.02 * f ** 0.8 * A ** 0.6, form="power")
    assert (power.kappa, power.frequency_exponent, power.amplitude_exponent) == pytest.approx((0.02, 0.8, 0.6))
    noisy = exact * np.exp(rng.normal(0, 0.03, exact.size))
    fixed = ub.fit_v1_law(A, f, noisy)
    assert abs(fixed.kappa - kappa) < 4 * fixed.kappa_se
    free = ub.fit_v1_law(A, f, noisy, form="power")
    assert abs(free.frequency_exponent - 1.0) < 4 * free.frequency_exponent_se
    assert abs(free.amplitude_exponent - 0.5) < 4 * free.amplitude_exponent_se
    assert abs(np.log(free.kappa / kappa)) < 4 * free.kappa_se / free.kappa
    assert 0.9 < free.r_squared <= 1.0


def test_law_save_and_load(tmp_path):
    A = np.array([0.5, 1.0, 2.0, 4.0]) * 1e-3
    f = np.array([1.0, 2.0, 4.0, 3.0])
    v1 = 0.03 * f * np.sqrt(A) * np.array([1.01, 0.98, 1.02, 0.99])
    for law in (ub.fit_v1_law(A, f, v1), ub.fit_v1_law(A, f, v1, form="power")):
        path = write_json(tmp_path / "v1_law.json", law.to_dict())
        assert V1Law.from_dict(read_json(path)) == law
    line = ub.fit_v1_frequency(f, v1, intercept=True)
    assert V1LineFit.from_dict(read_json(write_json(tmp_path / "line.json", line.to_dict()))) == line


@pytest.mark.parametrize("call, name", [
    (lambda: ub.fit_v1_frequency([1.0, 2.0], [1e-3, 2e-3, 3e-3]), "one length"),
    (lambda: ub.fit_v1_frequency([0.0, 1.0, 2.0], [0.0, 1e-3, 2e-3]), "frequency"),
    (lambda: ub.fit_v1_frequency([1.0, 2.0], [1e-3, 2e-3], intercept=True), "at least 3"),
    (lambda: ub.fit_v1_frequency([1.0, np.nan, 2.0], [1e-3, 2e-3, 3e-3]), "frequency"),
    (lambda: ub.fit_v1_amplitude([1e-3, -1e-3, 2e-3], [1e-3, 2e-3, 3e-3]), "amplitude"),
    (lambda: ub.fit_v1_amplitude([1e-3, 2e-3, 3e-3], [1e-3, -2e-3, 3e-3]), "v1"),
    (lambda: ub.fit_v1_frequency([1.0, 2.0, 3.0], [3e-3, 2e-3, 1e-3], intercept=True), "not positive"),
    (lambda: ub.fit_v1_law([1e-3] * 4, [1.0, 2.0, 3.0, 4.0], [1e-3, 2e-3, 3e-3, 4e-3], form="power"), "degenerate"),
    (lambda: ub.fit_v1_law([1e-3, 2e-3, 3e-3, 4e-3], [1.0] * 4, [1e-3, 0.0, 3e-3, 4e-3], form="power"), "v1"),
    (lambda: ub.fit_v1_law([1e-3, 2e-3, 3e-3], [1.0, 2.0, 3.0], [1e-3, 2e-3, 3e-3], form="power"), "at least 4"),
    (lambda: ub.fit_v1_law([1e-3, 2e-3], [1.0, 2.0], [1e-3, 2e-3], form="linear"), "form"),
    (lambda: V1Law(kappa=-0.01), "kappa"),
    (lambda: V1Law(kappa=0.01, frequency_exponent=0.9), "fixed"),
    (lambda: V1Law(kappa=0.01, r_squared=1.5), "r_squared"),
    (lambda: V1LineFit(variable="speed", slope=1.0), "variable"),
])
def test_fit_checks(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_kinematics_of_a_reversal():
    d = 12e-6
    kappa = ub.law_coefficient_from_presliding_distance(d)
    assert kappa == 2 * np.pi * np.sqrt(2 * d)
    assert ub.presliding_distance_from_law(kappa) == pytest.approx(d, rel=1e-15)
    np.testing.assert_allclose(ub.presliding_distance_from_law(ub.law_coefficient_from_presliding_distance(
        np.array([1e-6, 1e-5, 1e-4]))), [1e-6, 1e-5, 1e-4], rtol=1e-15)
    # independent check on the sinusoid itself: the time at which x = A - d after the turning point at t = 1/(4f)
    A, f = 2e-3, 3.0
    w = 2 * np.pi * f
    t = 1 / (4 * f) + np.arccos(1 - d / A) / w
    assert A * np.sin(w * t) == pytest.approx(A - d, rel=1e-14)
    assert abs(A * w * np.cos(w * t)) == pytest.approx(ub.speed_at_distance_from_reversal(A, f, d), rel=1e-9)
    # the law's form is the small-distance approximation, with relative error about d/(4A)
    approx = ub.speed_at_distance_from_reversal(A, f, d, exact=False)
    assert V1Law.from_presliding_distance(d)(A, f) == pytest.approx(approx, rel=1e-14)
    assert approx / ub.speed_at_distance_from_reversal(A, f, d) - 1 == pytest.approx(d / (4 * A), rel=0.01)
    with pytest.raises(ValueError, match="kappa"):
        ub.presliding_distance_from_law(0.0)
    with pytest.raises(ValueError, match="distance"):
        ub.speed_at_distance_from_reversal(A, f, 3 * A)


def _sinusoids(A, f, period=1e-3, duration=2.0, offset=0.0):
    t = np.arange(int(round(duration / period))) * period
    w = 2 * np.pi * np.asarray(f)[:, None]
    A = np.asarray(A)[:, None]
    return offset + A * np.sin(w * t), A * w * np.cos(w * t), -A * w ** 2 * np.sin(w * t)


def test_design_on_pure_sinusoids_gives_the_law_at_their_amplitude_and_frequency():
    law = ub.fit_v1_law(np.array([1e-3, 2e-3, 4e-3, 1e-3]), np.array([1.0, 2.0, 3.0, 4.0]),
                        np.array([1.0, 2.9, 7.4, 4.1]) * 1e-3, form="power")
    A = np.array([0.5e-3, 1e-3, 2e-3, 4e-3])
    f = np.array([0.5, 1.0, 2.0, 5.0])           # whole numbers of cycles in 2 s
    x, v, a = _sinusoids(A, f, offset=3e-3)      # an offset does not change the design
    target = law(A, f)
    np.testing.assert_allclose(ub.design_v1(law, x, 1e-3, velocity=v), target, rtol=1e-10)
    np.testing.assert_allclose(ub.design_v1(law, x, 1e-3), target, rtol=1e-3)        # differenced velocity
    np.testing.assert_allclose(ub.design_v1(law, x, 1e-3, velocity=v, acceleration=a, method="reversal"),
                               target, rtol=1e-6)
    np.testing.assert_allclose(ub.design_v1(law, x, 1e-3, method="reversal"), target, rtol=1e-3)


def test_equivalent_sinusoid_of_two_tones():
    # rms method: A^2 = A1^2 + A2^2, f^2 = (A1^2 f1^2 + A2^2 f2^2)/(A1^2 + A2^2) (Parseval)
    x1, v1, _ = _sinusoids([1e-3], [1.0])
    x2, v2, _ = _sinusoids([0.5e-3], [4.0])
    A, f = ub.equivalent_sinusoid(x1 + x2, 1e-3, velocity=v1 + v2)
    assert A[0] == pytest.approx(np.hypot(1e-3, 0.5e-3), rel=1e-10)
    assert f[0] == pytest.approx(np.sqrt((1e-6 * 1 + 0.25e-6 * 16) / 1.25e-6), rel=1e-10)


@pytest.mark.parametrize("call, name", [
    (lambda x, law: ub.design_v1(law, x, 0.0), "period"),
    (lambda x, law: ub.design_v1(law, np.ones((2, 100)), 1e-3), "move"),
    (lambda x, law: ub.design_v1(law, x[:, :1], 1e-3), "reference_position"),
    (lambda x, law: ub.design_v1(law, np.where(x > 0, np.nan, x), 1e-3), "reference_position"),
    (lambda x, law: ub.design_v1(law, x, 1e-3, velocity=x[:, :-1]), "velocity"),
    (lambda x, law: ub.design_v1(law, x, 1e-3, method="spectral"), "method"),
    (lambda x, law: ub.design_v1(law, np.linspace(0, 1e-3, 100), 1e-3, method="reversal"), "reversal"),
    (lambda x, law: ub.design_v1(0.02, x, 1e-3), "law"),
])
def test_design_checks(call, name):
    x, _, _ = _sinusoids([1e-3, 2e-3], [1.0, 2.0])
    with pytest.raises(ValueError, match=name):
        call(x, V1Law(kappa=0.03))


# ---------------------------------------------------------------------------------------------
# intervals of the fitted laws, the book's tolerance, the calibration

def test_law_intervals_cover_the_true_exponents_at_their_stated_rate():
    # 400 noisy grids from a known power law: the 95 % interval must hold the truth about 95 % of the time
    rng = np.random.default_rng(20251215)
    A, f = (g.ravel() for g in np.meshgrid(np.array([0.5, 1.0, 2.0, 4.0]) * 1e-3, np.array([1.0, 2.0, 3.0, 5.0])))
    truth = {"kappa": 0.03, "frequency_exponent": 0.95, "amplitude_exponent": 0.48}
    exact = truth["kappa"] * f ** truth["frequency_exponent"] * A ** truth["amplitude_exponent"]
    hits = {name: 0 for name in truth}
    line_hits, n = 0, 400
    for _ in range(n):
        law = ub.fit_v1_law(A, f, exact * np.exp(rng.normal(0, 0.05, exact.size)), form="power")
        for name, value in truth.items():
            low, high = law.interval(name)
            hits[name] += low <= value <= high
        row = f[A == 1e-3]
        line = ub.fit_v1_frequency(row, 4e-4 * row + rng.normal(0, 2e-5, row.size))
        low, high = line.interval()
        line_hits += low <= 4e-4 <= high
    # binomial(400, 0.95): standard deviation 1.1 %, so 90-99 % is a 4.5-sigma window
    for name, count in {**hits, "line slope": line_hits}.items():
        assert 0.90 < count / n < 0.99, (name, count / n)


def test_law_interval_is_the_t_interval_and_refuses_fixed_exponents():
    import scipy.stats

    A = np.array([0.5, 1.0, 2.0, 4.0, 1.0]) * 1e-3
    f = np.array([1.0, 2.0, 4.0, 3.0, 5.0])
    v1 = 0.03 * f * np.sqrt(A) * np.array([1.01, 0.98, 1.02, 0.99, 1.0])
    law = ub.fit_v1_law(A, f, v1)
    t = scipy.stats.t.ppf(0.975, law.n_points - 1)
    assert law.interval("kappa") == pytest.approx((law.kappa - t * law.kappa_se, law.kappa + t * law.kappa_se))
    assert law.interval("kappa", confidence=0.5)[1] < law.interval("kappa")[1]
    with pytest.raises(ValueError, match="fixed"):
        law.interval("frequency_exponent")
    with pytest.raises(ValueError, match="parameter"):
        law.interval("lambda")
    with pytest.raises(ValueError, match="confidence"):
        law.interval("kappa", confidence=1.5)
    with pytest.raises(ValueError, match="not fitted"):
        V1Law(kappa=0.03).interval("kappa")


def test_the_tolerance_is_read_from_the_chapter_settings():
    from frictionlib.book.config import BookConfig

    config = BookConfig.load()
    assert ub.v1_tolerance(config) == config.sections["v1_design"]["tolerance"]

    class Bad:
        def section(self, name, key=None):
            return {"tolerance": -0.4}[key]

    with pytest.raises(ValueError, match="tolerance"):
        ub.v1_tolerance(Bad())


def test_calibration_checks_and_switching_speed():
    cal = ub.V1Calibration(factor=1.5, n_seeds=10, rms_ratio=0.5, rms_ratio_low=0.4, rms_ratio_high=0.6)
    law = V1Law(kappa=0.04)
    t = np.arange(0, 2.0, 1e-3)
    x = 1e-3 * np.sin(2 * np.pi * 1.5 * t)
    np.testing.assert_allclose(cal.switching_speed(law, x, 1e-3), 1.5 * ub.design_v1(law, x, 1e-3))
    for change, name in [(dict(factor=0.0), "factor"), (dict(design_method="spectral"), "design_method"),
                         (dict(n_seeds=0), "n_seeds"), (dict(rms_ratio=0.7), "interval"),
                         (dict(criterion=""), "criterion")]:
        with pytest.raises(ValueError, match=name):
            ub.V1Calibration(**{**cal.to_dict(), **change})


def test_designed_v1_with_replicates_is_the_law_evaluated_with_each_replicate():
    """design_v1_replicates: on the law it is design_v1; a replicate equal to the law reproduces it; a fixed law's
    replicates scale with kappa alone; a power law's replicates use their own exponents."""
    t = np.arange(0, 4.0, 1e-3)
    x = np.stack([1e-3 * np.sin(2 * np.pi * 1.5 * t), 3e-3 * np.sin(2 * np.pi * 0.5 * t)])
    A, f = ub.equivalent_sinusoid(x, 1e-3)
    fixed = V1Law(kappa=0.02)
    v1, reps = ub.design_v1_replicates(fixed, {"kappa": np.array([0.02, 0.04, np.nan])}, x, 1e-3)
    np.testing.assert_array_equal(v1, ub.design_v1(fixed, x, 1e-3))
    assert reps.shape == (3, 2)
    np.testing.assert_allclose(reps[0], v1, rtol=1e-15)
    np.testing.assert_allclose(reps[1], 2 * v1, rtol=1e-15)
    assert np.all(np.isnan(reps[2]))
    power = V1Law(kappa=0.03, frequency_exponent=0.8, amplitude_exponent=0.4, form="power")
    replicates = {"kappa": np.array([0.03, 0.03]), "frequency_exponent": np.array([0.8, 1.2]),
                  "amplitude_exponent": np.array([0.4, 0.6])}
    v1, reps = ub.design_v1_replicates(power, replicates, x, 1e-3)
    np.testing.assert_allclose(reps[0], v1, rtol=1e-14)
    np.testing.assert_allclose(reps[1], 0.03 * f ** 1.2 * A ** 0.6, rtol=1e-14)


@pytest.mark.parametrize("law, replicates, message", [
    (lambda a, f: a * f, {"kappa": np.ones(3)}, "law must be a V1Law"),
    (V1Law(kappa=0.02), {"frequency_exponent": np.ones(3)}, "'kappa'"),
    (V1Law(kappa=0.02), {"kappa": np.ones((3, 2))}, "1-D"),
    (V1Law(kappa=0.02), {"kappa": np.ones(3), "amplitude_exponent": np.ones(2)}, "amplitude_exponent"),
])
def test_designed_v1_with_replicates_refuses_bad_input(law, replicates, message):
    x = 1e-3 * np.sin(2 * np.pi * np.arange(0, 2.0, 1e-3))
    with pytest.raises(ValueError, match=message):
        ub.design_v1_replicates(law, replicates, x, 1e-3)
