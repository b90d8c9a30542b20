"""Controllers: control laws, SMC reaching and band, boundary layer limit, feedforward use, validation."""
import json

import numpy as np
import pytest

from frictionlib.controllers import (P, PD, PDParams, PFeedforward, PFeedforwardParams, SlidingMode,
                                     SlidingModeParams, hermite_upsample, load_parameter_sets)
from frictionlib.friction import (GMS, CoulombViscous, CoulombViscousParams, GMSParams, StaticStribeck,
                                  StribeckParams)
from frictionlib.metrics import rms_error
from frictionlib.book.config import BookConfig
from frictionlib.references import Reference, filtered_random
from frictionlib.simulate import Plant, simulate

T = 1e-3
MASS = 2.5  # not 1, so that a dropped mass term in a control law shows


def smc_params(**over):
    base = dict(mass=MASS, bandwidth=200.0, reaching_rate=2.0, static_friction=1.0,
                presliding_uncertainty=1.5, sliding_uncertainty=0.3, presliding_velocity=1e-3)
    base.update(over)
    return SlidingModeParams(**base)


def constant_reference(batch, n=5, x=0.0, v=0.0, a=0.0):
    t = np.arange(n) * T
    full = lambda val: np.broadcast_to(np.asarray(val, dtype=float).reshape(-1, 1), (batch, n)).copy()  # noqa
    return Reference(t, full(x), full(v), full(a), trajectory=False)      # desired states, not a trajectory


@pytest.fixture(scope="module")
def random_ref():
    return filtered_random(BookConfig.load().reference, seeds=[1, 2], duration=2.0, period=1e-3)


# ----------------------------------------------------------------------------- control laws

def test_pd_law_with_per_run_gains():
    ref = constant_reference(3, x=[1e-3, 0.0, -1e-3], v=[0.0, 0.01, 0.0])
    c = PD(PDParams(proportional_gain=[1e3, 2e3, 3e3], derivative_gain=[0.0, 10.0, 20.0]))
    c.reset(3, ref)
    x = np.array([0.0, 1e-3, 0.0])
    v = np.array([0.0, 0.0, 0.02])
    u = c(2, x, v, ref)
    expected = np.array([1e3 * 1e-3, 2e3 * -1e-3 + 10.0 * 0.01, 3e3 * -1e-3 + 20.0 * -0.02])
    np.testing.assert_allclose(u, expected, rtol=1e-14)
    assert c.sliding_variable is None
    p = P(5e3)
    assert p.params.derivative_gain == 0.0 and p.params.proportional_gain == 5e3


def test_smc_law_matches_the_derivation():
    """u = m*(a_d - lambda*edot) + F_s*sign(v)*[|v|>=v1] - (Delta_f + m*eta)*sign(s)."""
    params = smc_params()
    c = SlidingMode(params)
    ref = constant_reference(4, x=0.0, v=0.0, a=0.3)
    c.reset(4, ref)
    x = np.array([1e-4, -1e-4, 1e-4, -2e-5])
    v = np.array([0.01, -0.01, 5e-4, 0.0])       # sliding, sliding, presliding, presliding
    u = c(0, x, v, ref)
    e, edot = x, v
    s = edot + 200.0 * e
    fhat = np.array([1.0, -1.0, 0.0, 0.0])
    delta_f = np.array([0.3, 0.3, 1.5, 1.5])
    expected = MASS * (0.3 - 200.0 * edot) + fhat - (delta_f + MASS * 2.0) * np.sign(s)
    np.testing.assert_allclose(u, expected, rtol=1e-14)
    np.testing.assert_allclose(c.sliding_variable, s, rtol=1e-14)


def test_regime_velocity_option():
    """'measured' decides the regime from the velocity received, 'reference' from xdot_d."""
    ref = constant_reference(1, v=0.02)
    v = np.array([0.0])    # the plant is stuck while the reference moves
    x = np.array([0.0])
    u_meas = SlidingMode(smc_params(regime_velocity="measured"))
    u_ref = SlidingMode(smc_params(regime_velocity="reference"))
    for c in (u_meas, u_ref):
        c.reset(1, ref)
    um, ur = u_meas(0, x, v, ref), u_ref(0, x, v, ref)
    # s = edot = -0.02 < 0 -> +K; measured: presliding (fhat 0, K = 1.5 + m*eta), reference: sliding (fhat +1, K = 0.3 + m*eta)
    base = MASS * (0.0 - 200.0 * -0.02)
    np.testing.assert_allclose(um, base + 0.0 + (1.5 + MASS * 2.0), rtol=1e-14)
    np.testing.assert_allclose(ur, base + 1.0 + (0.3 + MASS * 2.0), rtol=1e-14)


