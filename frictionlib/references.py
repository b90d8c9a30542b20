"""Reference trajectories for the closed loop, sampled at the control period.

A :class:`Reference` holds position, velocity and acceleration for a batch of
runs, shape ``(B, n)``, on the sample times ``t`` (shape ``(n,)``, uniform
spacing = the control period ``T``). The controllers read ``x_d``, ``xdot_d``
and ``xddot_d`` from it; the feedforward needs all three to be consistent.

Two constructors:

:func:`filtered_random` (the paper's reference)
    Seeded white noise (``numpy.random.default_rng(seed)``, one seed per run)
    through a digital Butterworth low-pass (``scipy.signal.butter``, bilinear
    transform, default 4th order at 2 Hz), run *causally* from a zero filter
    state. Causal rather than zero-phase because (i) a causal filter started
    at rest gives a reference that starts at rest, (ii) zero-phase filtering
    squares the magnitude response (it is then no longer a 4th-order
    Butterworth) and (iii) the derivatives below are exact only for one
    linear filter. The white noise is multiplied by a raised-cosine ramp
    from 0 to 1 over ``ramp_duration``, so the first sample of the noise is
    zero and ``x = v = a = 0`` exactly at ``t = 0``; the filter's own
    smoothing makes the start gentle.

    Derivatives: the digital Butterworth is ``H(z) = H_a(s)`` with the
    bilinear map ``s = (2/T)(1 - z^-1)/(1 + z^-1)``. Velocity and
    acceleration are the outputs of ``s*H`` and ``s^2*H`` discretised with
    the *same* map, i.e. one (two) of the zeros of ``H`` at ``z = -1`` moved
    to ``z = +1`` and the gain multiplied by ``2/T`` (``(2/T)^2``). The
    pole of the Tustin differentiator at ``z = -1`` cancels against a zero
    of ``H``, so both filters are stable and proper. The three signals then
    satisfy the trapezoidal rule exactly (to rounding):
    ``(v[n] + v[n-1]) * T/2 = x[n] - x[n-1]`` and the same for ``a`` and
    ``v``. The record is scaled so that each run's position has RMS exactly
    ``rms_amplitude`` over the whole record; velocity and acceleration get
    the same factor.

:func:`sinusoid`
    ``x_d = w(t) * A*sin(2*pi*f*t)`` with analytic derivatives (product rule),
    where ``w`` is a quintic smooth step from 0 to 1 over ``ramp_duration``
    (``w, w', w''`` vanish at both ends), so the reference starts at rest and
    is the pure sinusoid after the ramp. ``ramp_duration = 0`` gives the pure
    sinusoid from ``t = 0`` (which does not start at rest: ``v(0) = 2*pi*f*A``).
    Amplitude and frequency broadcast to the batch.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from . import validation
from .disturbances import MAX_FILTER_ORDER
from .params import ParameterSet
from .validation import (as_finite_array, nonnegative, nonnegative_array, positive, positive_array,
                         positive_int)

__all__ = ["Reference", "FilteredRandomParams", "filtered_random", "sinusoid", "point_to_point",
           "butterworth_derivative_sos", "CONSISTENCY_TOLERANCE"]

#: largest RMS mismatch of the trapezoidal rule (``x[n] - x[n-1]`` against ``T*(v[n] + v[n-1])/2``, and the
#: same for ``v`` and ``a``), relative to the RMS step, that a trajectory may show. A consistent reference sampled
#: well below the Nyquist frequency is far below it (a sinusoid of frequency f: about (2 pi f T)^2/12, 0.25 at
#: f = 0.29/T); a velocity of the wrong sign, zero, or 1.4 times too large or small is above it.
CONSISTENCY_TOLERANCE = 0.25


@dataclass(frozen=True, eq=False)
class Reference:
    """A batch of reference trajectories sampled at the control period.

    Attributes
    ----------
    t
        (n,) sample times [s], ``t[k] = k*T``
    position
        (B, n) reference positions [m]
    velocity
        (B, n) reference velocities [m/s]
    acceleration
        (B, n) reference accelerations [m/s^2]
    trajectory
        True (default): each run is one trajectory, so velocity and acceleration must be the
        derivatives of position and velocity (checked with the trapezoidal rule to
        :data:`CONSISTENCY_TOLERANCE`, a ``ValueError`` otherwise); False: the samples are
        independent desired states (e.g. a grid of operating points), not checked

    Raises
    ------
    ValueError
        a non-uniform time axis, mismatched shapes, NaN or inf, or (``trajectory=True``)
        position, velocity and acceleration that contradict each other
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    trajectory: bool = True

    def __post_init__(self):
        self._normalise()
        if self.trajectory:
            period = self.period
            _check_derivative("velocity", "position", self.position, self.velocity, period)
            _check_derivative("acceleration", "velocity", self.velocity, self.acceleration, period)

    @classmethod
    def _exact(cls, t, position, velocity, acceleration, trajectory: bool = True) -> "Reference":
        """A Reference whose derivatives are exact by construction (this module's constructors, the runs of a
        checked Reference): validated like any other, but the sampled derivative check is skipped (it would
        refuse a correct trajectory that changes within a few periods)."""
        obj = object.__new__(cls)
        for name, value in zip(("t", "position", "velocity", "acceleration", "trajectory"),
                               (t, position, velocity, acceleration, trajectory)):
            object.__setattr__(obj, name, value)
        obj._normalise()
        return obj

    def _normalise(self) -> None:
        t = as_finite_array("t", self.t, ndim=1)
        if t.shape[0] < 2:
            raise ValueError(f"t must hold at least 2 samples, got {t.shape[0]}")
        steps = np.diff(t)
        if np.any(steps <= 0) or not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            raise ValueError("t must be uniformly spaced and increasing (the control period)")
        arrays = {}
        for name in ("position", "velocity", "acceleration"):
            a = np.atleast_2d(as_finite_array(name, getattr(self, name)))
            if a.ndim != 2 or a.shape[1] != t.shape[0]:
                raise ValueError(f"{name} must have shape (B, {t.shape[0]}), got {a.shape}")
            arrays[name] = a
        shapes = {name: a.shape for name, a in arrays.items()}
        if len(set(shapes.values())) > 1:
            raise ValueError(f"position, velocity and acceleration shapes disagree: {shapes}")
        object.__setattr__(self, "trajectory", validation.boolean("trajectory", self.trajectory))
        for name, a in {"t": t, **arrays}.items():
            a = np.ascontiguousarray(a)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def batch(self) -> int:
        """Number of runs B."""
        return self.position.shape[0]

    @property
    def period(self) -> float:
        """Sample spacing T [s] (the control period)."""
        return float(self.t[1] - self.t[0])

    @property
    def n_samples(self) -> int:
        """The number of samples ``n``."""
        return self.t.shape[0]

    def take(self, runs) -> "Reference":
        """The runs with the given indices (an int or a sequence of ints in ``[-batch, batch)``), as a new Reference."""
        idx = run_indices("runs", runs, self.batch)
        return Reference._exact(self.t, self.position[idx], self.velocity[idx], self.acceleration[idx],
                                self.trajectory)

    def broadcast(self, batch: int) -> "Reference":
        """This reference for ``batch`` runs (a single run is repeated; B == batch is returned as is)."""
        batch = positive_int("batch", batch)
        if self.batch == batch:
            return self
        if self.batch != 1:
            raise ValueError(f"reference holds {self.batch} runs; cannot broadcast to batch {batch}")
        validation.allocation(f"a reference of {self.n_samples} samples broadcast to batch {batch}",
                              batch * self.n_samples, "a smaller batch")
        rep = lambda a: np.repeat(a, batch, axis=0)  # noqa: E731
        return Reference._exact(self.t, rep(self.position), rep(self.velocity), rep(self.acceleration),
                                self.trajectory)


