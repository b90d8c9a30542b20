"""The compiled closed loop equals the Python reference loop for every controller, estimator and friction model.

Continuous laws must agree to 1e-12 (relative to each signal's scale). For
switching laws a last-bit difference may flip one sign decision taken within
rounding of ``s = 0``: there the two must agree to 1e-12 up to the first such
decision and give the same RMS and maximum error to three significant figures
over a batch of seeds; the number of runs that contained such a decision is
printed (``pytest -s``) and bounded by the batch.
"""
import numpy as np
import pytest

from frictionlib.controllers import (PD, AdaptiveSlidingMode, AdaptiveSlidingModeParams, DivergenceGuard,
                                     ForceLimit, PDParams, PFeedforward, PFeedforwardParams, SlidingMode, SlidingModeParams,
                                     StackedController)
from frictionlib.disturbances import Measurement, gaussian_input_disturbance
from frictionlib.estimators import BackwardDifference, KalmanVelocity, StackedEstimator
from frictionlib.friction import (GMS, AsperityModel, CoulombViscous, CoulombViscousParams,
                                  GMSParams, LuGre, LuGreParams, StaticStribeck, StribeckParams)
from frictionlib.metrics import max_error, rms_error
from frictionlib.references import filtered_random
from frictionlib.simulate import RECORDS, Plant, simulate
from frictionlib.uncertainty_band import V1Law
from frictionlib.book.config import BookConfig
import dataclasses

T = 1e-3
SEEDS = [1, 2, 3, 4, 5, 6]
TOL = 1e-12
FIELDS = ("position", "velocity", "feedback_position", "feedback_velocity", "control", "applied_force",
          "friction", "sliding_variable")


@pytest.fixture(scope="module")
def ref():
    return filtered_random(BookConfig.load().reference, seeds=SEEDS, duration=1.5, period=1e-3)


def _gms(n=4, Fs=1.4):
    k = 1e5 * np.linspace(2, 0.5, n) / np.linspace(2, 0.5, n).sum()
    return GMSParams(k=k, alpha=np.full(n, 1 / n), Fc=1.0, Fs=Fs, Vs=1e-3, delta=2.0, C=20.0, sigma2=0.4)


FRICTION = {
    "coulomb": lambda: CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)),
    "stribeck": lambda: StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)),
    "gms-per-run": lambda: GMS([_gms(4, fs) for fs in np.linspace(1.3, 1.5, len(SEEDS))]),
    "lugre": lambda: LuGre(LuGreParams(sigma0=1e5, sigma1=300.0, sigma2=0.4, Fc=1.0, Fs=1.4, vs=1e-3)),
    "asperity": lambda: AsperityModel(dataclasses.replace(BookConfig.load().plant, seed=3, n_junctions=60)),
}


def _smc(**over):
    base = dict(mass=1.0, bandwidth=200.0, reaching_rate=0.5, static_friction=1.1, presliding_uncertainty=1.6,
                sliding_uncertainty=0.4, presliding_velocity=1e-3)
    base.update(over)
    return SlidingModeParams(**base)


def _per_run(values):
    return np.resize(np.asarray(values, dtype=float), len(SEEDS))


CONTINUOUS = {
    "P": lambda: PD(PDParams(_per_run([1e4, 2e4, 4e4]))),
    "PD": lambda: PD(PDParams(_per_run([2e4, 4e4]), _per_run([100.0, 300.0, 200.0]))),
    "PD+FF(GMS)": lambda: PFeedforward(PFeedforwardParams(2e4, 200.0, mass=1.0), GMS(_gms(6))),
    "P+FF(none)": lambda: PFeedforward(PFeedforwardParams(2e4, 0.0, mass=1.0), None),
    "SMC boundary layer": lambda: SlidingMode(_smc(boundary_layer=_per_run([2e-3, 5e-3]))),
    "guarded PD": lambda: DivergenceGuard(PD(PDParams(_per_run([2e4, 1e8]), 200.0)), 2e-3),
    "saturated PD+FF": lambda: ForceLimit(PFeedforward(PFeedforwardParams(2e4, 200.0, mass=1.0), GMS(_gms(6))),
                                          _per_run([0.8, 1.5, np.inf])),
    "guarded saturated P": lambda: DivergenceGuard(ForceLimit(PD(PDParams(_per_run([1e4, 1e8]))), 50.0), 2e-3),
}
SWITCHING = {
    "SMC": lambda: SlidingMode(_smc(mass=_per_run([1.0, 1.2]), presliding_velocity=_per_run([5e-4, 1e-3, 2e-3]))),
    "SMC reference regime": lambda: SlidingMode(_smc(regime_velocity="reference")),
    "adaptive SMC": lambda: AdaptiveSlidingMode(AdaptiveSlidingModeParams(
        _smc(), V1Law(kappa=0.03), window=0.3)),
    "saturated SMC": lambda: ForceLimit(SlidingMode(_smc()), _per_run([1.0, 2.5])),
    "stacked PD + guarded SMC": lambda: StackedController(
        [PD(PDParams(2e4, 200.0)), DivergenceGuard(SlidingMode(_smc()), 1e-2)], [2, len(SEEDS) - 2]),
}
ESTIMATORS = {
    "true state": lambda: None,
    "backward difference": lambda: BackwardDifference(),
    "backward difference, low-pass": lambda: BackwardDifference(80.0),
    "Kalman (x, v)": lambda: KalmanVelocity(1.0, 1e-7, 1e-7, 1.0),
    "Kalman (x, v, force)": lambda: KalmanVelocity(1.0, 1e-7, 1e-7, 1.0, unmodelled_force_state=True),
    "stacked": lambda: StackedEstimator([BackwardDifference(50.0), KalmanVelocity(1.0, 1e-7, 1e-7, 1.0),
                                         KalmanVelocity(1.0, 1e-7, 1e-7, 1.0, unmodelled_force_state=True)],
                                        [2, 2, len(SEEDS) - 4]),
}


