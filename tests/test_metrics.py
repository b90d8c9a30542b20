"""Metrics: known values on analytic signals, transient window, batching, summary, validation."""
import numpy as np
import pandas as pd
import pytest

from frictionlib.controllers import PD, PDParams
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.metrics import (control_effort, high_frequency_power, max_error, rms_error, summary,
                                 total_variation_rate)
from frictionlib.references import sinusoid
from frictionlib.simulate import Plant, simulate

T = 1e-3
t = np.arange(4001) * T          # 4 s


def sine(amplitude, frequency):
    return np.asarray(amplitude, dtype=float).reshape(-1, 1) * np.sin(2 * np.pi * np.asarray(frequency).reshape(-1, 1) * t)


def test_rms_and_max_of_sines_batched():
    A = np.array([1e-3, 2e-3, 5e-5])
    e = sine(A, [1.0, 5.0, 10.0])
    np.testing.assert_allclose(rms_error(e, T), A / np.sqrt(2), rtol=1e-3)
    np.testing.assert_allclose(max_error(e, T), A, rtol=1e-4)
    assert rms_error(e, T).shape == (3,)
    assert np.ndim(rms_error(e[0], T)) == 0


def test_transient_window_is_left_out():
    e = sine(1e-3, 2.0)
    e[:, 100] = 1.0                                 # a spike at t = 0.1 s
    assert max_error(e, T, transient=0.0) == pytest.approx(1.0)
    assert max_error(e, T, transient=0.101)[0] == pytest.approx(1e-3, rel=1e-4)
    assert max_error(e, T, transient=0.1)[0] == pytest.approx(1.0)   # the sample at t = transient counts


def test_control_effort_is_rms():
    u = sine([2.0, 0.5], [3.0, 7.0]) + np.array([[1.0], [0.0]])
    np.testing.assert_allclose(control_effort(u, T), np.sqrt([1.0 + 2.0, 0.125]), rtol=1e-3)


def test_total_variation_rate():
    A, f = 0.7, 5.0
    np.testing.assert_allclose(total_variation_rate(sine(A, f), T), 4 * A * f, rtol=1e-3)
    switching = 1.5 * np.where(np.arange(1001) % 2 == 0, 1.0, -1.0)     # flips every sample
    assert total_variation_rate(switching, T) == pytest.approx(2 * 1.5 / T)


def test_high_frequency_power_separates_bands():
    u = sine([1.0, 1.0, 0.0], [100.0, 10.0, 1.0]) + sine([0.0, 0.0, 0.3], 200.0)
    p = high_frequency_power(u, T, frequency=50.0)
    assert p[0] == pytest.approx(0.5, rel=1e-2)        # A^2/2 above 50 Hz
    assert p[1] < 1e-6                                 # 10 Hz is below
    assert p[2] == pytest.approx(0.045, rel=1e-2)


def test_summary_one_row_per_run():
    ref = sinusoid([1e-3, 2e-3], 1.0, duration=2.0, ramp_duration=0.5, period=1e-3)
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    r = simulate(plant, PD(PDParams([1e4, 2e4], 150.0)), ref)
    df = summary(r, transient=0.5)
    assert isinstance(df, pd.DataFrame) and len(df) == 2 and df.index.name == "run"
    np.testing.assert_array_equal(df["rms_error_m"], rms_error(r.error, T, 0.5))
    np.testing.assert_array_equal(df["max_error_m"], max_error(r.error, T, 0.5))
    np.testing.assert_array_equal(df["control_rms_N"], control_effort(r.control, T, 0.5))
    np.testing.assert_array_equal(df["control_tv_N_per_s"], total_variation_rate(r.control, T, 0.5))
    np.testing.assert_array_equal(df["control_hf_power_N2"], high_frequency_power(r.control, T, 50.0, 0.5))


def test_validation_names_the_parameter():
    e = sine(1e-3, 1.0)
    bad = e.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="error"):
        rms_error(bad, T)
    with pytest.raises(ValueError, match="transient"):
        rms_error(e, T, transient=4.0)
    with pytest.raises(ValueError, match="transient"):
        max_error(e, T, transient=-1.0)
    with pytest.raises(ValueError, match="period"):
        control_effort(e, 0.0)
    with pytest.raises(ValueError, match="frequency"):
        high_frequency_power(e, T, frequency=600.0)
    with pytest.raises(ValueError, match="segment_length"):
        high_frequency_power(e, T, segment_length=0)
    with pytest.raises(ValueError, match="control"):
        total_variation_rate(np.zeros((2, 3, 4)), T)
