"""Input disturbances and measurement imperfections, all from stored seeds.

Three pieces used by the noise-robustness experiments (chapter 5) and the chapters after it:

- :func:`gaussian_input_disturbance`: a Gaussian force [N] added to the
  control input, one row per run. White at the control rate (one independent
  sample per control period, held by the zero-order hold like the control
  force), or white noise passed through a low-pass Butterworth filter and
  rescaled so its standard deviation is the one asked for.
- :class:`Measurement`: the position sensor (white noise, then quantisation),
  the one measurement model the simulator applies; :func:`quantize` and
  :func:`position_noise` are its two halves for offline records.
- :class:`NoiseParams`: the chosen levels and the seed sets, stored in
  ``data/noise.json``.

Every random number comes from ``numpy.random.default_rng(seed)`` with one
seed per run, so run ``b`` of a batch is the same as a one-run call with
``seeds[b]``, and a batch never depends on its size.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from . import validation
from .params import ParameterSet
from .validation import allocation, as_finite_array, nonnegative, per_run, positive, positive_int
from .validation import seeds as validate_seeds

__all__ = ["seed_list", "butterworth_lowpass", "noise_power_gain", "gaussian_input_disturbance",
           "disturbance_std_from_nominal_force", "Measurement", "NoiseParams", "quantize", "position_noise",
           "DEFAULT_FILTER_ORDER"]

#: order of the Butterworth low-pass used for band-limited disturbances
DEFAULT_FILTER_ORDER = 4


def seed_list(name: str, seeds) -> list[int]:
    """A non-empty sequence of distinct non-negative integer seeds (:func:`frictionlib.validation.seeds`) as a list."""
    return list(validate_seeds(name, seeds))


#: the highest Butterworth order the filters accept
MAX_FILTER_ORDER = 24


def butterworth_lowpass(bandwidth: float, period: float, order: int = DEFAULT_FILTER_ORDER) -> np.ndarray:
    """Second-order sections of the digital Butterworth low-pass (cutoff ``bandwidth`` Hz, -3 dB)."""
    bandwidth = positive("bandwidth", bandwidth)
    period = positive("period", period)
    order = positive_int("order", order)
    if order > MAX_FILTER_ORDER:
        raise ValueError(f"order must be at most {MAX_FILTER_ORDER} (a Butterworth filter beyond it is numerically "
                         f"meaningless), got {order}")
    if not (bandwidth * period > np.finfo(float).tiny and period > np.finfo(float).tiny):
        raise ValueError(f"bandwidth ({bandwidth:g} Hz) times period ({period:g} s) underflows")
    nyquist = 0.5 / period
    if bandwidth >= nyquist:
        raise ValueError(f"bandwidth must be below the Nyquist frequency {nyquist} Hz (period {period} s), got {bandwidth}")
    return scipy.signal.butter(order, bandwidth, btype="low", fs=1.0 / period, output="sos")


def _settling_samples(bandwidth: float, period: float) -> int:
    # 20 cutoff periods: the Butterworth impulse response has decayed far below
    # double precision of its energy by then (checked in the tests).
    return int(np.ceil(20.0 / (bandwidth * period))) + 1


def noise_power_gain(sos: np.ndarray, n_samples: int) -> float:
    """Variance of the filter's output for unit-variance white input: sum of the squared impulse response."""
    impulse = np.zeros(n_samples)
    impulse[0] = 1.0
    h = scipy.signal.sosfilt(sos, impulse)
    return float(np.sum(h * h))


def gaussian_input_disturbance(std, n: int, period: float, seeds, bandwidth: float | None = None,
                               order: int = DEFAULT_FILTER_ORDER) -> np.ndarray:
    """Gaussian input-force disturbance, shape ``(B, n)`` [N], ``B = len(seeds)``.

    ``std`` [N] is a scalar or one value per run (a level sweep is one call).
    ``bandwidth=None``: white at the control rate, an independent
    ``N(0, std^2)`` sample per control period. Otherwise white noise is passed
    through a causal ``order``-th order digital Butterworth low-pass with
    -3 dB cutoff ``bandwidth`` [Hz]; the filter is run for 20 cutoff periods
    before the first returned sample (no start-up transient) and the output
    is divided by the filter's noise power gain, so the process has exactly
    the requested standard deviation (a single realisation has it up to the
    sampling error).
    """
    period = positive("period", period)
    n = positive_int("n", n)
    seeds = seed_list("seeds", seeds)
    std = per_run("std", std, len(seeds), what="seed")
    allocation(f"a disturbance of n = {n} samples for {len(seeds)} seed(s)", n * len(seeds), "a smaller n")
    if bandwidth is None:
        white = np.stack([np.random.default_rng(s).standard_normal(n) for s in seeds])
        return white * std[:, None]
    sos = butterworth_lowpass(bandwidth, period, order)
    warm = 20.0 / (bandwidth * period)
    allocation(f"the filter's start-up of 20 cutoff periods at bandwidth {bandwidth:g} Hz (period {period:g} s)",
               (warm + n) * len(seeds), "a higher bandwidth")
    warm = _settling_samples(bandwidth, period)
    white = np.stack([np.random.default_rng(s).standard_normal(warm + n) for s in seeds])
    filtered = scipy.signal.sosfilt(sos, white, axis=1)[:, warm:]
    gain = noise_power_gain(sos, warm)
    return filtered * (std / np.sqrt(gain))[:, None]


