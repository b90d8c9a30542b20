"""State estimators: the interface, convergence on exact data, noise performance, filterpy agreement, input checks."""
import numpy as np
import pytest
import scipy.signal

from frictionlib.disturbances import gaussian_input_disturbance, position_noise, quantize
from frictionlib.estimators import (BackwardDifference, KalmanVelocity, StateEstimator, estimate_record,
                                    mass_transition)
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.plant import simulate_open_loop
from frictionlib.book.config import BookConfig

T = 1e-3
N = 4000
NOISE = BookConfig.load().noise
MASS = np.array([1.0, 1.0, 2.0])
TIME = np.arange(N) * T
# known applied forces, held over each period (smooth, square wave, offset cosine)
FORCE = np.stack([np.sin(2 * np.pi * 2 * TIME), 0.5 * np.sign(np.sin(2 * np.pi * 1 * TIME)),
                  2.0 * np.cos(2 * np.pi * 3 * TIME)])


def _zoh_truth(net_force, mass, x0, v0):
    """Sampled state of ``m*xdd = u`` under a held force, from scipy's ZOH discretisation (independent of ours)."""
    xs, vs = [], []
    for b in range(net_force.shape[0]):
        A = np.array([[0.0, 1.0], [0.0, 0.0]])
        Bc = np.array([[0.0], [1.0 / mass[b]]])
        Ad, Bd, *_ = scipy.signal.cont2discrete((A, Bc, np.eye(2), np.zeros((2, 1))), T, method="zoh")
        _, _, state = scipy.signal.dlsim((Ad, Bd, np.eye(2), np.zeros((2, 1)), T), net_force[b], x0=[x0[b], v0[b]])
        xs.append(state[:, 0])
        vs.append(state[:, 1])
    return np.array(xs), np.array(vs)


def _rms(e, skip=200):
    return np.sqrt(np.mean(e[:, skip:] ** 2, axis=1))


def test_interface():
    assert issubclass(BackwardDifference, StateEstimator) and issubclass(KalmanVelocity, StateEstimator)
    with pytest.raises(TypeError):
        StateEstimator()
    est = KalmanVelocity(1.0, 1e-7, 1e-7, 1.0)
    est.reset(3, T, 0.0)
    p, v = est.update(np.zeros(3), np.zeros(3))
    assert p.shape == v.shape == (3,)


def test_zoh_matrices_match_scipy():
    F, B = mass_transition(T, MASS)
    for b, m in enumerate(MASS):
        Ad, Bd, *_ = scipy.signal.cont2discrete((np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0 / m]]),
                                                 np.eye(2), np.zeros((2, 1))), T, method="zoh")
        np.testing.assert_allclose(F, Ad, rtol=1e-14)
        np.testing.assert_allclose(B[b], Bd, rtol=1e-12)


@pytest.mark.parametrize("force_state", [False, True])
def test_kalman_converges_to_the_true_state_on_noise_free_linear_data(force_state):
    # the runs start with velocities the filter does not know (it assumes rest)
    v0 = np.array([5e-3, -2e-3, 1e-3])
    x, v = _zoh_truth(FORCE, MASS, np.zeros(3), v0)
    kf = KalmanVelocity(MASS, NOISE.position_noise_std, NOISE.encoder_resolution, 1.0,
                        unmodelled_force_state=force_state)
    p_hat, v_hat = estimate_record(kf, x, FORCE, T, x0=0.0)
    assert np.max(np.abs(v_hat[:, 0] - v[:, 0])) > 1e-4           # it did start wrong
    assert np.max(np.abs(v_hat[:, -1000:] - v[:, -1000:])) < 1e-11
    assert np.max(np.abs(p_hat[:, -1000:] - x[:, -1000:])) < 1e-13
    if force_state:
        assert np.max(np.abs(kf.unmodelled_force)) < 1e-9


def test_force_state_filter_estimates_a_constant_unknown_force():
    bias = np.array([-0.7, 0.3, 1.2])                               # N, not given to the filter
    x, v = _zoh_truth(FORCE + bias[:, None], MASS, np.zeros(3), np.zeros(3))
    kf = KalmanVelocity(MASS, NOISE.position_noise_std, NOISE.encoder_resolution, 1.0,
                        unmodelled_force_state=True)
    _, v_hat = estimate_record(kf, x, FORCE, T, x0=0.0)
    np.testing.assert_allclose(kf.unmodelled_force, bias, rtol=1e-6)
    assert np.max(np.abs(v_hat[:, -500:] - v[:, -500:])) < 1e-9
    # the 2-state filter cannot: a constant unmodelled force leaves a velocity bias
    _, v_two = estimate_record(KalmanVelocity(MASS, NOISE.position_noise_std, NOISE.encoder_resolution, 1.0),
                               x, FORCE, T, x0=0.0)
    assert np.all(np.abs(np.mean(v_two[:, -500:] - v[:, -500:], axis=1)) > 1e-5)