def run_indices(name: str, runs, batch: int) -> np.ndarray:
    """``runs`` (an int or a non-empty 1-D sequence of ints) as an index array, each in ``[-batch, batch)``."""
    items = np.atleast_1d(np.asarray(runs, dtype=object))
    if items.ndim != 1 or items.size == 0:
        raise ValueError(f"{name} must be an index or a non-empty 1-D sequence of indices, got {runs!r}")
    idx = np.array([validation.integer(f"{name}[{i}]", r) for i, r in enumerate(items)], dtype=int)
    bad = (idx < -batch) | (idx >= batch)
    if bad.any():
        raise ValueError(f"{name} must index the {batch} run(s) (in [{-batch}, {batch})), got {int(idx[bad][0])}")
    return idx


def _check_derivative(name: str, of: str, x: np.ndarray, v: np.ndarray, period: float) -> None:
    """``v`` must be the derivative of ``x``: trapezoidal-rule mismatch per run within :data:`CONSISTENCY_TOLERANCE`."""
    step = np.diff(x, axis=1)
    trapezoid = 0.5 * period * (v[:, 1:] + v[:, :-1])
    rms = lambda a: np.sqrt(np.mean(a ** 2, axis=1))  # noqa: E731
    scale = np.maximum(rms(step), rms(trapezoid))
    mismatch = rms(step - trapezoid)
    bad = np.flatnonzero(mismatch > CONSISTENCY_TOLERANCE * scale)
    if bad.size:
        b = int(bad[0])
        raise ValueError(f"{name} is not the derivative of {of} (run {b}: the trapezoidal rule misses the {of} "
                         f"steps by {mismatch[b] / scale[b]:.0%} RMS, more than {CONSISTENCY_TOLERANCE:.0%}); "
                         "if it is correct, the trajectory changes too fast for the period (sample it finer); "
                         "for independent desired states, not a trajectory, pass trajectory=False")


