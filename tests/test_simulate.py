"""Simulator: agreement with an exact linear discrete map, batch = loop, hooks, validation."""
import numpy as np
import pytest
import scipy.signal

from frictionlib.controllers import PD, PDParams, SlidingMode, SlidingModeParams
from frictionlib.friction import (GMS, CoulombViscous, CoulombViscousParams, GMSParams, StaticStribeck,
                                  StribeckParams)
from frictionlib.metrics import rms_error
from frictionlib.references import filtered_random, sinusoid
from frictionlib.simulate import Measurement, Plant, SimulationResult
from frictionlib.simulate import simulate as _simulate
from frictionlib.stability import spectral_radius
from frictionlib.book.config import BookConfig

T = 1e-3
MASS = 2.5
ENGINE = {"name": "auto"}


@pytest.fixture(autouse=True, params=["compiled", "python"])
def engine(request):
    """Every test of this module runs on both engines."""
    ENGINE["name"] = request.param
    yield request.param
    ENGINE["name"] = "auto"


def simulate(*args, **kwargs):
    return _simulate(*args, engine=kwargs.pop("engine", ENGINE["name"]), **kwargs)


@pytest.fixture(scope="module")
def ref3():
    return filtered_random(BookConfig.load().reference, seeds=[1, 2, 3], duration=2.0, period=1e-3)


def held_force_map(mass, period, n_sub):
    """Closed form of ``n_sub`` semi-implicit Euler steps of a free mass under a force ``w`` held over the period.

    Each step adds ``h*w/m`` to v and then ``h*v`` to x, so after N steps ``v += T*w/m`` and
    ``x += T*v + h^2*w/m*(1 + 2 + ... + N) = T*v + T^2*w/(2m)*(1 + 1/N)`` (derived by hand, not from the code).
    """
    A = np.array([[1.0, period], [0.0, 1.0]])
    B = np.array([period ** 2 / (2 * mass) * (1 + 1 / n_sub), period / mass])
    return A, B


@pytest.mark.parametrize("n_sub", [10, 7])
def test_pd_on_a_free_mass_matches_the_closed_form_map(ref3, n_sub):
    """Sampled PD loop with friction switched off = scipy.signal.dlsim of the hand-derived map, to 1e-9."""
    kp = np.array([1e4, 4e4, 2e3])
    kd = np.array([50.0, 300.0, 0.0])
    rng = np.random.default_rng(0)
    d = 0.05 * rng.standard_normal((3, ref3.n_samples))      # input disturbance enters the same way as u
    plant = Plant(MASS, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0)))
    x0 = np.array([1e-4, -2e-4, 0.0])
    r = simulate(plant, PD(PDParams(kp, kd)), ref3, substeps=n_sub, input_disturbance=d, initial_position=x0)
    A, B = held_force_map(MASS, T, n_sub)
    for b in range(3):
        K = np.array([kp[b], kd[b]])
        system = scipy.signal.StateSpace(A - np.outer(B, K), np.outer(B, [kp[b], kd[b], 1.0]), np.eye(2),
                                         np.zeros((2, 3)), dt=T)
        inputs = np.column_stack([ref3.position[b], ref3.velocity[b], d[b]])
        _, y, _ = scipy.signal.dlsim(system, inputs, x0=[x0[b], 0.0])
        assert np.abs(r.position[b] - y[:, 0]).max() <= 1e-9 * np.abs(y[:, 0]).max()
        assert np.abs(r.velocity[b] - y[:, 1]).max() <= 1e-9 * np.abs(y[:, 1]).max()
        np.testing.assert_allclose(r.control[b], kp[b] * (ref3.position[b] - y[:, 0])
                                   + kd[b] * (ref3.velocity[b] - y[:, 1]), rtol=0, atol=1e-6)
    np.testing.assert_array_equal(r.friction, 0.0)
    np.testing.assert_array_equal(r.applied_force, r.control + d)


def _zoh_loop(kp, kd, viscous, ref, x0):
    """The exact continuous mass + viscous damping under the held PD force (scipy's ZOH discretisation)."""
    Ac = np.array([[0.0, 1.0], [0.0, -viscous / MASS]])
    Bc = np.array([[0.0], [1.0 / MASS]])
    A, B, *_ = scipy.signal.cont2discrete((Ac, Bc, np.eye(2), np.zeros((2, 1))), T, method="zoh")
    K = np.array([[kp, kd]])
    system = scipy.signal.StateSpace(A - B @ K, B @ np.array([[kp, kd]]), np.eye(2), np.zeros((2, 2)), dt=T)
    _, y, _ = scipy.signal.dlsim(system, np.column_stack([ref.position[0], ref.velocity[0]]), x0=[x0, 0.0])
    return y[:, 0]