def _both(make_plant, make_controller, make_estimator, ref, noisy=True):
    out = {}
    d = 0.05 * gaussian_input_disturbance(1.0, ref.n_samples, T, [101 + s for s in SEEDS])
    for engine in ("compiled", "python"):
        options = {}
        if noisy:
            options = dict(input_disturbance=d,
                           measurement=Measurement(noise_std=5e-8, resolution=1e-7, seed=[201 + s for s in SEEDS]))
        controller = make_controller()
        out[engine] = (simulate(Plant(_per_run([1.0, 1.1]), make_plant()), controller, ref,
                                estimator=make_estimator(), engine=engine, **options), controller)
    return out["compiled"], out["python"]


def _first_difference(a, b):
    """Per run: the first sample where any record differs by more than TOL of its scale (n if none)."""
    n = a.position.shape[1]
    first = np.full(a.batch, n)
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        scale = np.max(np.abs(np.nan_to_num(y)), axis=1, keepdims=True) + 1e-300
        bad = ~((np.abs(x - y) <= TOL * scale) | (np.isnan(x) & np.isnan(y)))
        first = np.minimum(first, np.where(bad.any(axis=1), bad.argmax(axis=1), n))
    return first


@pytest.mark.parametrize("friction", list(FRICTION))
@pytest.mark.parametrize("law", list(CONTINUOUS))
def test_continuous_laws_agree(ref, law, friction):
    estimator = "stacked" if friction == "gms-per-run" else "Kalman (x, v, force)"
    (fast, guard_fast), (slow, guard_slow) = _both(FRICTION[friction], CONTINUOUS[law], ESTIMATORS[estimator], ref)
    assert np.all(_first_difference(fast, slow) == ref.n_samples)
    if isinstance(guard_fast, DivergenceGuard):
        np.testing.assert_array_equal(guard_fast.diverged, guard_slow.diverged)
        assert guard_fast.diverged.any() and not guard_fast.diverged.all()     # the guard did act


@pytest.mark.parametrize("estimator", list(ESTIMATORS))
def test_estimators_agree(ref, estimator):
    (fast, _), (slow, _) = _both(FRICTION["gms-per-run"], CONTINUOUS["PD"], ESTIMATORS[estimator], ref)
    assert np.all(_first_difference(fast, slow) == ref.n_samples)


def _near_zero_decision(result, first, law_rows):
    """True where the first differing sample follows a switching decision on |s| within rounding of 0."""
    out = np.zeros(result.batch, dtype=bool)
    for b in np.flatnonzero(first < result.position.shape[1]):
        k = first[b]
        s = result.sliding_variable[b, max(k - 1, 0):k + 1]
        out[b] = np.any(np.abs(s) <= 1e-9 * np.nanmax(np.abs(result.sliding_variable[b])))
    return out