def _check_size(batch: int, n: float, duration: float, period: float) -> None:
    """Refuse, before allocating, a reference of more than ``validation.MAX_VALUES`` values per signal."""
    validation.allocation(f"a reference of duration {duration:g} s at period {period:g} s ({n:.3g} samples per "
                          f"run, {batch} run(s))", batch * n, "shorten duration or lengthen period")


@dataclass(frozen=True, eq=False)
class FilteredRandomParams(ParameterSet):
    """Parameters of the filtered random reference (stored in ``data/reference_random.json``).

    Parameters
    ----------
    cutoff_frequency
        low-pass cutoff [Hz] (paper: 2 Hz)
    order
        Butterworth order (paper: 4)
    rms_amplitude
        RMS of each run's position over the record [m]
    duration
        record length [s]
    transient
        start window [s] left out of the error metrics
    ramp_duration
        raised-cosine ramp of the white-noise input [s]
    seeds
        one seed per run (``numpy.random.default_rng(seed)``)
    """

    cutoff_frequency: float = 2.0
    order: int = 4
    rms_amplitude: float = 1e-3
    duration: float = 10.0
    transient: float = 1.0
    ramp_duration: float = 0.5
    seeds: tuple = field(default=(1,))

    def __post_init__(self):
        object.__setattr__(self, "cutoff_frequency", positive("cutoff_frequency", self.cutoff_frequency))
        object.__setattr__(self, "order", positive_int("order", self.order))
        object.__setattr__(self, "rms_amplitude", positive("rms_amplitude", self.rms_amplitude))
        object.__setattr__(self, "duration", positive("duration", self.duration))
        object.__setattr__(self, "transient", nonnegative("transient", self.transient))
        if self.transient >= self.duration:
            raise ValueError(f"transient must be < duration ({self.duration}), got {self.transient}")
        object.__setattr__(self, "ramp_duration", nonnegative("ramp_duration", self.ramp_duration))
        if self.ramp_duration >= self.duration:
            raise ValueError(f"ramp_duration must be < duration ({self.duration} s), got {self.ramp_duration}")
        object.__setattr__(self, "seeds", _check_seeds(self.seeds))


def _check_seeds(seeds) -> tuple:
    return validation.seeds("seeds", np.atleast_1d(np.asarray(seeds, dtype=object)).tolist(), distinct=False)


def _sample_times(duration: float, period: float, batch: int = 1) -> np.ndarray:
    ratio = duration / period                   # may overflow to inf: checked before round()
    _check_size(batch, ratio + 1, duration, period)
    n = int(round(ratio)) + 1
    if n < 2:
        raise ValueError(f"duration ({duration}) must hold at least one period ({period})")
    return np.arange(n) * period