def test_viscous_plant_converges_to_the_exact_zoh_solution_at_first_order(ref3):
    """With F = c*v lagged one plant step the simulator is within O(h) of the exact ZOH loop: halving h halves the gap."""
    plant = Plant(MASS, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.4)))
    ref = ref3.take(0)
    exact = _zoh_loop(2e4, 200.0, 0.4, ref, 1e-4)
    gaps = []
    for n_sub in (10, 20, 40):
        r = simulate(plant, PD(PDParams(2e4, 200.0)), ref, substeps=n_sub, initial_position=1e-4)
        gaps.append(np.abs(r.position[0] - exact).max())
    ratios = np.array(gaps[:-1]) / np.array(gaps[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=0.1)
    assert gaps[0] < 0.02 * np.abs(exact).max()


def test_result_object(ref3):
    plant = Plant(1.0, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)))
    r = simulate(plant, PD(PDParams(2e4, 200.0)), ref3)
    assert isinstance(r, SimulationResult) and r.batch == 3 and r.period == pytest.approx(T)
    for name in ("reference", "position", "velocity", "control", "applied_force", "friction", "sliding_variable"):
        assert getattr(r, name).shape == (3, ref3.n_samples)
    np.testing.assert_array_equal(r.error, r.position - ref3.position)
    assert np.all(np.isnan(r.sliding_variable))            # PD has none
    np.testing.assert_array_equal(r.position[:, 0], ref3.position[:, 0])   # starts on the reference
    np.testing.assert_array_equal(r.feedback_velocity, r.velocity)         # no estimator: true state
    assert r.take(1).position.shape == (1, ref3.n_samples)


def _gms(Fs):
    k = np.full(4, 2.5e4)
    return GMSParams(k=k, alpha=np.full(4, 0.25), Fc=1.0, Fs=Fs, Vs=1e-3, delta=2.0, C=20.0, sigma2=0.4)


def test_batch_equals_each_run_alone(ref3):
    """Per-run gains, masses, friction parameters, measurement seeds and disturbances; SMC (switching)."""
    smc = dict(mass=[1.0, 1.2, 0.8], bandwidth=[150.0, 200.0, 250.0], reaching_rate=0.5,
               static_friction=1.1, presliding_uncertainty=1.6, sliding_uncertainty=0.4,
               presliding_velocity=[5e-4, 1e-3, 2e-3])
    masses = np.array([1.0, 1.2, 0.8])
    fs = [1.3, 1.4, 1.5]
    d = 0.02 * np.random.default_rng(3).standard_normal((3, ref3.n_samples))
    meas = dict(noise_std=1e-7, resolution=5e-8)
    seeds = [11, 12, 13]
    batched = simulate(Plant(masses, GMS([_gms(f) for f in fs])), SlidingMode(SlidingModeParams(**smc)), ref3,
                       input_disturbance=d, measurement=Measurement(**meas, seed=seeds))
    for b in range(3):
        one = {k: (v[b] if isinstance(v, list) else v) for k, v in smc.items()}
        alone = simulate(Plant(masses[b], GMS(_gms(fs[b]))), SlidingMode(SlidingModeParams(**one)), ref3.take(b),
                         input_disturbance=d[b:b + 1], measurement=Measurement(**meas, seed=[seeds[b]]))
        for name in ("position", "velocity", "control", "friction", "sliding_variable", "feedback_position"):
            np.testing.assert_array_equal(getattr(batched, name)[b], getattr(alone, name)[0], err_msg=name)


def test_gain_sweep_broadcasts_a_single_reference(ref3):
    plant = Plant(1.0, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)))
    r = simulate(plant, PD(PDParams([1e4, 2e4], [100.0, 200.0])), ref3.take(0))
    assert r.batch == 2
    np.testing.assert_array_equal(r.reference[0], r.reference[1])
    assert not np.array_equal(r.position[0], r.position[1])


def test_measurement_noise_and_quantisation(ref3):
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    ctrl = PD(PDParams(2e4, 200.0))
    q = 1e-6
    r = simulate(plant, ctrl, ref3, measurement=Measurement(noise_std=0.0, resolution=q, seed=0))
    np.testing.assert_allclose(r.feedback_position / q, np.round(r.feedback_position / q), rtol=0, atol=1e-9)
    assert np.abs(r.feedback_position - r.position).max() <= q / 2 * (1 + 1e-9)
    r = simulate(plant, ctrl, ref3, measurement=Measurement(noise_std=2e-6, seed=5))
    dev = r.feedback_position - r.position
    assert np.std(dev) == pytest.approx(2e-6, rel=0.05)
    r2 = simulate(plant, ctrl, ref3, measurement=Measurement(noise_std=2e-6, seed=5))
    np.testing.assert_array_equal(r.position, r2.position)                 # seeded: reproducible


class DelayedPosition:
    """A test estimator: returns the previous measurement and its backward difference; logs its calls."""

    def reset(self, batch, period, x0):
        self.calls = [("reset", batch, period, np.array(x0))]
        self.period = period
        self.last = np.array(x0, dtype=float)
        self.previous = np.array(x0, dtype=float)

    def update(self, measured_position, applied_force):
        self.calls.append(("update", np.array(measured_position), np.array(applied_force)))
        out = (self.last.copy(), (self.last - self.previous) / self.period)
        self.previous, self.last = self.last, np.array(measured_position, dtype=float)
        return out


