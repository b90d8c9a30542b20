"""Core contracts: validation, parameter files, display rounding, the stepping interface, the plant integrator."""
import json

import numpy as np
import pytest

from frictionlib.book import display
from frictionlib import validation
from frictionlib.friction import CoulombViscous, CoulombViscousParams, StaticStribeck, StribeckParams
from frictionlib.plant import advance, simulate_open_loop
from frictionlib.params import read_json, write_json


def test_validation_names_the_parameter():
    with pytest.raises(ValueError, match="stiffness"):
        validation.positive("stiffness", -1.0)
    with pytest.raises(ValueError, match="Vs"):
        validation.positive("Vs", float("nan"))
    with pytest.raises(ValueError, match="weights"):
        validation.positive_array("weights", [0.5, np.inf])
    with pytest.raises(ValueError, match="inconsistent shapes"):
        validation.same_length(k=np.ones(3), alpha=np.ones(4))
    with pytest.raises(ValueError, match="n_elements"):
        validation.positive_int("n_elements", 2.5)


def test_parameter_set_round_trip(tmp_path):
    p = StribeckParams(Fc=1.0, Fs=1.5, Vs=1e-3, delta=2.0, sigma2=0.4)
    path = write_json(tmp_path / "s.json", {"description": "test", **p.to_dict()})
    assert json.loads(path.read_text())["description"] == "test"
    assert StribeckParams.from_dict(read_json(path)) == p
    with pytest.raises(ValueError, match="unknown parameter"):
        StribeckParams.from_dict({"Fc": 1, "Fs": 1, "Vs": 1, "bogus": 3})
    with pytest.raises(ValueError, match="Vs"):
        StribeckParams(Fc=1.0, Fs=1.5, Vs=0.0)
    with pytest.raises(ValueError, match="Fc"):
        CoulombViscousParams(Fc=float("nan"))


def test_round_sig_and_fingerprint_are_stable_to_rounding_noise():
    assert display.round_sig(123456.0) == 123500.0
    assert display.round_sig(-0.000123456) == -0.0001235
    assert display.round_sig(0.0) == 0.0
    a = np.linspace(-1, 2, 1001)
    assert display.fingerprint(a) == display.fingerprint(a * (1 + 1e-13))
    assert display.fingerprint(a) != display.fingerprint(a * 1.001)
    assert display.fingerprint([]) == "n=0"


def test_step_interface_checks_shapes_and_values():
    model = StaticStribeck(StribeckParams(Fc=1.0, Fs=1.5, Vs=1e-3, sigma2=0.4))
    state = model.initial_state(3)
    f = model.step(state, np.zeros(3), np.array([-1e-2, 0.0, 1e-2]), 1e-4)
    np.testing.assert_allclose(f, model.params.curve([-1e-2, 0.0, 1e-2]))
    with pytest.raises(ValueError, match="disagree"):
        model.step(state, np.zeros(2), np.zeros(2), 1e-4)
    with pytest.raises(ValueError, match="v must be finite"):
        model.step(state, np.zeros(3), np.array([0.0, np.nan, 0.0]), 1e-4)
    with pytest.raises(ValueError, match="h must be > 0"):
        model.step(state, np.zeros(3), np.zeros(3), 0.0)


def test_drive_gives_the_static_curve_at_the_backward_difference_speed():
    p = StribeckParams(Fc=1.0, Fs=1.5, Vs=1e-3, delta=2.0, sigma2=0.4)
    h = 1e-4
    t = np.arange(2000) * h
    x = 1e-3 * np.sin(2 * np.pi * 3 * t)
    f = StaticStribeck(p).drive(x, h)
    v = np.diff(x) / h
    np.testing.assert_allclose(f[1:], p.curve(v), rtol=1e-12, atol=1e-12)


def test_integrator_is_semi_implicit_euler_for_a_constant_force():
    """With no friction, v_n = n*h*a and x_n = h^2*a*n(n+1)/2 exactly (semi-implicit Euler)."""
    model = CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0))
    h, n, mass, force = 1e-3, 500, 2.0, 3.0
    out = simulate_open_loop(model, np.full(n, force), mass, h)
    k = np.arange(1, n + 1)
    a = force / mass
    np.testing.assert_allclose(out["v"], k * h * a, rtol=1e-12)
    np.testing.assert_allclose(out["x"], h * h * a * k * (k + 1) / 2, rtol=1e-12)


def test_integrator_viscous_case_matches_its_discrete_map_and_batches():
    """Linear viscous friction: the integrator equals the 2x2 discrete map it implements, run by run."""
    sig = np.array([0.5, 2.0])
    model = CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=1.0))
    h, n_sub, mass = 1e-3, 7, np.array([1.0, 3.0])
    u = np.array([1.0, -2.0])
    x = np.zeros(2); v = np.zeros(2); f = np.zeros(2)
    state = model.initial_state(2)
    advance(model, state, x, v, f, u, mass, h, n_sub)
    # reference: iterate the map v' = v + h(u - c v)/m, x' = x + h v' with the force lagged one step
    for b in range(2):
        xr = vr = fr = 0.0
        for _ in range(n_sub):
            vr = vr + h * (u[b] - fr) / mass[b]
            xr = xr + h * vr
            fr = 1.0 * vr
        assert x[b] == pytest.approx(xr, rel=1e-13)
        assert v[b] == pytest.approx(vr, rel=1e-13)
    with pytest.raises(ValueError, match="mass"):
        simulate_open_loop(model, np.ones(5), -1.0, h)
    del sig