def butterworth_derivative_sos(order: int, cutoff_frequency: float, period: float) -> list:
    """Second-order sections of the digital Butterworth ``H`` and of its bilinear derivatives ``sH``, ``s^2 H``.

    Returns ``[sos_position, sos_velocity, sos_acceleration]``. The derivative
    filters replace one (two) zeros at ``z = -1`` by zeros at ``z = +1`` and
    scale the gain by ``2/T`` (``(2/T)^2``): the Tustin differentiator
    ``(2/T)(1 - z^-1)/(1 + z^-1)`` applied once (twice), with its pole
    cancelled by a zero of ``H``.
    """
    order = positive_int("order", order)
    if order > MAX_FILTER_ORDER:
        raise ValueError(f"order must be at most {MAX_FILTER_ORDER}, got {order}")
    if order < 2:
        raise ValueError(f"order must be >= 2 so that the acceleration filter is proper, got {order}")
    period = positive("period", period)
    nyquist = 0.5 / period
    cutoff_frequency = positive("cutoff_frequency", cutoff_frequency)
    if cutoff_frequency >= nyquist:
        raise ValueError(f"cutoff_frequency must be below the Nyquist frequency {nyquist} Hz (period {period} s), "
                         f"got {cutoff_frequency}")
    z, p, k = scipy.signal.butter(order, cutoff_frequency, fs=1.0 / period, output="zpk")
    if not np.all(z == -1.0):
        raise RuntimeError("expected all Butterworth zeros at z = -1")  # a scipy contract we rely on
    out = []
    for n_diff in range(3):
        zd = z.copy()
        zd[:n_diff] = 1.0
        out.append(scipy.signal.zpk2sos(zd, p, k * (2.0 / period) ** n_diff))
    return out


def _raised_cosine_ramp(t: np.ndarray, ramp_duration: float) -> np.ndarray:
    if ramp_duration == 0:
        return np.ones_like(t)
    tau = np.clip(t / ramp_duration, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * tau))


def filtered_random(params: FilteredRandomParams, seeds=None, duration: float | None = None, *,
                    period: float) -> Reference:
    """The paper's filtered random reference, one run per seed, in one call.

    ``seeds`` and ``duration`` default to the values in ``params``. See the
    module docstring for the filter (causal, zero initial state), the start
    ramp and the exact derivative relations.
    """
    if not isinstance(params, FilteredRandomParams):
        raise ValueError(f"params must be FilteredRandomParams, got {type(params).__name__}")
    seeds = params.seeds if seeds is None else _check_seeds(seeds)
    if duration is None:
        duration = params.duration
    else:
        # an override must still leave a record after the start ramp and the transient the metrics skip
        duration = positive("duration", duration)
        shortest = max(params.transient, params.ramp_duration)
        if duration <= shortest:
            raise ValueError(f"duration ({duration} s) must exceed the transient ({params.transient} s) and the "
                             f"start ramp ({params.ramp_duration} s) of the reference")
    period = positive("period", period)
    t = _sample_times(duration, period, len(seeds))
    sos = butterworth_derivative_sos(params.order, params.cutoff_frequency, period)
    ramp = _raised_cosine_ramp(t, params.ramp_duration)
    noise = np.stack([np.random.default_rng(s).standard_normal(t.shape[0]) for s in seeds]) * ramp
    x, v, a = (scipy.signal.sosfilt(s, noise, axis=-1) for s in sos)
    scale = params.rms_amplitude / np.sqrt(np.mean(x ** 2, axis=-1, keepdims=True))
    return Reference._exact(t, x * scale, v * scale, a * scale)


def _quintic_smoothstep(t: np.ndarray, ramp_duration: float):
    """``w(t)`` and its first two derivatives; ``w = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / ramp``."""
    if ramp_duration == 0:
        return np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
    tau = np.clip(t / ramp_duration, 0.0, 1.0)
    inside = (t < ramp_duration).astype(float)
    w = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    dw = 30 * tau ** 2 * (1 - tau) ** 2 / ramp_duration * inside
    ddw = 60 * tau * (1 - tau) * (1 - 2 * tau) / ramp_duration ** 2 * inside
    return w, dw, ddw


