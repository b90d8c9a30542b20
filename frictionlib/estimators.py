"""State estimators: position and velocity from sampled, noisy position measurements.

One interface, :class:`StateEstimator` (see the closed-loop protocols): the
simulator calls ``reset`` once and then ``update`` once per control period
with the measured position ``y_k`` (shape ``(B,)``) and the force applied over
the *previous* period, and gets back the position and velocity estimates at
``t_k``. When the simulator is given no estimator it feeds the true state.

Convention at the start: ``reset(batch, period, x0)`` describes the runs at
rest at ``x0`` just before the first sample. The first ``update`` therefore
receives the force held before ``t_0`` (normally 0).

- :class:`BackwardDifference`: ``v_k = (y_k - y_{k-1}) / T``, optionally
  through a first-order low-pass.
- :class:`KalmanVelocity`: a Kalman filter of the mass driven by the known
  applied force (position/velocity, optionally plus the unmodelled force),
  vectorised over the batch (one covariance recursion shared by the runs).
  filterpy is used where it is the right tool: the process-noise design
  (``Q_discrete_white_noise``) here, and ``filterpy.kalman.KalmanFilter`` as
  the single-run oracle the filter is tested against (to 1e-10).

Every library estimator also describes itself as an :class:`EstimatorTable`
after ``reset`` (:meth:`StateEstimator.estimator_table`), which the compiled
closed loop (:mod:`frictionlib.loop`) evaluates; a user-written estimator
(no table) runs in the Python loop.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass

import numba
import numpy as np
from filterpy.common import Q_discrete_white_noise

from .disturbances import NoiseParams
from .validation import as_finite_array, boolean, instance, nonnegative, positive, positive_int

__all__ = ["StateEstimator", "EstimatorTable", "BackwardDifference", "KalmanVelocity", "StackedEstimator",
           "estimate_record", "mass_transition", "covariance_step", "gain_sequence", "predict_state", "TRUE_STATE",
           "BACKWARD_DIFFERENCE", "KALMAN"]


#: ``kind`` (:class:`EstimatorTable`) of a run without an estimator (the controller sees the true state)
TRUE_STATE = 0
#: ``kind`` (:class:`EstimatorTable`) of a run estimated by :class:`BackwardDifference`
BACKWARD_DIFFERENCE = 1
#: ``kind`` (:class:`EstimatorTable`) of a run estimated by :class:`KalmanVelocity`
KALMAN = 2


@dataclass(eq=False)
class EstimatorTable:
    """The estimators of a batch, one row per run, as the compiled loop reads them (after ``reset``).

    Attributes
    ----------
    kind
        (B,) ``TRUE_STATE`` (no estimator), ``BACKWARD_DIFFERENCE`` or ``KALMAN``
    smoothing
        (B,) the backward difference's low-pass factor ``a`` (0 = raw difference)
    kalman_row
        (B,) the row of the Kalman matrices a run uses (-1 = none)
    kalman_F
        (G, 3, 3) transition matrices (zero-padded for 2 states)
    kalman_gain
        (G, n, 3) gain sequences (zero-padded)
    kalman_dim
        (B,) state dimension (2 or 3)
    kalman_B
        (B, 3) input vectors
    kalman_state
        (B, 3) initial states
    owners
        (estimator, first run, end run) to receive the final state after a compiled run
    """

    kind: np.ndarray
    smoothing: np.ndarray
    kalman_row: np.ndarray
    kalman_F: np.ndarray
    kalman_gain: np.ndarray
    kalman_dim: np.ndarray
    kalman_B: np.ndarray
    kalman_state: np.ndarray
    owners: list

    @classmethod
    def uniform(cls, batch: int, kind: int, n: int = 1) -> "EstimatorTable":
        """A table of ``batch`` runs of one ``kind`` without Kalman rows (``TRUE_STATE`` or ``BACKWARD_DIFFERENCE``)."""
        return cls(np.full(batch, kind, dtype=np.int64), np.zeros(batch), np.full(batch, -1, dtype=np.int64),
                   np.zeros((1, 3, 3)), np.zeros((1, n, 3)), np.full(batch, 2, dtype=np.int64),
                   np.zeros((batch, 3)), np.zeros((batch, 3)), [])

    @property
    def batch(self) -> int:
        """The number of runs (rows)."""
        return self.kind.shape[0]

    @staticmethod
    def concatenate(tables) -> "EstimatorTable":
        """The tables of consecutive groups of runs as one table (Kalman rows renumbered, gains zero-padded)."""
        tables = list(tables)
        n = max(t.kalman_gain.shape[1] for t in tables)
        rows, offset, start, owners = [], 0, 0, []
        gains, Fs = [], []
        for t in tables:
            row = t.kalman_row.copy()
            row[row >= 0] += offset
            rows.append(row)
            gain = np.zeros((t.kalman_gain.shape[0], n, 3))
            gain[:, :t.kalman_gain.shape[1]] = t.kalman_gain
            gains.append(gain)
            Fs.append(t.kalman_F)
            offset += t.kalman_F.shape[0]
            owners.extend((e, a + start, b + start) for e, a, b in t.owners)
            start += t.batch
        cat = lambda name: np.concatenate([getattr(t, name) for t in tables])  # noqa: E731
        return EstimatorTable(cat("kind"), cat("smoothing"), np.concatenate(rows), np.concatenate(Fs),
                              np.concatenate(gains), cat("kalman_dim"), cat("kalman_B"), cat("kalman_state"), owners)


class StateEstimator(abc.ABC):
    """Estimates ``(position, velocity)`` of a batch of runs from sampled position measurements."""

    def estimator_table(self, n: int) -> EstimatorTable | None:
        """The compiled form after ``reset`` for a record of ``n`` samples (None: Python loop only)."""
        return None

    def finish_compiled(self, state: np.ndarray) -> None:
        """Receive the final per-run state (B, 3) of a compiled run (so the object reads as after a Python run)."""

    @abc.abstractmethod
    def reset(self, batch: int, period: float, x0) -> None:
        """Start ``batch`` runs sampled every ``period`` seconds, at rest at ``x0`` (scalar or ``(batch,)``) [m]."""

    @abc.abstractmethod
    def update(self, measured_position, applied_force) -> tuple[np.ndarray, np.ndarray]:
        """Take the sample at ``t_k``; return ``(position_estimate, velocity_estimate)``, each ``(B,)``.

        ``measured_position`` [m] is the sample at ``t_k``; ``applied_force`` [N]
        is the force held over ``[t_{k-1}, t_k)`` (what the controller knows it
        applied: the commanded force, not the unknown disturbance).
        """


def _batch_vector(name: str, value, batch: int) -> np.ndarray:
    arr = as_finite_array(name, value)
    if arr.ndim == 0:
        return np.full(batch, float(arr))
    if arr.shape != (batch,):
        raise ValueError(f"{name} must be a scalar or have shape ({batch},), got {arr.shape}")
    return arr.copy()


def _sample(name: str, value, batch: int) -> np.ndarray:
    arr = as_finite_array(name, value)
    if arr.shape != (batch,):
        raise ValueError(f"{name} must have shape ({batch},), got {arr.shape}")
    return arr


class _Started:
    """Guards ``update`` before ``reset``."""

    batch: int | None = None

    def _check_started(self) -> int:
        if self.batch is None:
            raise ValueError(f"{type(self).__name__}.update called before reset")
        return self.batch


class BackwardDifference(_Started, StateEstimator):
    """Velocity as the backward difference of the measured position.

    ``v_raw_k = (y_k - y_{k-1}) / T``. With ``cutoff`` [Hz] the raw difference
    goes through a first-order low-pass, discretised exactly for a signal held
    over each period: ``v_k = a*v_{k-1} + (1 - a)*v_raw_k``, ``a = exp(-2*pi*cutoff*T)``
    (unit DC gain; white input of variance ``s^2`` leaves with ``s^2*(1-a)/(1+a)``).
    The position estimate is the measurement itself. The first sample has no
    predecessor: its velocity is 0 (the runs start at rest).
    """

    def __init__(self, cutoff: float | None = None):
        self.cutoff = None if cutoff is None else positive("cutoff", cutoff)

    def reset(self, batch: int, period: float, x0) -> None:
        self.batch = positive_int("batch", batch)
        self.period = positive("period", period)
        if self.cutoff is not None and self.cutoff >= 0.5 / self.period:
            raise ValueError(f"cutoff must be below the Nyquist frequency {0.5 / self.period} Hz (period "
                             f"{self.period} s), got {self.cutoff}")
        self.smoothing = 0.0 if self.cutoff is None else float(np.exp(-2.0 * np.pi * self.cutoff * self.period))
        _batch_vector("x0", x0, self.batch)
        self._previous = None
        self._velocity = np.zeros(self.batch)

    def update(self, measured_position, applied_force):
        batch = self._check_started()
        y = _sample("measured_position", measured_position, batch).copy()
        _sample("applied_force", applied_force, batch)
        raw = np.zeros(batch) if self._previous is None else (y - self._previous) / self.period
        self._velocity = self.smoothing * self._velocity + (1.0 - self.smoothing) * raw
        self._previous = y
        return y.copy(), self._velocity.copy()

    def estimator_table(self, n):
        if type(self).update is not BackwardDifference.update or self.batch is None:
            return None
        table = EstimatorTable.uniform(self.batch, BACKWARD_DIFFERENCE)
        table.smoothing[:] = self.smoothing
        table.owners.append((self, 0, self.batch))
        return table

    def finish_compiled(self, state):
        self._previous = state[:, 0].copy()
        self._velocity = state[:, 1].copy()


def mass_transition(period: float, mass) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``m*xdd = u`` with state ``(x, v)``.

    ``F = [[1, T], [0, 1]]`` and ``B = [[T^2/(2m)], [T/m]]`` (exact for a force
    held constant over the period). ``mass`` scalar -> ``B`` of shape (2, 1);
    ``mass`` of shape (R,) -> ``B`` of shape (R, 2, 1).
    """
    period = positive("period", period)
    mass = as_finite_array("mass", mass)
    if np.any(mass <= 0):
        raise ValueError(f"mass must be > 0, got {mass}")
    F = np.array([[1.0, period], [0.0, 1.0]])
    B = np.stack([period ** 2 / (2.0 * mass), period / mass], axis=-1)[..., None]
    return F, B


