"""References: filter, scaling, derivative consistency, start at rest, batching, validation."""
import numpy as np
import pytest
import scipy.signal

from frictionlib.references import (FilteredRandomParams, Reference, butterworth_derivative_sos,
                                    filtered_random, sinusoid)
from frictionlib.book.config import BookConfig

T = 1e-3


@pytest.fixture(scope="module")
def params():
    return BookConfig.load().reference


@pytest.fixture(scope="module")
def ref(params):
    return filtered_random(params, seeds=[1, 2, 3], duration=10.0, period=T)


def test_stored_parameters_are_the_papers_filter(params):
    assert params.order == 4 and params.cutoff_frequency == 2.0
    assert len(params.seeds) >= 5 and len(set(params.seeds)) == len(params.seeds)
    assert 0 <= params.transient < params.duration


def test_shapes_and_time_axis(ref):
    assert ref.batch == 3 and ref.position.shape == (3, 10001)
    assert ref.period == pytest.approx(T, rel=1e-12)
    np.testing.assert_allclose(ref.t, np.arange(10001) * T)


def test_rms_amplitude_is_exact_per_run(params, ref):
    rms = np.sqrt(np.mean(ref.position ** 2, axis=1))
    np.testing.assert_allclose(rms, params.rms_amplitude, rtol=1e-12)


def test_starts_at_rest(ref):
    for a in (ref.position, ref.velocity, ref.acceleration):
        assert np.all(a[:, 0] == 0.0)
    # and gently: over the first 10 ms the acceleration stays far below its RMS
    a_rms = np.sqrt(np.mean(ref.acceleration ** 2, axis=1))
    assert np.all(np.abs(ref.acceleration[:, :10]).max(axis=1) < 1e-3 * a_rms)


def test_derivatives_satisfy_the_trapezoidal_rule_exactly(ref):
    """The bilinear derivative filters make x, v, a a trapezoidal-integration triple (to rounding)."""
    x, v, a = ref.position, ref.velocity, ref.acceleration
    dx = x[:, 1:] - x[:, :-1]
    dv = v[:, 1:] - v[:, :-1]
    assert np.abs((v[:, 1:] + v[:, :-1]) * T / 2 - dx).max() <= 1e-9 * np.abs(x).max()
    assert np.abs((a[:, 1:] + a[:, :-1]) * T / 2 - dv).max() <= 1e-9 * np.abs(v).max()


def test_central_differences_match_the_derivatives(ref):
    """Tolerance: the central difference errs by ~(omega*T)^2/6 relative; 2 Hz content at 1 kHz gives ~1e-4."""
    x, v, a = ref.position, ref.velocity, ref.acceleration
    cd_v = (x[:, 2:] - x[:, :-2]) / (2 * T)
    cd_a = (v[:, 2:] - v[:, :-2]) / (2 * T)
    rel_v = np.sqrt(np.mean((cd_v - v[:, 1:-1]) ** 2)) / np.sqrt(np.mean(v ** 2))
    rel_a = np.sqrt(np.mean((cd_a - a[:, 1:-1]) ** 2)) / np.sqrt(np.mean(a ** 2))
    assert rel_v < 2e-4
    assert rel_a < 2e-3


def test_derivative_filters_are_s_times_h_on_the_bilinear_frequency_axis():
    """sH evaluated on the unit circle equals (2/T) tan(wT/2) j * H (the warped s of the bilinear map)."""
    sos_x, sos_v, sos_a = butterworth_derivative_sos(4, 2.0, T)
    f = np.array([0.5, 2.0, 10.0, 100.0])
    _, hx = scipy.signal.sosfreqz(sos_x, worN=f, fs=1 / T)
    _, hv = scipy.signal.sosfreqz(sos_v, worN=f, fs=1 / T)
    _, ha = scipy.signal.sosfreqz(sos_a, worN=f, fs=1 / T)
    s = 1j * (2 / T) * np.tan(np.pi * f * T)
    np.testing.assert_allclose(hv, s * hx, rtol=1e-8)
    np.testing.assert_allclose(ha, s ** 2 * hx, rtol=1e-8)
    assert abs(hx[1]) == pytest.approx(1 / np.sqrt(2), rel=1e-9)  # -3 dB at the cutoff