@pytest.mark.parametrize("friction", ["gms-per-run", "asperity", "stribeck"])
@pytest.mark.parametrize("law", list(SWITCHING))
def test_switching_laws_agree(ref, law, friction):
    (fast, _), (slow, _) = _both(FRICTION[friction], SWITCHING[law], ESTIMATORS["stacked"], ref)
    first = _first_difference(fast, slow)
    flipped = first < ref.n_samples
    near_zero = _near_zero_decision(slow, first, None)
    print(f"{law} on {friction}: {int(flipped.sum())} of {fast.batch} runs contained a sign decision "
          "within rounding of s = 0")
    assert np.all(near_zero[flipped]), "a difference that does not start at a decision on s = 0"
    for measure in (rms_error, max_error):
        np.testing.assert_allclose(measure(fast.error, T, 0.3), measure(slow.error, T, 0.3), rtol=5e-4)


def test_auto_engine_and_forced_engines(ref):
    plant = Plant(1.0, FRICTION["stribeck"]())

    class Mine(PD):
        def _control(self, k, x, v, reference):
            return super()._control(k, x, v, reference) * 0.5

    with pytest.raises(ValueError, match="compiled"):
        simulate(plant, Mine(PDParams(2e4, 200.0)), ref, engine="compiled")
    auto = simulate(plant, Mine(PDParams(2e4, 200.0)), ref)                      # falls back to Python
    python = simulate(plant, Mine(PDParams(2e4, 200.0)), ref, engine="python")
    np.testing.assert_array_equal(auto.position, python.position)
    with pytest.raises(ValueError, match="engine"):
        simulate(plant, PD(PDParams(1.0)), ref, engine="numba")


def test_record_subset_keeps_the_error_and_saves_memory(ref):
    plant = Plant(1.0, FRICTION["gms-per-run"]())
    full = simulate(plant, SlidingMode(_smc()), ref)
    for engine in ("compiled", "python"):
        lean = simulate(plant, SlidingMode(_smc()), ref, record=("control",), engine=engine)
        np.testing.assert_array_equal(lean.error, full.error)
        np.testing.assert_array_equal(lean.control, full.control)
        assert all(getattr(lean, name) is None for name in RECORDS if name != "control")
        assert lean.take([1, 2]).error.shape == (2, ref.n_samples)
    only_error = simulate(plant, SlidingMode(_smc()), ref, record=())
    np.testing.assert_array_equal(only_error.error, full.error)
    with pytest.raises(ValueError, match="record"):
        simulate(plant, SlidingMode(_smc()), ref, record=("positions",))


def test_non_finite_control_is_reported_by_both_engines(ref):
    plant = Plant(1.0, FRICTION["coulomb"]())
    for engine in ("compiled", "python"):
        with pytest.raises(ValueError, match="non-finite"), np.errstate(over="ignore", invalid="ignore"):
            simulate(plant, PD(PDParams(1e12, 0.0)), ref.take(0), engine=engine, initial_position=1.0)


def test_threaded_chunks_equal_one_thread(ref):
    plant = Plant(_per_run([1.0, 1.1]), FRICTION["gms-per-run"]())
    runs = {}
    for threads in (1, 4):
        guard = DivergenceGuard(SlidingMode(_smc(bandwidth=_per_run([200.0, 300.0]))), 1e-2)
        estimator = ESTIMATORS["stacked"]()
        runs[threads] = simulate(plant, guard, ref, estimator=estimator, threads=threads,
                                 measurement=Measurement(noise_std=5e-8, resolution=1e-7, seed=SEEDS)), guard
    for name in FIELDS + ("error",):
        np.testing.assert_array_equal(getattr(runs[1][0], name), getattr(runs[4][0], name), err_msg=name)
    np.testing.assert_array_equal(runs[1][1].diverged, runs[4][1].diverged)
    with pytest.raises(ValueError, match="threads"):
        simulate(plant, PD(PDParams(1.0)), ref, threads=0)


def test_force_limit_saturates_the_force_and_an_infinite_limit_changes_nothing(ref):
    """The saturated force never exceeds its limit (and does reach it); ``inf`` is the controller unwrapped."""
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    limits = _per_run([0.9, 1.3])
    for engine in ("compiled", "python"):
        run = simulate(plant, ForceLimit(PD(PDParams(2e4, 100.0)), limits), ref, engine=engine)
        assert np.all(np.abs(run.control) <= limits[:, None])
        assert np.all(np.abs(run.control).max(axis=1) == limits)
        free = simulate(plant, PD(PDParams(2e4, 100.0)), ref, engine=engine)
        same = simulate(plant, ForceLimit(PD(PDParams(2e4, 100.0)), np.inf), ref, engine=engine)
        assert np.array_equal(free.control, same.control) and np.array_equal(free.error, same.error)
    with pytest.raises(ValueError, match="limit must be a positive number"):
        ForceLimit(PD(PDParams(2e4, 100.0)), -1.0)