@numba.njit(cache=True)
def _product(A, B, transpose_b, C):
    """``A @ B`` (or ``A @ B.T``) plus ``C``, summed in a fixed order."""
    n = A.shape[0]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for m in range(n):
                acc += A[i, m] * (B[j, m] if transpose_b else B[m, j])
            out[i, j] = acc + C[i, j]
    return out


@numba.njit(cache=True)
def covariance_step(P, F, Q, R):
    """One predict + update of the covariance with ``H = [1, 0, ...]``: returns ``(P_posterior, K)``.

    ``P- = F P F' + Q``, ``K = P- H' / (H P- H' + R)``, Joseph form
    ``P = (I - K H) P- (I - K H)' + K R K'`` (the arithmetic of filterpy's
    ``KalmanFilter``, written out for the scalar measurement). The recursion
    does not depend on the data, so one serves every run of a batch.
    """
    n = P.shape[0]
    zero = np.zeros((n, n))
    prior = _product(_product(F, P, False, zero), F, True, Q)
    S = prior[0, 0] + R
    K = np.empty(n)
    for i in range(n):
        K[i] = prior[i, 0] / S
    A = np.eye(n)            # I - K H
    for i in range(n):
        A[i, 0] -= K[i]
    KRK = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            KRK[i, j] = K[i] * R * K[j]
    return _product(_product(A, prior, False, zero), A, True, KRK), K