def disturbance_std_from_nominal_force(fraction, nominal_force) -> np.ndarray:
    """Disturbance std [N] = ``fraction`` x mean ``|nominal control force|`` per run.

    This is the library's reading of the paper's "about 5% of the average
    reference signal": the reference is a position, so "5%" is taken of the
    force the reference asks for, the mean absolute value of the nominal
    control force (for example ``m*xdd_ref + F_s*sign(xd_ref)``, computed by
    the caller from the reference). ``nominal_force`` is ``(n,)`` or
    ``(B, n)``; the result has shape ``(B,)``.
    """
    fraction = nonnegative("fraction", fraction)
    force = np.atleast_2d(as_finite_array("nominal_force", nominal_force))
    if force.ndim != 2 or force.shape[1] == 0:
        raise ValueError(f"nominal_force must have shape (n,) or (B, n), got {np.shape(nominal_force)}")
    return fraction * np.mean(np.abs(force), axis=1)


@dataclass(frozen=True, eq=False)
class Measurement(ParameterSet):
    """The position sensor, the one measurement model of the library: ``y = q(x + noise)``.

    :func:`frictionlib.simulate.simulate` applies it in the loop (both engines);
    :func:`quantize` and :func:`position_noise` are its two halves for offline records.

    Parameters
    ----------
    noise_std
        standard deviation of white Gaussian noise [m] (0 = none), one sample per control period
    resolution
        quantisation step [m], ``q(y) = resolution*round(y/resolution)`` (0 = none); the
        rounding error is at most ``resolution/2`` and, for a signal that moves over many counts,
        close to uniform with variance ``resolution^2/12``
    seed
        an int (one generator for the whole (B, n) noise array) or a list
        of B ints (run ``b`` draws its own n samples from ``default_rng(seed[b])``,
        so a run gives the same noise alone or inside a batch)
    """

    noise_std: float = 0.0
    resolution: float = 0.0
    seed: object = 0

    def __post_init__(self):
        object.__setattr__(self, "noise_std", nonnegative("noise_std", self.noise_std))
        object.__setattr__(self, "resolution", nonnegative("resolution", self.resolution))
        seed = self.seed
        if isinstance(seed, (list, tuple, np.ndarray)):
            object.__setattr__(self, "seed", validate_seeds("seed", seed, distinct=False))
        else:
            object.__setattr__(self, "seed", validation.seed("seed", seed))

    @property
    def n_param_rows(self) -> int:
        """1 for a single seed, else the number of seeds (one per run)."""
        return 1 if isinstance(self.seed, int) else len(self.seed)

    def noise(self, batch: int, n: int) -> np.ndarray:
        """The (B, n) noise samples [m] for a run of ``n`` control steps."""
        if self.noise_std == 0:
            return np.zeros((batch, n))
        if isinstance(self.seed, int):
            return self.noise_std * np.random.default_rng(self.seed).standard_normal((batch, n))
        if len(self.seed) != batch:
            raise ValueError(f"Measurement holds {len(self.seed)} seeds, batch is {batch}")
        return self.noise_std * np.stack([np.random.default_rng(s).standard_normal(n) for s in self.seed])

    def quantise(self, y: np.ndarray) -> np.ndarray:
        """``y`` rounded to the nearest multiple of ``resolution`` (unchanged if the resolution is 0)."""
        if self.resolution == 0:
            return y
        return self.resolution * np.round(y / self.resolution)


def quantize(x, resolution) -> np.ndarray:
    """Round positions to the nearest multiple of the encoder ``resolution`` [m] (0 = none): :meth:`Measurement.quantise`."""
    sensor = Measurement(resolution=resolution)
    with np.errstate(over="ignore", invalid="ignore"):
        out = sensor.quantise(as_finite_array("x", x)).copy()
    if not np.all(np.isfinite(out)):
        raise ValueError(f"resolution {sensor.resolution:g} m is too fine for x (x/resolution overflows)")
    return out


