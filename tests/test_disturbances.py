"""Input disturbances, quantisation and position noise: statistics, spectra, seeds, parameter checks."""
import numpy as np
import pytest
import scipy.signal

from frictionlib import disturbances as dist
from frictionlib.disturbances import NoiseParams
from frictionlib.book.config import BookConfig

T = 1e-3                  # control period [s]
NOISE = BookConfig.load().noise
SEEDS = NOISE.disturbance_seeds[:4]


def _power_above(x, cutoff):
    """Fraction of the Welch power spectrum of each row above ``cutoff`` Hz."""
    f, psd = scipy.signal.welch(x, fs=1.0 / T, nperseg=4096, axis=-1)
    return psd[..., f > cutoff].sum(axis=-1) / psd.sum(axis=-1)


def test_white_disturbance_has_the_requested_std_and_is_white():
    n = 50_000
    d = dist.gaussian_input_disturbance(0.05, n, T, SEEDS)
    assert d.shape == (len(SEEDS), n)
    # sample std: relative sampling error ~ 1/sqrt(2n) = 0.3 %
    np.testing.assert_allclose(d.std(axis=1), 0.05, rtol=0.015)
    assert abs(d.mean()) < 4 * 0.05 / np.sqrt(d.size)
    # whiteness: autocorrelations at lags 1..20 inside the 4-sigma band of white noise
    z = d - d.mean(axis=1, keepdims=True)
    for lag in range(1, 21):
        rho = np.mean(z[:, lag:] * z[:, :-lag], axis=1) / z.var(axis=1)
        assert np.all(np.abs(rho) < 4 / np.sqrt(n)), (lag, rho)
    # a flat spectrum: power above f is the fraction (f_nyq - f)/f_nyq of the total
    np.testing.assert_allclose(_power_above(d, 100.0), 0.8, atol=0.02)


@pytest.mark.parametrize("bandwidth", [5.0, 50.0])
def test_filtered_disturbance_std_and_bandwidth(bandwidth):
    n = 100_000
    d = dist.gaussian_input_disturbance(0.2, n, T, SEEDS, bandwidth=bandwidth)
    # correlated samples: about n * 2*bandwidth*T independent ones per run, pooled over 4 runs
    pooled_rel_err = 1 / np.sqrt(2 * len(SEEDS) * n * 2 * bandwidth * T)
    assert abs(d.std() / 0.2 - 1) < 5 * pooled_rel_err
    # 4th-order Butterworth: |H|^2 = 1/(1 + (f/fc)^8), so little power is left above 2*fc
    assert np.all(_power_above(d, 2 * bandwidth) < 0.01)
    white = dist.gaussian_input_disturbance(0.2, n, T, SEEDS)
    assert np.all(_power_above(white, 2 * bandwidth) > 0.5)
    # samples one cutoff period apart are still strongly correlated (the white ones are not)
    lag = int(round(0.1 / (bandwidth * T)))
    z = d - d.mean(axis=1, keepdims=True)
    rho = np.mean(z[:, lag:] * z[:, :-lag]) / z.var()
    assert rho > 0.5


def test_filtered_disturbance_starts_stationary():
    # the filter's start-up transient is discarded: the first samples have the full std
    d = dist.gaussian_input_disturbance(1.0, 200, T, list(range(400)), bandwidth=10.0)
    np.testing.assert_allclose(d[:, :20].std(), 1.0, rtol=0.1)


def test_noise_power_gain_matches_the_frequency_response():
    sos = dist.butterworth_lowpass(10.0, T, order=4)
    gain = dist.noise_power_gain(sos, dist._settling_samples(10.0, T))
    # an independent evaluation: integral of |H|^2 over the normalised frequency
    w, h = scipy.signal.sosfreqz(sos, worN=2 ** 20)
    integral = np.trapezoid(np.abs(h) ** 2, w) / np.pi
    np.testing.assert_allclose(gain, integral, rtol=1e-6)
    # and the settling length captures all of the impulse response's energy
    assert dist.noise_power_gain(sos, 10 * dist._settling_samples(10.0, T)) == pytest.approx(gain, rel=1e-12)