@numba.njit(cache=True)
def gain_sequence(P0, F, Q, R, n):
    """The Kalman gains ``K_0 .. K_{n-1}`` (n, dim) of :func:`covariance_step` from ``P0``; also the last ``P``."""
    gains = np.empty((n, P0.shape[0]))
    P = P0.copy()
    for k in range(n):
        P, K = covariance_step(P, F, Q, R)
        gains[k] = K
    return gains, P


def predict_state(state, F, B, u) -> np.ndarray:
    """``z = F z + B u`` per run, summed in a fixed order (the compiled loop sums in the same order)."""
    out = np.empty_like(state)
    for i in range(state.shape[1]):
        acc = F[i, 0] * state[:, 0]
        for j in range(1, state.shape[1]):
            acc = acc + F[i, j] * state[:, j]
        out[:, i] = acc + B[:, i] * u
    return out


class KalmanVelocity(_Started, StateEstimator):
    """Kalman filter of the mass driven by the known applied force, vectorised over the batch.

    Model (per run): ``z_{k+1} = F z_k + B u_k + w_k``, ``y_k = H z_k + n_k``.

    - Default (``unmodelled_force_state=False``, ``dim_x=2``): ``z = (x, v)``,
      ``F, B`` from :func:`mass_transition` (zero-order hold), ``H = [1, 0]``.
    - ``unmodelled_force_state=True`` (``dim_x=3``): ``z = (x, v, a_d)`` with
      ``a_d`` the acceleration of the force the filter does not know
      (friction, disturbance), a random walk: ``F = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]]``,
      ``B = [T^2/(2m), T/m, 0]``. The filter then also estimates that force
      (:attr:`unmodelled_force`, ``m*a_d``), which removes the bias a 2-state
      filter suffers when friction is large and not in its model.

    Noise rules (stated once; the process noise is designed with filterpy's
    ``Q_discrete_white_noise``):

    - 2 states: the unmodelled force, standard deviation ``unmodelled_force_std``
      [N], is a piecewise-constant white acceleration of variance
      ``(unmodelled_force_std/m)^2``: ``Q = Q_discrete_white_noise(dim=2, dt=T, var=that)``
      ``= var*[[T^4/4, T^3/2], [T^3/2, T^2]]``.
    - 3 states: ``a_d`` wanders by ``unmodelled_force_std/m`` over
      ``force_correlation_time`` ``tau``: per-period increment variance
      ``(unmodelled_force_std/m)^2 * T/tau``, ``Q = Q_discrete_white_noise(dim=3, dt=T, var=that)``.
    - Measurement noise ``R = position_noise_std^2 + resolution^2/12`` (Gaussian
      noise plus the uniform quantisation error).
    - Initial state ``(x0, 0[, 0])`` with ``P0 = diag(R, initial_velocity_std^2[, (unmodelled_force_std/m)^2])``.
    - With a per-run mass the smallest mass (largest acceleration) sets the shared ``Q`` and ``P0``.

    Each ``update`` predicts with the force of the previous period, then
    corrects with ``y_k``, and returns the posterior position and velocity.
    ``F, H, Q, R`` are shared by the runs, so the covariance and gain do not
    depend on the data: one covariance recursion (:func:`covariance_step`)
    serves the whole batch, and the compiled loop uses its gain sequence.
    The filter is tested against filterpy's ``KalmanFilter`` run per run.
    """

    def __init__(self, mass, position_noise_std: float, resolution: float, unmodelled_force_std: float,
                 initial_velocity_std: float = 0.01, unmodelled_force_state: bool = False,
                 force_correlation_time: float = 0.1):
        mass = np.atleast_1d(as_finite_array("mass", mass))
        if mass.ndim != 1 or np.any(mass <= 0):
            raise ValueError(f"mass must be > 0 (scalar or one per run), got {mass}")
        self.mass = mass
        self.position_noise_std = nonnegative("position_noise_std", position_noise_std)
        self.resolution = nonnegative("resolution", resolution)
        self.unmodelled_force_std = positive("unmodelled_force_std", unmodelled_force_std)
        self.initial_velocity_std = nonnegative("initial_velocity_std", initial_velocity_std)
        self.unmodelled_force_state = boolean("unmodelled_force_state", unmodelled_force_state)
        self.force_correlation_time = positive("force_correlation_time", force_correlation_time)
        self.dim_x = 3 if self.unmodelled_force_state else 2

    @classmethod
    def from_noise(cls, noise, mass, unmodelled_force_state: bool = False) -> "KalmanVelocity":
        """Build from a :class:`frictionlib.disturbances.NoiseParams` (the stored levels and rule constants)."""
        instance("noise", noise, NoiseParams)
        return cls(mass, noise.position_noise_std, noise.encoder_resolution, noise.kalman_unmodelled_force_std,
                   noise.kalman_initial_velocity_std, unmodelled_force_state,
                   noise.kalman_force_correlation_time)

    @property
    def measurement_variance(self) -> float:
        """``R`` [m^2]."""
        return self.position_noise_std ** 2 + self.resolution ** 2 / 12.0

    @property
    def acceleration_variance(self) -> float:
        """Variance [m^2/s^4] of the unmodelled acceleration, ``(unmodelled_force_std / min(m))^2``."""
        return (self.unmodelled_force_std / float(np.min(self.mass))) ** 2

    def _matrices(self, batch: int):
        T = self.period
        F2, B2 = mass_transition(T, self.mass)
        B2 = np.broadcast_to(B2, (batch, 2, 1))
        if not self.unmodelled_force_state:
            Q = Q_discrete_white_noise(dim=2, dt=T, var=self.acceleration_variance)
            return F2, B2[:, :, 0].copy(), Q, np.diag([self.measurement_variance, self.initial_velocity_std ** 2])
        F = np.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
        B = np.concatenate([B2[:, :, 0], np.zeros((batch, 1))], axis=1)
        Q = Q_discrete_white_noise(dim=3, dt=T, var=self.acceleration_variance * T / self.force_correlation_time)
        P0 = np.diag([self.measurement_variance, self.initial_velocity_std ** 2, self.acceleration_variance])
        return F, B, Q, P0

    def reset(self, batch: int, period: float, x0) -> None:
        self.batch = positive_int("batch", batch)
        self.period = positive("period", period)
        if self.mass.shape[0] not in (1, self.batch):
            raise ValueError(f"mass has {self.mass.shape[0]} values; batch must be 1 or that, got {self.batch}")
        x0 = _batch_vector("x0", x0, self.batch)
        self.F, self.B, self.Q, self.P0 = self._matrices(self.batch)   # B: (batch, dim_x)
        self.H = np.zeros((1, self.dim_x))
        self.H[0, 0] = 1.0
        self.R = np.array([[self.measurement_variance]])
        self.state = np.zeros((self.batch, self.dim_x))
        self.state[:, 0] = x0
        self.P = self.P0.copy()
        self.gain = None

    @property
    def covariance(self) -> np.ndarray:
        """Posterior covariance ``(dim_x, dim_x)``, shared by all runs."""
        return self.P.copy()

    @property
    def posterior(self) -> np.ndarray:
        """Posterior state ``(B, dim_x)``."""
        return self.state.copy()

    @property
    def unmodelled_force(self) -> np.ndarray:
        """Estimated unmodelled force ``m*a_d`` [N] per run (3-state filter only)."""
        if not self.unmodelled_force_state:
            raise ValueError("unmodelled_force needs unmodelled_force_state=True")
        mass = np.broadcast_to(self.mass, (self._check_started(),))
        return mass * self.posterior[:, 2]

    def update(self, measured_position, applied_force):
        batch = self._check_started()
        y = _sample("measured_position", measured_position, batch)
        u = _sample("applied_force", applied_force, batch)
        predicted = predict_state(self.state, self.F, self.B, u)
        self.P, K = covariance_step(self.P, self.F, self.Q, self.R[0, 0])
        residual = y - predicted[:, 0]
        self.state = predicted + residual[:, None] * K[None, :]
        self.gain = K[:, None]
        return self.state[:, 0].copy(), self.state[:, 1].copy()

    def estimator_table(self, n):
        if type(self).update is not KalmanVelocity.update or self.batch is None:
            return None
        d = self.dim_x
        table = EstimatorTable.uniform(self.batch, KALMAN, n)
        table.kalman_row[:] = 0
        table.kalman_dim[:] = d
        table.kalman_F[0, :d, :d] = self.F
        table.kalman_gain[0, :, :d], self._compiled_covariance = gain_sequence(
            self.P, np.ascontiguousarray(self.F), self.Q, self.R[0, 0], n)
        table.kalman_B[:, :d] = self.B
        table.kalman_state[:, :d] = self.state
        table.owners.append((self, 0, self.batch))
        return table

    def finish_compiled(self, state):
        self.state = state[:, :self.dim_x].copy()
        self.P = self._compiled_covariance