@pytest.mark.parametrize("noise_std", [NOISE.position_noise_std, 1e-6])
def test_kalman_beats_backward_difference_with_white_unmodelled_force(noise_std):
    # the 2-state filter's own assumption: an unknown white force of 1 N std on top of the known one
    unknown = gaussian_input_disturbance(1.0, N, T, NOISE.disturbance_seeds[:3])
    x, v = _zoh_truth(FORCE + unknown, MASS, np.zeros(3), np.zeros(3))
    y = quantize(x + position_noise(noise_std, N, NOISE.measurement_seeds[:3]), NOISE.encoder_resolution)
    _, v_bd = estimate_record(BackwardDifference(), y, FORCE, T, x0=0.0)
    _, v_kf = estimate_record(KalmanVelocity(MASS, noise_std, NOISE.encoder_resolution, 1.0), y, FORCE, T, x0=0.0)
    assert np.all(_rms(v_kf - v) < 0.8 * _rms(v_bd - v))


def test_force_state_kalman_beats_backward_difference_on_a_frictional_mass():
    # unmodelled Coulomb + viscous friction (1 N, 0.4 N s/m) with sticking phases, stored noise levels
    force = np.stack([2.0 * np.sin(2 * np.pi * 2 * TIME), 1.5 * np.sin(2 * np.pi * 1 * TIME) + 0.3,
                      1.0 + 0.2 * np.sin(2 * np.pi * 3 * TIME)])
    sub = 10
    plant = CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4))
    run = simulate_open_loop(plant, np.repeat(force, sub, axis=1), 1.0, T / sub)
    # sample k is the state at t_k = k*T (after k held periods)
    x = np.concatenate([np.zeros((3, 1)), run["x"][:, sub - 1:-1:sub]], axis=1)
    v = np.concatenate([np.zeros((3, 1)), run["v"][:, sub - 1:-1:sub]], axis=1)
    y = quantize(x + position_noise(NOISE.position_noise_std, N, NOISE.measurement_seeds[:3]),
                 NOISE.encoder_resolution)
    _, v_bd = estimate_record(BackwardDifference(), y, force, T, x0=0.0)
    kf = KalmanVelocity.from_noise(NOISE, 1.0, unmodelled_force_state=True)
    _, v_kf = estimate_record(kf, y, force, T, x0=0.0)
    assert np.all(_rms(v_kf - v) < 0.8 * _rms(v_bd - v))


def _filterpy_record(kf, y, u, x0):
    """The single-run oracle: one filterpy KalmanFilter per run with our filter's matrices (after its reset)."""
    from filterpy.kalman import KalmanFilter

    batch, n = y.shape
    position, velocity = np.empty((batch, n)), np.empty((batch, n))
    covariance = None
    for b in range(batch):
        f = KalmanFilter(dim_x=kf.dim_x, dim_z=1, dim_u=1)
        f.F, f.B, f.H, f.Q, f.R = kf.F.copy(), kf.B[b][:, None].copy(), kf.H.copy(), kf.Q.copy(), kf.R.copy()
        f.x = np.zeros((kf.dim_x, 1))
        f.x[0, 0] = x0[b]
        f.P = kf.P0.copy()
        previous = 0.0
        for k in range(n):
            f.predict(u=np.array([[previous]]))
            f.update(y[b, k])
            position[b, k], velocity[b, k] = f.x[0, 0], f.x[1, 0]
            previous = u[b, k]
        covariance = f.P.copy()
    return position, velocity, covariance


@pytest.mark.parametrize("force_state", [False, True])
def test_vectorised_kalman_equals_filterpy(force_state):
    y = quantize(_zoh_truth(FORCE, MASS, np.zeros(3), np.zeros(3))[0]
                 + position_noise(1e-6, N, NOISE.measurement_seeds[:3]), NOISE.encoder_resolution)
    n = 1500
    x0 = [0.0, 1e-6, -1e-6]
    kf = KalmanVelocity(MASS, 1e-6, NOISE.encoder_resolution, 1.0, unmodelled_force_state=force_state)
    ours = estimate_record(kf, y[:, :n], FORCE[:, :n], T, x0=x0) + (kf.covariance,)
    kf.reset(3, T, x0)
    oracle = _filterpy_record(kf, y[:, :n], FORCE[:, :n], x0)
    # the same arithmetic up to summation order: equal to 1e-10 of each signal's scale
    for mine, reference in zip(ours, oracle):
        np.testing.assert_allclose(mine, reference, rtol=1e-10, atol=1e-10 * np.max(np.abs(reference)))


def test_backward_difference_exact_on_a_ramp_and_first_sample():
    slope = np.array([1e-3, -2e-3])
    y = slope[:, None] * TIME[None, :500] + 1e-4
    p, v = estimate_record(BackwardDifference(), y, np.zeros_like(y), T)
    np.testing.assert_array_equal(v[:, 0], 0.0)                     # no earlier sample: starts at rest
    np.testing.assert_allclose(v[:, 1:], np.broadcast_to(slope[:, None], (2, 499)), rtol=1e-9)
    np.testing.assert_array_equal(p, y)