def test_estimator_hook(ref3):
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    est = DelayedPosition()
    r = simulate(plant, PD(PDParams(5e3, 100.0)), ref3, estimator=est, engine="auto")   # a user estimator: Python
    n = ref3.n_samples
    assert est.calls[0][0] == "reset" and est.calls[0][1] == 3 and est.calls[0][2] == pytest.approx(T)
    updates = est.calls[1:]
    assert len(updates) == n
    np.testing.assert_array_equal(updates[0][2], 0.0)                      # no force before the first period
    for k in (1, 7, n - 1):
        np.testing.assert_array_equal(updates[k][1], r.position[:, k])      # measured = true (no Measurement)
        np.testing.assert_array_equal(updates[k][2], r.control[:, k - 1])   # force of the previous period
    np.testing.assert_array_equal(r.feedback_position[:, 1:], r.position[:, :-1])   # controller got the estimate


def test_halving_the_plant_step_barely_changes_the_error(ref3):
    plant = Plant(1.0, GMS(_gms(1.4)))
    ctrl = PD(PDParams(2e4, 200.0))
    e10 = rms_error(simulate(plant, ctrl, ref3, substeps=10).error, T, 0.5)
    e20 = rms_error(simulate(plant, ctrl, ref3, substeps=20).error, T, 0.5)
    np.testing.assert_allclose(e10, e20, rtol=0.02)


def test_sinusoid_reference_runs_in_the_loop():
    ref = sinusoid([1e-3, 2e-3], [1.0, 2.0], duration=1.0, ramp_duration=0.25, period=1e-3)
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    r = simulate(plant, PD(PDParams(2e4, 200.0)), ref)
    assert np.abs(r.error).max() < 0.1 * 1e-3


def test_validation():
    good = Plant(1.0, CoulombViscous(CoulombViscousParams(1.0)))
    with pytest.raises(ValueError, match="mass"):
        Plant(0.0, good.friction)
    with pytest.raises(ValueError, match="mass"):
        Plant(np.ones((2, 2)), good.friction)
    with pytest.raises(ValueError, match="mass"):
        Plant(np.nan, good.friction)
    with pytest.raises(ValueError, match="friction"):
        Plant(1.0, "Coulomb")
    with pytest.raises(ValueError, match="rows"):
        Plant([1.0, 2.0], GMS([_gms(1.3), _gms(1.4), _gms(1.5)]))
    with pytest.raises(ValueError, match="noise_std"):
        Measurement(noise_std=-1.0)
    with pytest.raises(ValueError, match="resolution"):
        Measurement(resolution=np.nan)
    with pytest.raises(ValueError, match="seed"):
        Measurement(seed=-3)
    ref = sinusoid([1e-3, 2e-3], 1.0, duration=0.1, period=1e-3)
    ctrl = PD(PDParams(1e3))
    with pytest.raises(ValueError, match="batch"):
        simulate(good, PD(PDParams([1.0, 2.0, 3.0])), ref)
    with pytest.raises(ValueError, match="input_disturbance"):
        simulate(good, ctrl, ref, input_disturbance=np.zeros((2, 5)))
    with pytest.raises(ValueError, match="input_disturbance"):
        simulate(good, ctrl, ref, input_disturbance=np.full((2, ref.n_samples), np.nan))
    with pytest.raises(ValueError, match="substeps"):
        simulate(good, ctrl, ref, substeps=0)
    with pytest.raises(ValueError, match="batch"):
        simulate(good, ctrl, ref, measurement=Measurement(noise_std=1e-6, seed=[1, 2, 3]))
    with pytest.raises(ValueError, match="initial_position"):
        simulate(good, ctrl, ref, initial_position=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="controller"):
        simulate(good, lambda *a: 0.0, ref)


def test_pure_p_sampled_loop_is_unstable_without_dry_friction_pd_is_not():
    """Why P and PD both exist: with a zero-order hold the pure P loop on a mass with only viscous
    damping (0.4 N s/m) grows (spectral radius of the exact map > 1); the D term makes it decay."""
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.4)))
    ref = sinusoid(0.0, 1.0, duration=2.0, period=1e-3)
    r = simulate(plant, PD(PDParams([2e4, 2e4], [0.0, 200.0])), ref, initial_position=1e-4)
    first, last = np.abs(r.error[:, :200]).max(axis=1), np.abs(r.error[:, -200:]).max(axis=1)
    assert last[0] > 2 * first[0]          # P: growth rate ~4.3 1/s -> x ~5 over 2 s
    assert last[1] < 1e-6 * first[1]       # PD: decays
    radius = spectral_radius([2e4, 2e4], [0.0, 200.0], mass=1.0, viscous=0.4, period=T, substeps=10)
    assert radius[0] > 1 > radius[1]