def estimate_record(estimator: StateEstimator, measured_position, applied_force, period: float, x0=None):
    """Run an estimator over recorded samples (offline); returns ``(position, velocity)`` estimates, each ``(B, n)``.

    ``measured_position[:, k]`` is the sample at ``t_k``; ``applied_force[:, k]``
    is the force held over ``[t_k, t_{k+1})`` (the simulator's convention), so
    update ``k`` receives ``applied_force[:, k-1]`` (0 before the first sample).
    ``x0`` defaults to the first measurement.
    """
    instance("estimator", estimator, StateEstimator)
    y = as_finite_array("measured_position", measured_position)
    u = as_finite_array("applied_force", applied_force)
    if y.ndim == 1:
        y, u = y[None, :], np.atleast_2d(u)
    if y.ndim != 2 or u.shape != y.shape or y.shape[1] == 0:
        raise ValueError(f"measured_position {np.shape(measured_position)} and applied_force "
                         f"{np.shape(applied_force)} must have one shape (B, n) with n >= 1")
    batch, n = y.shape
    estimator.reset(batch, period, y[:, 0] if x0 is None else x0)
    position = np.empty((batch, n))
    velocity = np.empty((batch, n))
    previous_force = np.zeros(batch)
    for k in range(n):
        position[:, k], velocity[:, k] = estimator.update(y[:, k], previous_force)
        previous_force = u[:, k]
    return position, velocity