def test_backward_difference_low_pass_gain_and_noise_reduction():
    cutoff = 50.0
    a = np.exp(-2 * np.pi * cutoff * T)
    # unit DC gain: a constant velocity is reached
    y = 2e-3 * TIME[None, :2000]
    _, v = estimate_record(BackwardDifference(cutoff), y, np.zeros_like(y), T)
    np.testing.assert_allclose(v[0, -1], 2e-3, rtol=1e-9)
    # white position noise: raw difference variance 2 s^2/T^2, filtered by (1-a)/(1+a)
    w = position_noise(1e-6, 40_000, NOISE.measurement_seeds[:2])
    _, v_raw = estimate_record(BackwardDifference(), w, np.zeros_like(w), T)
    _, v_lp = estimate_record(BackwardDifference(cutoff), w, np.zeros_like(w), T)
    np.testing.assert_allclose(v_raw[:, 1:].var(axis=1), 2e-12 / T ** 2, rtol=0.03)
    # the differenced noise d_k = (e_k - e_{k-1})/T is MA(1) (autocovariances 2s^2/T^2, -s^2/T^2);
    # through y_k = a*y_{k-1} + (1-a)*d_k its variance becomes 2 s^2/T^2 * (1-a)^2/(1+a)
    expected = 2e-12 / T ** 2 * (1 - a) ** 2 / (1 + a)
    np.testing.assert_allclose(v_lp[:, 1000:].var(axis=1), expected, rtol=0.05)


@pytest.mark.parametrize("make, name", [
    (lambda: KalmanVelocity(0.0, 1e-7, 1e-7, 1.0), "mass"),
    (lambda: KalmanVelocity([1.0, -1.0], 1e-7, 1e-7, 1.0), "mass"),
    (lambda: KalmanVelocity(1.0, -1e-7, 1e-7, 1.0), "position_noise_std"),
    (lambda: KalmanVelocity(1.0, np.nan, 1e-7, 1.0), "position_noise_std"),
    (lambda: KalmanVelocity(1.0, 1e-7, -1e-7, 1.0), "resolution"),
    (lambda: KalmanVelocity(1.0, 1e-7, 1e-7, 0.0), "unmodelled_force_std"),
    (lambda: KalmanVelocity(1.0, 1e-7, 1e-7, 1.0, force_correlation_time=0.0), "force_correlation_time"),
    (lambda: KalmanVelocity(1.0, 1e-7, 1e-7, 1.0, unmodelled_force_state="yes"), "unmodelled_force_state"),
    (lambda: BackwardDifference(cutoff=-5.0), "cutoff"),
])
def test_constructor_checks(make, name):
    with pytest.raises((ValueError, TypeError), match=name):     # TypeError: a flag that is not a bool
        make()


@pytest.mark.parametrize("estimator", [BackwardDifference(20.0), KalmanVelocity(1.0, 1e-7, 1e-7, 1.0),
                                       KalmanVelocity(1.0, 1e-7, 1e-7, 1.0, unmodelled_force_state=True)])
def test_reset_and_update_checks(estimator):
    with pytest.raises(ValueError, match="period"):
        estimator.reset(2, 0.0, 0.0)
    with pytest.raises(ValueError, match="period"):
        estimator.reset(2, np.nan, 0.0)
    with pytest.raises(ValueError, match="batch"):
        estimator.reset(0, T, 0.0)
    with pytest.raises(ValueError, match="x0"):
        estimator.reset(2, T, [0.0, 0.0, 0.0])
    estimator.reset(2, T, 0.0)
    with pytest.raises(ValueError, match="measured_position"):
        estimator.update([0.0, np.nan], [0.0, 0.0])
    with pytest.raises(ValueError, match="measured_position"):
        estimator.update([0.0, 0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="applied_force"):
        estimator.update([0.0, 0.0], [np.inf, 0.0])


def test_batch_and_nyquist_checks():
    with pytest.raises(ValueError, match="mass"):
        KalmanVelocity([1.0, 2.0], 1e-7, 1e-7, 1.0).reset(3, T, 0.0)
    with pytest.raises(ValueError, match="cutoff"):
        BackwardDifference(600.0).reset(1, T, 0.0)
    with pytest.raises(ValueError, match="before reset"):
        BackwardDifference().update([0.0], [0.0])
    with pytest.raises(ValueError, match="unmodelled_force_state"):
        kf = KalmanVelocity(1.0, 1e-7, 1e-7, 1.0)
        kf.reset(1, T, 0.0)
        kf.unmodelled_force
    with pytest.raises(ValueError, match="applied_force"):
        estimate_record(BackwardDifference(), np.zeros((2, 10)), np.zeros((2, 9)), T)