def test_boundary_layer_tends_to_sign():
    ref = constant_reference(5)
    x = np.array([2e-5, -1e-5, 3e-6, -4e-7, 1e-8])
    v = np.zeros(5)
    c_sign = SlidingMode(smc_params())
    c_sign.reset(5, ref)
    u_sign = c_sign(0, x, v, ref)
    s = c_sign.sliding_variable
    K = 1.5 + MASS * 2.0
    diffs = []
    for phi in 10.0 ** -np.arange(1, 9):
        c = SlidingMode(smc_params(boundary_layer=phi))
        c.reset(5, ref)
        u = c(0, x, v, ref)
        # exact form of the difference: u - u_sign = K*(sign(s) - sat(s/Phi))
        np.testing.assert_allclose(u - u_sign, K * (np.sign(s) - np.clip(s / phi, -1, 1)), rtol=1e-12, atol=1e-12)
        diffs.append(np.abs(u - u_sign).max())
        if phi < np.abs(s).min():
            np.testing.assert_array_equal(u, u_sign)
    assert diffs[0] > 1.0                               # a thick layer changes the output
    assert np.all(np.diff(diffs) <= 0) and diffs[-1] == 0.0


# ----------------------------------------------------------------------------- SMC in the loop

def _band_check(result, gain, s0, eta):
    """|s| <= c*K*T/m within |s(0)|/eta + one sample, and after; c = 2 (K + Delta_f <= 2K per sample)."""
    c = 2.0
    band = c * gain * T / MASS
    s = result.sliding_variable
    assert np.all(np.abs(s[:, 0]) > 10 * band)       # the reaching phase is not trivial
    deadline = int(np.ceil((np.abs(s0) / eta + T) / T))
    inside = np.abs(s) <= band
    assert np.all(inside[:, deadline:]), f"left the band {band}: max |s| {np.abs(s[:, deadline:]).max()}"
    first = inside.argmax(axis=1)
    assert np.all(first <= deadline)
    return first, deadline


def test_smc_reaches_and_stays_in_the_band_without_friction_estimate(random_ref):
    """F_s = 0 (no estimate), Delta_f = 1.5 N covers the Stribeck plant (|f| <= 1.4 + 0.4*|v|)."""
    eta = 2.0
    params = smc_params(static_friction=0.0, presliding_uncertainty=1.5, sliding_uncertainty=1.5,
                        presliding_velocity=0.0, reaching_rate=eta)
    plant = Plant(MASS, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)))
    e0 = 1e-3
    r = simulate(plant, SlidingMode(params), random_ref, initial_position=e0)
    assert np.abs(r.friction).max() <= 1.5                              # premise: estimate inside the band
    _band_check(r, 1.5 + MASS * eta, s0=200.0 * e0, eta=eta)
    assert np.abs(r.error[:, 1000:]).max() < 2 * 1.5e-3 * 2 / 200.0  # |e| <= band/lambda after 1 s