class StackedEstimator(StateEstimator):
    """Several estimators side by side in one batch (runs ``[a_i, a_i + sizes[i])`` to estimator ``i``)."""

    def __init__(self, estimators, sizes):
        from .controllers.stacked import group_sizes

        estimators = tuple(estimators)
        if not estimators or not all(isinstance(e, StateEstimator) for e in estimators):
            raise ValueError("estimators must be a non-empty sequence of StateEstimator")
        self.estimators = estimators
        self.sizes = group_sizes("sizes", sizes, len(estimators))
        self.batch = None

    def _bounds(self):
        from .controllers.stacked import run_bounds

        return run_bounds(self.sizes)

    def reset(self, batch, period, x0):
        batch = positive_int("batch", batch)
        if batch != sum(self.sizes):
            raise ValueError(f"StackedEstimator holds {sum(self.sizes)} runs, batch is {batch}")
        x0 = np.broadcast_to(as_finite_array("x0", x0), (batch,))
        for estimator, (a, b) in zip(self.estimators, self._bounds()):
            estimator.reset(b - a, period, x0[a:b].copy())
        self.batch = batch

    def update(self, measured_position, applied_force):
        if self.batch is None:
            raise ValueError("StackedEstimator.update called before reset")
        y = np.asarray(measured_position, dtype=float)
        u = np.asarray(applied_force, dtype=float)
        position, velocity = np.empty(self.batch), np.empty(self.batch)
        for estimator, (a, b) in zip(self.estimators, self._bounds()):
            position[a:b], velocity[a:b] = estimator.update(y[a:b], u[a:b])
        return position, velocity

    def estimator_table(self, n):
        if type(self).update is not StackedEstimator.update or self.batch is None:
            return None
        tables = [e.estimator_table(n) for e in self.estimators]
        return None if any(t is None for t in tables) else EstimatorTable.concatenate(tables)