def sinusoid(amplitude, frequency, duration: float, period: float,
             ramp_duration: float = 0.0) -> Reference:
    """``A*sin(2*pi*f*t)`` for each (amplitude, frequency) pair, tapered in by a quintic smooth step.

    ``amplitude`` [m] and ``frequency`` [Hz] are scalars or 1-D arrays that
    broadcast to the batch ``(B,)``. With ``ramp_duration > 0`` the reference
    starts at rest (``x = v = a = 0``) and equals the pure sinusoid from
    ``t = ramp_duration`` on. Derivatives are analytic.
    """
    amplitude = nonnegative_array("amplitude", amplitude)
    frequency = positive_array("frequency", frequency)
    if amplitude.ndim > 1 or frequency.ndim > 1:
        raise ValueError("amplitude and frequency must be scalars or 1-D arrays")
    try:
        amplitude, frequency = np.broadcast_arrays(np.atleast_1d(amplitude), np.atleast_1d(frequency))
    except ValueError as exc:
        raise ValueError(f"amplitude {amplitude.shape} and frequency {frequency.shape} do not broadcast") from exc
    duration = positive("duration", duration)
    period = positive("period", period)
    if np.any(frequency >= 0.5 / period):
        raise ValueError(f"frequency must be below the Nyquist frequency {0.5 / period} Hz (period {period} s)")
    ramp_duration = nonnegative("ramp_duration", ramp_duration)
    if 0 < ramp_duration < period:
        raise ValueError(f"ramp_duration must be 0 or at least one period ({period} s), got {ramp_duration}")
    if ramp_duration > duration:
        raise ValueError(f"ramp_duration ({ramp_duration} s) must not exceed duration ({duration} s): the "
                         "sinusoid would never reach its amplitude")
    t = _sample_times(duration, period, amplitude.shape[0])
    A = amplitude[:, None]
    omega = 2 * np.pi * frequency[:, None]
    phase = omega * t
    s, ds, dds = A * np.sin(phase), A * omega * np.cos(phase), -A * omega ** 2 * np.sin(phase)
    w, dw, ddw = _quintic_smoothstep(t, ramp_duration)
    return Reference._exact(t, w * s, dw * s + w * ds, ddw * s + 2 * dw * ds + w * dds)


def point_to_point(distance, move_duration, dwell_duration, duration: float,
                   period: float) -> Reference:
    """Back-and-forth point-to-point moves with dwells, one run per ``distance`` (broadcast).

    Each cycle: rest at 0 for ``dwell_duration``, move to ``distance`` in
    ``move_duration``, rest there for ``dwell_duration``, move back in
    ``move_duration``; repeated until ``duration``. Every move is the quintic
    smooth step ``D*(10 tau^3 - 15 tau^4 + 6 tau^5)`` (the minimum-jerk profile:
    velocity and acceleration vanish at both ends of the move), with analytic
    derivatives; peak speed ``15/8 * D/T_m``, peak acceleration
    ``10/sqrt(3) * D/T_m^2``. The reference starts at rest at 0.

    ``distance`` [m] (non-zero, may be negative), ``move_duration`` [s] (> 0)
    and ``dwell_duration`` [s] (>= 0) are scalars or 1-D arrays that
    broadcast to the batch ``(B,)``.
    """
    distance = as_finite_array("distance", distance)
    if np.any(distance == 0):
        raise ValueError(f"distance must be non-zero, got {distance}")
    move_duration = positive_array("move_duration", move_duration)
    dwell_duration = nonnegative_array("dwell_duration", dwell_duration)
    if max(distance.ndim, move_duration.ndim, dwell_duration.ndim) > 1:
        raise ValueError("distance, move_duration and dwell_duration must be scalars or 1-D arrays")
    try:
        distance, move_duration, dwell_duration = np.broadcast_arrays(
            np.atleast_1d(distance), np.atleast_1d(move_duration), np.atleast_1d(dwell_duration))
    except ValueError as exc:
        raise ValueError(f"distance {distance.shape}, move_duration {move_duration.shape} and dwell_duration "
                         f"{dwell_duration.shape} do not broadcast") from exc
    duration = positive("duration", duration)
    period = positive("period", period)
    if np.any(move_duration < period):
        raise ValueError(f"move_duration must be at least one period ({period} s), got {move_duration.min()}")
    first_stop = dwell_duration + move_duration
    if np.any(first_stop > duration):
        b = int(np.argmax(first_stop > duration))
        raise ValueError(f"dwell_duration + move_duration ({first_stop[b]:g} s, run {b}) must not exceed duration "
                         f"({duration:g} s): the first move would stop half way")
    t = _sample_times(duration, period, distance.shape[0])
    x, v, a = (np.empty((distance.shape[0], t.shape[0])) for _ in range(3))
    for b, (D, move, dwell) in enumerate(zip(distance, move_duration, dwell_duration)):
        phase = np.mod(t, 2.0 * (move + dwell))
        w_out, dw_out, ddw_out = _quintic_smoothstep(phase - dwell, move)
        w_back, dw_back, ddw_back = _quintic_smoothstep(phase - (2.0 * dwell + move), move)
        x[b], v[b], a[b] = D * (w_out - w_back), D * (dw_out - dw_back), D * (ddw_out - ddw_back)
    return Reference._exact(t, x, v, a)