def test_smc_with_active_estimate_in_the_sliding_regime():
    """Reference always moving (v >= v1), F_s matches the Coulomb level: the small sliding gain f_p suffices.

    With a wrong sign of f_hat the error (~2 N) would exceed K = f_p + m*eta = 0.6 N and s would not reach.
    """
    n = 1500
    t = np.arange(n) * T
    w = 2 * np.pi * 2.0
    xd = 0.05 * t + 0.01 / w * (1 - np.cos(w * t))
    vd = 0.05 + 0.01 * np.sin(w * t)
    ad = 0.01 * w * np.cos(w * t)
    ref = Reference(t, xd[None], vd[None], ad[None])
    eta = 0.2
    params = smc_params(static_friction=1.02, sliding_uncertainty=0.1, presliding_uncertainty=1.5,
                        presliding_velocity=0.01, reaching_rate=eta)
    plant = Plant(MASS, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    e0 = 1e-4
    r = simulate(plant, SlidingMode(params), ref, initial_position=e0)
    assert r.feedback_velocity.min() >= 0.01                                   # premise: always sliding
    assert np.abs(r.friction[:, 1:] - 1.02).max() <= 0.1                       # premise: inside f_p
    _band_check(r, 0.1 + MASS * eta, s0=200.0 * e0, eta=eta)


# ----------------------------------------------------------------------------- feedforward

def test_hermite_upsampling_passes_through_samples_with_their_slopes():
    t = np.arange(6) * T
    x = np.sin(40 * t)[None]
    v = 40 * np.cos(40 * t)[None]
    fine = hermite_upsample(x, v, T, 10)
    assert fine.shape == (1, 51)
    np.testing.assert_array_equal(fine[:, ::10], x)
    slope = (fine[:, 1] - fine[:, 0]) / (T / 10)
    assert slope[0] == pytest.approx(v[0, 0], rel=2e-2)


def test_inertia_feedforward_is_the_interval_mean_acceleration(random_ref):
    c = PFeedforward(PFeedforwardParams(proportional_gain=0.0, mass=MASS), None)
    c.reset(2, random_ref)
    np.testing.assert_allclose(c.feedforward[:, :-1], MASS * np.diff(random_ref.velocity, axis=1) / T, rtol=1e-12)
    # for the bilinear reference it is the trapezoidal mean of the sampled accelerations
    a = random_ref.acceleration
    np.testing.assert_allclose(c.feedforward[:, :-1], MASS * (a[:, 1:] + a[:, :-1]) / 2,
                               atol=1e-9 * np.abs(a).max())


def _test_gms():
    k = 1e5 * np.linspace(2, 0.2, 8) / np.linspace(2, 0.2, 8).sum()
    return GMS(GMSParams(k=k, alpha=np.full(8, 1 / 8), Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=20.0, sigma2=0.4))


def test_feedforward_is_used_matched_model_tracks_far_better(random_ref):
    """Plant GMS; estimate = the same GMS vs Coulomb+viscous only vs no friction estimate.

    Two runs per case: P (Kd = 0, the paper's P + FF) and PD feedback (Kd = 200 N s/m).
    """
    gms = _test_gms()
    plant = Plant(1.0, gms)
    ref = random_ref.take([0, 0])
    gains = dict(proportional_gain=[2e4, 2e4], derivative_gain=[0.0, 200.0], mass=1.0)
    rms = {}
    for name, estimate in [("matched", gms), ("coulomb", CoulombViscous(CoulombViscousParams(1.0, 0.4))),
                           ("none", None)]:
        r = simulate(plant, PFeedforward(PFeedforwardParams(**gains), estimate), ref)
        rms[name] = rms_error(r.error, T, transient=0.5)
    assert np.all(rms["matched"] < 0.5 * rms["coulomb"])                 # P + FF
    assert rms["matched"][1] < 0.05 * rms["coulomb"][1]                  # PD + FF: nearly exact inverse
    assert np.all(rms["coulomb"] < rms["none"])


# ----------------------------------------------------------------------------- parameters

def test_stored_parameter_sets_load():
    """The tuned sets of chapter 3 load through the registry (the class from each entry's type)."""
    sets = load_parameter_sets(BookConfig.load().results.require("controllers_tuned.json"))
    assert {"P", "PD", "P_feedforward", "SMC", "SMC_boundary_layer"} <= set(sets)
    assert sets["P"].derivative_gain == 0.0
    assert sets["SMC"].boundary_layer is None
    assert sets["SMC_boundary_layer"].boundary_layer > 0


def test_parameter_round_trip_with_arrays():
    p = SlidingModeParams.from_dict(smc_params(bandwidth=[100.0, 200.0]).to_dict())
    np.testing.assert_array_equal(p.bandwidth, [100.0, 200.0])
    assert SlidingMode(p).n_param_rows == 2


@pytest.mark.parametrize("field, value", [("proportional_gain", -1.0), ("derivative_gain", -0.1),
                                          ("proportional_gain", np.nan), ("derivative_gain", [1.0, -1.0])])
def test_pd_validation(field, value):
    kw = dict(proportional_gain=1.0, derivative_gain=0.0)
    kw[field] = value
    with pytest.raises(ValueError, match=field):
        PDParams(**kw)


@pytest.mark.parametrize("field, value", [("boundary_layer", 0.0), ("boundary_layer", -1e-3),
                                          ("presliding_velocity", -1e-3), ("bandwidth", -1.0), ("bandwidth", 0.0),
                                          ("reaching_rate", np.nan), ("static_friction", -1.0),
                                          ("presliding_uncertainty", -0.5), ("sliding_uncertainty", np.inf),
                                          ("mass", 0.0), ("regime_velocity", "estimated")])
def test_smc_validation(field, value):
    with pytest.raises(ValueError, match=field):
        smc_params(**{field: value})


def test_v1_error_names_the_paper_symbol():
    with pytest.raises(ValueError, match=r"presliding_velocity \(v1\)"):
        smc_params(presliding_velocity=-1.0)


def test_feedforward_validation():
    with pytest.raises(ValueError, match="mass"):
        PFeedforwardParams(proportional_gain=1.0, mass=0.0)
    with pytest.raises(ValueError, match="friction_substeps"):
        PFeedforwardParams(proportional_gain=1.0, friction_substeps=0, mass=1.0)
    with pytest.raises(ValueError, match="friction_estimate"):
        PFeedforward(PFeedforwardParams(proportional_gain=1.0, mass=1.0), friction_estimate="GMS")


def test_per_run_arrays_must_agree_with_each_other_and_the_batch():
    with pytest.raises(ValueError, match="different lengths"):
        PDParams(proportional_gain=[1.0, 2.0], derivative_gain=[1.0, 2.0, 3.0])
    c = PD(PDParams(proportional_gain=[1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match="batch"):
        c.reset(2, constant_reference(2))
    c.reset(3, constant_reference(3))
    with pytest.raises(ValueError, match="shape"):
        c(0, np.zeros(2), np.zeros(2), constant_reference(3))


def test_feedforward_with_the_plants_own_asperity_model_beats_a_gms_estimate(random_ref):
    """The issue's check on the book's plant: the plant's own model as estimate (no mismatch) vs a GMS.

    The GMS is the one identified from the plant (the stored product of the pipeline step
    ``gms_identified``). PD feedback (Kd = 200) so the feedback loop is stable. Measured ratio ~0.10.
    """
    from frictionlib.book.config import BookConfig
    from frictionlib.friction.asperity import AsperityModel

    config = BookConfig.load()
    plant = Plant(1.0, AsperityModel(config.plant))
    ref = random_ref.take(0)
    gains = PFeedforwardParams(proportional_gain=2e4, derivative_gain=200.0, mass=1.0)
    estimate = GMS(config.results.identified_gms())
    own = simulate(plant, PFeedforward(gains, AsperityModel(config.plant)), ref)
    other = simulate(plant, PFeedforward(gains, estimate), ref)
    rms_own = rms_error(own.error, T, transient=0.5)
    rms_other = rms_error(other.error, T, transient=0.5)
    assert rms_own[0] < 0.2 * rms_other[0]


# ----------------------------------------------------------------------------- registry, bad input

def test_a_new_controller_is_one_class_and_one_registration(tmp_path):
    from dataclasses import dataclass

    from frictionlib.controllers import Controller, build_controller, register
    from frictionlib.controllers.base import _REGISTRY
    from frictionlib.params import ParameterSet

    @dataclass(frozen=True, eq=False)
    class ConstantParams(ParameterSet):
        force: float

    @register("Constant", ConstantParams)
    class Constant(Controller):
        def _control(self, k, x, v, reference):
            return np.full(x.shape, self.params.force)

    try:
        (tmp_path / "mine.json").write_text(json.dumps({"c": {"type": "Constant", "force": 0.5}}))
        params = load_parameter_sets(tmp_path / "mine.json")["c"]
        controller = build_controller(params)
        assert isinstance(controller, Constant) and controller.law_table() is None    # Python loop only
        ref = constant_reference(2)
        controller.reset(2, ref)
        np.testing.assert_array_equal(controller(0, np.zeros(2), np.zeros(2), ref), 0.5)
    finally:
        _REGISTRY.pop("Constant")
    assert isinstance(build_controller(PDParams(1.0)), PD)
    assert isinstance(build_controller(PFeedforwardParams(1.0, mass=1.0), friction_estimate=None), PFeedforward)
    with pytest.raises(TypeError, match="params"):
        build_controller({"proportional_gain": 1.0})


def test_load_parameter_sets_names_the_file_and_the_type(tmp_path):
    (tmp_path / "broken.json").write_text('{"P": {"type": "PD", ')
    with pytest.raises(ValueError, match="broken.json"):
        load_parameter_sets(tmp_path / "broken.json")
    (tmp_path / "odd.json").write_text(json.dumps({"X": {"type": "Fuzzy"}}))
    with pytest.raises(ValueError, match="type"):
        load_parameter_sets(tmp_path / "odd.json")


def test_step_index_and_state_are_checked():
    ref = constant_reference(2, n=5)
    c = PD(PDParams(1e3, 10.0))
    c.reset(2, ref)
    for k in (-1, 5, 17):
        with pytest.raises(ValueError, match="k"):
            c(k, np.zeros(2), np.zeros(2), ref)
    with pytest.raises(TypeError, match="k"):
        c(1.5, np.zeros(2), np.zeros(2), ref)
    with pytest.raises(ValueError, match="position"):
        c(0, np.array([0.0, np.nan]), np.zeros(2), ref)
    with pytest.raises(ValueError, match="velocity"):
        c(0, np.zeros(2), np.array([np.inf, 0.0]), ref)
    with pytest.raises(TypeError, match="position"):
        c(0, ["a", "b"], np.zeros(2), ref)


def test_wrong_parts_in_the_loop_name_the_parameter(random_ref):
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(1.0, 0.4)))
    with pytest.raises(TypeError, match="estimator"):
        simulate(plant, PD(PDParams(1e3)), random_ref, estimator="kalman")
    with pytest.raises(ValueError, match="controller"):
        simulate(plant, "PD", random_ref)
    with pytest.raises(TypeError, match="record"):
        simulate(plant, PD(PDParams(1e3)), random_ref, record=3)


def test_plant_step_beyond_the_stability_limit_is_refused(random_ref):
    """h*sqrt(k/m) < 2 with the friction's presliding stiffness (GMS: sum k_i = 1e5 N/m)."""
    from frictionlib.plant import simulate_open_loop, simulate_spring_drive

    gms = _test_gms()
    assert gms.presliding_stiffness() == pytest.approx([1e5])
    with pytest.raises(ValueError, match="stability limit"):
        simulate(Plant(1e-6, gms), PD(PDParams(1e3)), random_ref)          # h*sqrt(k/m) = 32
    with pytest.raises(ValueError, match="stability limit"):
        simulate_open_loop(gms, np.zeros(10), 1e-6, 1e-4)
    with pytest.raises(ValueError, match="stability limit"):
        simulate_spring_drive(CoulombViscous(CoulombViscousParams(1.0)), [1e-3], 1e9, 0.01, mass=1.0, h=1e-4)
    from frictionlib.friction.asperity import AsperityModel

    assert AsperityModel(BookConfig.load().plant).presliding_stiffness()[0] == pytest.approx(1e5, rel=0.2)


def test_hermite_upsample_is_the_cubic_hermite_basis():
    """scipy's CubicHermiteSpline equals the Hermite basis written out (to rounding)."""
    rng = np.random.default_rng(4)
    x, v = rng.standard_normal((2, 3, 40))
    fine = hermite_upsample(x, v, T, 7)
    tau = np.arange(7) / 7
    h00, h10 = 2 * tau ** 3 - 3 * tau ** 2 + 1, tau ** 3 - 2 * tau ** 2 + tau
    h01, h11 = -2 * tau ** 3 + 3 * tau ** 2, tau ** 3 - tau ** 2
    basis = (h00 * x[:, :-1, None] + h10 * T * v[:, :-1, None] + h01 * x[:, 1:, None] + h11 * T * v[:, 1:, None])
    expected = np.concatenate([basis.reshape(3, -1), x[:, -1:]], axis=1)
    np.testing.assert_allclose(fine, expected, rtol=0, atol=1e-14 * np.abs(expected).max())