def position_noise(std, n: int, seeds) -> np.ndarray:
    """Additive white Gaussian position noise [m], shape ``(B, n)``, one independent sample per control period.

    The noise of :class:`Measurement` with one seed per run; ``std`` may hold one value per seed.
    """
    n = positive_int("n", n)
    seeds = seed_list("seeds", seeds)
    std = per_run("std", std, len(seeds), what="seed")
    allocation(f"position noise of n = {n} samples for {len(seeds)} seed(s)", n * len(seeds), "a smaller n")
    return Measurement(noise_std=1.0, seed=seeds).noise(len(seeds), n) * std[:, None]


@dataclass(frozen=True)
class NoiseParams(ParameterSet):
    """Measurement imperfections, disturbance defaults and seeds (``data/noise.json``).

    SI units: lengths in m, forces in N, bandwidths in Hz.

    - ``encoder_resolution``: quantisation step of the measured position.
    - ``position_noise_std``: additive white position noise.
    - ``disturbance_fraction``: the disturbance std as a fraction of the mean
      absolute nominal control force (see :func:`disturbance_std_from_nominal_force`).
    - ``disturbance_bandwidth``: ``None`` = white at the control rate, else the
      Butterworth cutoff; ``disturbance_filter_order`` its order.
    - ``disturbance_level_multipliers`` and ``disturbance_bandwidth_sweep``:
      the default sweeps (multiples of the chosen level; cutoffs in Hz).
    - ``kalman_unmodelled_force_std``: the force the Kalman filter does not
      know (friction and disturbance) that sets its process noise;
      ``kalman_initial_velocity_std``: its initial velocity uncertainty;
      ``kalman_force_correlation_time``: the time over which the 3-state
      filter lets the unmodelled force wander by its std (see
      :class:`frictionlib.estimators.KalmanVelocity`).
    - ``disturbance_seeds`` and ``measurement_seeds``: one seed per Monte Carlo run.
    """

    encoder_resolution: float
    position_noise_std: float
    disturbance_fraction: float
    disturbance_seeds: tuple
    measurement_seeds: tuple
    disturbance_bandwidth: float | None = None
    disturbance_filter_order: int = DEFAULT_FILTER_ORDER
    disturbance_level_multipliers: tuple = (0.0, 0.5, 1.0, 2.0, 4.0)
    disturbance_bandwidth_sweep: tuple = ()
    kalman_unmodelled_force_std: float = 1.0
    kalman_initial_velocity_std: float = 0.01
    kalman_force_correlation_time: float = 0.1

    def __post_init__(self):
        for name in ("encoder_resolution", "position_noise_std", "disturbance_fraction",
                     "kalman_initial_velocity_std"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        for name in ("kalman_unmodelled_force_std", "kalman_force_correlation_time"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if self.disturbance_bandwidth is not None:
            object.__setattr__(self, "disturbance_bandwidth",
                               positive("disturbance_bandwidth", self.disturbance_bandwidth))
        object.__setattr__(self, "disturbance_filter_order",
                           positive_int("disturbance_filter_order", self.disturbance_filter_order))
        for name in ("disturbance_seeds", "measurement_seeds"):
            object.__setattr__(self, name, validate_seeds(name, getattr(self, name)))
        if set(self.disturbance_seeds) & set(self.measurement_seeds):
            raise ValueError("disturbance_seeds and measurement_seeds must not share seeds")
        levels = np.atleast_1d(as_finite_array("disturbance_level_multipliers", self.disturbance_level_multipliers))
        if levels.ndim != 1 or np.any(levels < 0):
            raise ValueError(f"disturbance_level_multipliers must be a list of values >= 0, "
                             f"got {self.disturbance_level_multipliers!r}")
        object.__setattr__(self, "disturbance_level_multipliers", tuple(float(x) for x in levels))
        bands = as_finite_array("disturbance_bandwidth_sweep", self.disturbance_bandwidth_sweep)
        if bands.ndim != 1 or np.any(bands <= 0):
            raise ValueError(f"disturbance_bandwidth_sweep must be a list of values > 0, "
                             f"got {self.disturbance_bandwidth_sweep!r}")
        object.__setattr__(self, "disturbance_bandwidth_sweep", tuple(float(x) for x in bands))

    @property
    def measurement_variance(self) -> float:
        """Variance of one position measurement (noise plus uniform quantisation error), ``std^2 + res^2/12`` [m^2]."""
        return self.position_noise_std ** 2 + self.encoder_resolution ** 2 / 12.0