def test_power_sits_below_the_cutoff(ref):
    f, psd = scipy.signal.welch(ref.position, fs=1 / T, nperseg=4096, axis=-1)
    total = psd.sum(axis=-1)
    assert np.all(psd[:, f > 4.0].sum(axis=-1) < 0.01 * total)   # |H(2 fc)|^2 = 1/257
    assert np.all(psd[:, f < 2.0].sum(axis=-1) > 0.6 * total)


def test_seeds_batch_equals_single_calls_and_seeds_differ(params):
    batch = filtered_random(params, seeds=[4, 5], duration=2.0, period=1e-3)
    alone = filtered_random(params, seeds=[5], duration=2.0, period=1e-3)
    np.testing.assert_array_equal(batch.position[1], alone.position[0])
    np.testing.assert_array_equal(batch.acceleration[1], alone.acceleration[0])
    assert np.abs(batch.position[0] - batch.position[1]).max() > 0.1 * params.rms_amplitude


def test_sinusoid_batch_derivatives_and_ramp():
    A = np.array([1e-3, 2e-3, 5e-4])
    f = np.array([1.0, 2.0, 5.0])
    r = sinusoid(A, f, duration=3.0, period=T, ramp_duration=1.0)
    assert r.batch == 3
    for a in (r.position, r.velocity, r.acceleration):
        np.testing.assert_array_equal(a[:, 0], 0.0)
    after = r.t >= 1.0
    np.testing.assert_allclose(r.position[:, after], A[:, None] * np.sin(2 * np.pi * f[:, None] * r.t[after]),
                               rtol=0, atol=1e-15)
    cd_v = (r.position[:, 2:] - r.position[:, :-2]) / (2 * T)
    cd_a = (r.velocity[:, 2:] - r.velocity[:, :-2]) / (2 * T)
    vmax = np.abs(r.velocity).max(axis=1, keepdims=True)
    amax = np.abs(r.acceleration).max(axis=1, keepdims=True)
    assert np.all(np.abs(cd_v - r.velocity[:, 1:-1]) <= 1e-3 * vmax)
    assert np.all(np.abs(cd_a - r.acceleration[:, 1:-1]) <= 1e-3 * amax)
    # scalar amplitude broadcasts against an array of frequencies
    assert sinusoid(1e-3, [1.0, 2.0], duration=1.0, period=1e-3).batch == 2


def test_pure_sinusoid_without_ramp():
    r = sinusoid(1e-3, 2.0, duration=1.0, period=T)
    assert r.velocity[0, 0] == pytest.approx(2 * np.pi * 2.0 * 1e-3)


def test_take_and_broadcast(ref):
    one = ref.take(1)
    assert one.batch == 1
    np.testing.assert_array_equal(one.broadcast(4).velocity[3], ref.velocity[1])
    with pytest.raises(ValueError, match="broadcast"):
        ref.broadcast(5)


@pytest.mark.parametrize("field, value", [("cutoff_frequency", 0.0), ("cutoff_frequency", np.nan),
                                          ("order", 2.5), ("rms_amplitude", -1e-3), ("duration", 0.0),
                                          ("transient", -1.0), ("ramp_duration", -0.1), ("seeds", [1, -2]),
                                          ("seeds", [])])
def test_parameter_validation_names_the_parameter(field, value):
    with pytest.raises(ValueError, match=field):
        FilteredRandomParams(**{field: value})


def test_transient_must_be_shorter_than_duration():
    with pytest.raises(ValueError, match="transient"):
        FilteredRandomParams(duration=1.0, transient=1.0)


def test_constructor_validation():
    p = FilteredRandomParams(cutoff_frequency=600.0)
    with pytest.raises(ValueError, match="cutoff_frequency"):
        filtered_random(p, period=T)
    with pytest.raises(ValueError, match="period"):
        filtered_random(FilteredRandomParams(), period=0.0)
    with pytest.raises(ValueError, match="amplitude"):
        sinusoid(-1e-3, 1.0, duration=1.0, period=1e-3)
    with pytest.raises(ValueError, match="frequency"):
        sinusoid(1e-3, [1.0, np.nan], duration=1.0, period=1e-3)
    with pytest.raises(ValueError, match="broadcast"):
        sinusoid([1e-3, 2e-3], [1.0, 2.0, 3.0], duration=1.0, period=1e-3)
    with pytest.raises(ValueError, match="uniformly"):
        Reference(np.array([0.0, 1.0, 3.0]), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="velocity"):
        Reference(np.arange(3.0), np.zeros((1, 3)), np.zeros((2, 3)), np.zeros((1, 3)))