def test_disturbance_reproducible_from_seeds_and_independent_of_batch():
    a = dist.gaussian_input_disturbance(0.1, 500, T, SEEDS, bandwidth=20.0)
    b = dist.gaussian_input_disturbance(0.1, 500, T, SEEDS, bandwidth=20.0)
    np.testing.assert_array_equal(a, b)
    alone = dist.gaussian_input_disturbance(0.1, 500, T, [SEEDS[2]], bandwidth=20.0)
    np.testing.assert_array_equal(alone[0], a[2])
    assert not np.allclose(a[0], a[1])
    # one std per run sweeps the level in one call; the realisation is the same up to scale
    levels = np.array([0.0, 0.1, 0.2, 0.4])
    swept = dist.gaussian_input_disturbance(levels, 500, T, SEEDS, bandwidth=20.0)
    np.testing.assert_allclose(swept[2], 2 * a[2])
    assert np.all(swept[0] == 0)


@pytest.mark.parametrize("kwargs, name", [
    (dict(std=-0.1), "std"),
    (dict(std=np.nan), "std"),
    (dict(std=[0.1, 0.2]), "std"),
    (dict(n=0), "n"),
    (dict(period=0.0), "period"),
    (dict(seeds=[]), "seeds"),
    (dict(seeds=[1, 1]), "seeds"),
    (dict(seeds=[-3]), "seeds"),
    (dict(seeds=5), "seeds"),
    (dict(bandwidth=0.0), "bandwidth"),
    (dict(bandwidth=500.0), "bandwidth"),
    (dict(bandwidth=np.nan), "bandwidth"),
])
def test_disturbance_bad_parameters_raise(kwargs, name):
    args = dict(std=0.1, n=100, period=T, seeds=[1, 2, 3])
    args.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=name):
        dist.gaussian_input_disturbance(**args)


def test_quantize_error_bounds_and_variance():
    res = NOISE.encoder_resolution
    x = np.linspace(-1e-3, 1e-3, 200_001) + 0.3 * res
    q = dist.quantize(x, res)
    err = q - x
    assert np.max(np.abs(err)) <= res / 2 * (1 + 1e-9)
    np.testing.assert_allclose(q / res, np.round(q / res), atol=1e-6)     # on the grid
    # a signal sweeping many counts: uniform rounding error of variance res^2/12
    np.testing.assert_allclose(err.var(), res ** 2 / 12, rtol=0.02)
    np.testing.assert_array_equal(dist.quantize(x, 0.0), x)
    with pytest.raises(ValueError, match="resolution"):
        dist.quantize(x, -1e-7)
    with pytest.raises(ValueError, match="x"):
        dist.quantize([0.0, np.nan], 1e-7)


def test_position_noise_statistics_and_seeds():
    seeds = NOISE.measurement_seeds[:3]
    w = dist.position_noise(NOISE.position_noise_std, 40_000, seeds)
    assert w.shape == (3, 40_000)
    np.testing.assert_allclose(w.std(axis=1), NOISE.position_noise_std, rtol=0.02)
    np.testing.assert_array_equal(w, dist.position_noise(NOISE.position_noise_std, 40_000, seeds))
    with pytest.raises(ValueError, match="std"):
        dist.position_noise(-1e-7, 10, seeds)


def test_disturbance_std_from_nominal_force():
    force = np.array([[1.0, -1.0, 3.0, -3.0], [0.0, 0.0, 0.0, 2.0]])
    np.testing.assert_allclose(dist.disturbance_std_from_nominal_force(0.05, force), [0.1, 0.025])
    with pytest.raises(ValueError, match="fraction"):
        dist.disturbance_std_from_nominal_force(-0.05, force)
    with pytest.raises(ValueError, match="nominal_force"):
        dist.disturbance_std_from_nominal_force(0.05, [np.nan, 1.0])


def test_noise_parameters_file_and_checks():
    assert len(NOISE.disturbance_seeds) >= 20 and len(NOISE.measurement_seeds) >= 20
    assert NOISE.measurement_variance == pytest.approx(NOISE.position_noise_std ** 2 + NOISE.encoder_resolution ** 2 / 12)
    assert max(NOISE.disturbance_level_multipliers) >= 4
    good = NOISE.to_dict()
    for field, bad in [("encoder_resolution", -1e-7), ("position_noise_std", np.nan),
                       ("disturbance_bandwidth", 0.0), ("disturbance_seeds", [1, 1]),
                       ("measurement_seeds", list(NOISE.disturbance_seeds)),
                       ("disturbance_level_multipliers", [0, -1]), ("kalman_unmodelled_force_std", 0.0),
                       ("disturbance_filter_order", 2.5)]:
        with pytest.raises(ValueError, match=field.split("_seeds")[0]):
            NoiseParams.from_dict({**good, field: bad})
