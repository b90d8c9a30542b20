"""The plant step's exact linear map against python-control's ZOH model; the loop analysis against independent results."""
import numpy as np
import pytest
import scipy.signal

from frictionlib import stability as st
from frictionlib.controllers import PD, PDParams
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.plant import period_map, step_map
from frictionlib.references import sinusoid
from frictionlib.simulate import Plant, simulate

T = 1e-3
LOOP = dict(mass=1.0, viscous=0.4, period=T, substeps=10)


def test_sub_stepped_map_tends_to_python_controls_zoh_model_at_the_integrators_order():
    """The map is the sub-stepped semi-implicit integrator's, not the exact ZOH: they differ by O(h).

    Under a held force the integrator moves the mass by T^2/(2m)*(1 + 1/N) per period (velocity first, then
    position), 10 % more than the ZOH's T^2/(2m) at N = 10 sub-steps, 1 % at N = 100; the velocity gain and the
    closed-loop poles differ far less (2e-5 and 0.3 % of the spectral radius at N = 10).
    """
    zoh = st.zoh_model(1.0, 0.4, T)
    for substeps, x_excess in ((10, 0.1), (100, 0.01)):
        plant = st.sampled_plant(**{**LOOP, "substeps": substeps})
        relative = plant.B[:2, 0] / zoh.B[:, 0] - 1.0
        assert relative[0] == pytest.approx(x_excess, rel=1e-3)
        assert abs(relative[1]) < 3e-4 / substeps
        np.testing.assert_allclose(plant.A[:2, :2], zoh.A, rtol=0, atol=2 * 0.4 * T / substeps + 1e-15)
        for kp, kd in ((4e4, 400.0), (2e5, 1000.0)):
            closed_zoh = np.abs(np.linalg.eigvals(zoh.A - zoh.B @ np.array([[kp, kd]]))).max()
            radius = st.spectral_radius(kp, kd, **{**LOOP, "substeps": substeps})
            assert radius == pytest.approx(closed_zoh, rel=0.05 / substeps)
    # without friction the map is exact in closed form: x gains T*v + T^2 w/(2m) (1 + 1/N), v gains T w/m
    A, B = period_map(2.0, 0.0, T, 8)
    np.testing.assert_allclose(B[:2], [T ** 2 / 4.0 * (1 + 1 / 8), T / 2.0], rtol=1e-13)
    np.testing.assert_allclose(A[:2, :2], [[1.0, T], [0.0, 1.0]], rtol=1e-13)


def test_period_map_reproduces_the_simulated_viscous_plant():
    """The map iterated under u = -Kp x - Kd v equals simulate() (it is built from the plant's own step)."""
    viscous, mass, kp, kd = 0.4, 1.0, 3e4, 150.0
    plant = Plant(mass, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=viscous)))
    ref = sinusoid(0.0, 1.0, duration=0.3, period=1e-3)
    r = simulate(plant, PD(PDParams(kp, kd)), ref, initial_position=1e-4)
    A, B = period_map(mass, viscous, T, 10)
    state, xs = np.array([1e-4, 0.0, 0.0]), []
    for _ in range(ref.n_samples):
        xs.append(state[0])
        state = A @ state + B * (-kp * state[0] - kd * state[1])
    np.testing.assert_allclose(r.position[0], xs, rtol=0, atol=1e-9 * 1e-4)
    A1, _ = step_map(mass, viscous, T / 10)
    np.testing.assert_allclose(np.linalg.matrix_power(A1, 10), A, rtol=1e-13, atol=1e-18)


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
def test_radius_peak_margins_against_scipy_and_python_control():
    A, B = period_map(**LOOP)
    w = np.geomspace(1e-3 / T, np.pi / T, 4000)
    for kp, kd in [(4e4, 400.0), (5e5, 800.0), (2e5, 1000.0)]:
        C = np.array([[kp, kd, 0.0]])
        _, L = scipy.signal.dfreqresp(scipy.signal.StateSpace(A, B[:, None], C, 0.0, dt=T), w=w * T)
        assert st.sensitivity_peak(kp, kd, **LOOP) == pytest.approx(np.abs(1 / (1 + L.ravel())).max(), rel=1e-9)
        poles = np.linalg.eigvals(A - B[:, None] @ C)
        assert st.spectral_radius(kp, kd, **LOOP) == pytest.approx(np.abs(poles).max(), rel=1e-12)
        np.testing.assert_allclose(np.sort_complex(st.closed_loop_poles(kp, kd, **LOOP)), np.sort_complex(poles),
                                   rtol=1e-9)
        m = st.margins(kp, kd, **LOOP)
        # python-control's stability margin is 1/M_s (its own search vs our grid)
        assert m["stability_margin"] == pytest.approx(1 / st.sensitivity_peak(kp, kd, **LOOP), rel=1e-6)
        assert 0 < m["phase_margin_deg"] < 90
    ok = st.linear_margin_ok([4e4, 2e5], [400.0, 1000.0], 2.0, **LOOP)
    np.testing.assert_array_equal(ok, [True, False])          # M_s 1.25 and 2.02


def test_loop_arguments_are_checked():
    with pytest.raises(ValueError, match="mass"):
        st.spectral_radius(1e4, 100.0, **{**LOOP, "mass": 0.0})
    with pytest.raises(ValueError, match="viscous"):
        st.sampled_plant(**{**LOOP, "viscous": -1.0})
    with pytest.raises(ValueError, match="substeps"):
        st.sampled_plant(**{**LOOP, "substeps": 0})
