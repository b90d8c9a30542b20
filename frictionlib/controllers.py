"""Digital controllers behind one interface: measured state and reference in, force out.

Every controller follows :class:`Controller`::

    controller.reset(batch, reference)            # allocate per-run state
    u = controller(k, position, velocity, reference)

``k`` is the control-step index, ``position`` and ``velocity`` are the state
the controller sees (measured or estimated, shape ``(B,)``), and the returned
force ``u`` (shape ``(B,)``) is held over the next control period (zero-order
hold, applied by :func:`frictionlib.simulate.simulate`).

Parameters are frozen dataclasses (:class:`~frictionlib.params.ParameterSet`)
stored in ``data/controllers.json``. Gains may be scalars or 1-D arrays of
length ``B``, so one batched simulation sweeps gains.

Controllers
-----------
:class:`PD`
    ``u = Kp*(x_d - x) + Kd*(xdot_d - xdot)``. :func:`P` is the PD with
    ``Kd = 0``: on a mass whose only damping is a small viscous term, a pure
    P loop sampled with a zero-order hold is at best marginally stable (the
    hold adds phase lag), which is why both exist.
:class:`PFeedforward`
    The P (or PD) part plus the inverse model ``m*xddot_d + f_hat``, with
    ``f_hat`` from a friction model (e.g. the identified GMS) driven by the
    reference motion (see the class docstring for the stepping).
:class:`SlidingMode`
    The corrected law of the seed paper (Slotine & Li, ch. 7): with
    ``e = x - x_d``, ``s = edot + lambda*e``,
    ``u = m*(xddot_d - lambda*edot) + f_hat(v) - K(v)*switch(s)``,
    ``f_hat(v) = F_s*sign(v)`` for ``|v| >= v1`` else 0,
    ``K(v) = Delta_f(v) + m*eta`` with ``Delta_f = f_p`` (``|v| >= v1``) or
    ``f_s`` (``|v| < v1``); ``switch = sign`` or ``sat(s/Phi)`` with a
    boundary layer ``Phi``.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass, fields

import numpy as np

from .friction.base import FrictionModel
from .params import ParameterSet
from .references import Reference
from .validation import as_finite_array, positive_int

CONTROLLERS_FILE = "controllers.json"


# --------------------------------------------------------------------------------------------
# parameter handling: scalars or 1-D arrays (one value per run)
# --------------------------------------------------------------------------------------------

def _gain(name: str, value, symbol: str | None = None, strictly_positive: bool = False):
    """A scalar (returned as float) or a 1-D array (read-only float array), >= 0 (or > 0)."""
    label = f"{name} ({symbol})" if symbol else name
    arr = as_finite_array(label, value)
    if arr.ndim > 1:
        raise ValueError(f"{label} must be a scalar or a 1-D array (one value per run), got shape {arr.shape}")
    if arr.ndim == 1 and arr.shape[0] == 0:
        raise ValueError(f"{label} must not be empty")
    if strictly_positive and np.any(arr <= 0):
        raise ValueError(f"{label} must be > 0, got {value!r}")
    if np.any(arr < 0):
        raise ValueError(f"{label} must be >= 0, got {value!r}")
    if arr.ndim == 0:
        return float(arr)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _param_rows(params) -> int:
    """1 if every field is scalar, else the common length of the array fields (checked)."""
    lengths = {f.name: np.shape(getattr(params, f.name))[0] for f in fields(params)
               if isinstance(getattr(params, f.name), np.ndarray)}
    if not lengths:
        return 1
    if len(set(lengths.values())) > 1:
        raise ValueError(f"{type(params).__name__}: per-run parameter arrays have different lengths {lengths}")
    return next(iter(lengths.values()))


@dataclass(frozen=True, eq=False)
class PDParams(ParameterSet):
    """PD gains: ``proportional_gain`` Kp [N/m], ``derivative_gain`` Kd [N s/m] (0 = pure P)."""

    proportional_gain: object
    derivative_gain: object = 0.0

    def __post_init__(self):
        object.__setattr__(self, "proportional_gain", _gain("proportional_gain", self.proportional_gain, "Kp"))
        object.__setattr__(self, "derivative_gain", _gain("derivative_gain", self.derivative_gain, "Kd"))
        _param_rows(self)


@dataclass(frozen=True, eq=False)
class PFeedforwardParams(ParameterSet):
    """P/PD part plus inverse-model feedforward.

    proportional_gain : Kp [N/m]
    derivative_gain : Kd [N s/m] (0 = the paper's P + feedforward)
    mass : model mass used in the inertia term ``m*xddot_d`` [kg]
    friction_substeps : sub-steps per control period over which the friction
        estimate is advanced along the reference
    """

    proportional_gain: object
    derivative_gain: object = 0.0
    mass: object = 1.0
    friction_substeps: int = 10

    def __post_init__(self):
        object.__setattr__(self, "proportional_gain", _gain("proportional_gain", self.proportional_gain, "Kp"))
        object.__setattr__(self, "derivative_gain", _gain("derivative_gain", self.derivative_gain, "Kd"))
        object.__setattr__(self, "mass", _gain("mass", self.mass, "m", strictly_positive=True))
        object.__setattr__(self, "friction_substeps", positive_int("friction_substeps", self.friction_substeps))
        _param_rows(self)


REGIME_VELOCITIES = ("measured", "reference")


@dataclass(frozen=True, eq=False)
class SlidingModeParams(ParameterSet):
    """Sliding-mode controller variables (symbols of the seed paper in brackets).

    mass : model mass [kg] (m)
    bandwidth : slope of the sliding surface ``s = edot + lambda*e`` [1/s] (lambda)
    reaching_rate : ``s*sdot <= -eta*|s|`` outside the layer [m/s^2] (eta)
    static_friction : friction estimate level in sliding [N] (F_s)
    presliding_uncertainty : uncertainty band for ``|v| < v1`` [N] (f_s)
    sliding_uncertainty : uncertainty band for ``|v| >= v1`` [N] (f_p)
    presliding_velocity : presliding regime limit [m/s] (v1)
    boundary_layer : ``Phi`` [m/s] of ``sat(s/Phi)``; ``None`` = ``sign(s)``
    regime_velocity : which velocity decides the regime and the sign of
        ``f_hat``: ``"measured"`` (the velocity the controller receives, as in
        the paper's eq. 19) or ``"reference"`` (``xdot_d``)
    """

    mass: object
    bandwidth: object
    reaching_rate: object
    static_friction: object
    presliding_uncertainty: object
    sliding_uncertainty: object
    presliding_velocity: object
    boundary_layer: object = None
    regime_velocity: str = "measured"

    def __post_init__(self):
        spec = [("mass", "m", True), ("bandwidth", "lambda", True), ("reaching_rate", "eta", True),
                ("static_friction", "F_s", False), ("presliding_uncertainty", "f_s", False),
                ("sliding_uncertainty", "f_p", False), ("presliding_velocity", "v1", False)]
        for name, symbol, strict in spec:
            object.__setattr__(self, name, _gain(name, getattr(self, name), symbol, strictly_positive=strict))
        if self.boundary_layer is not None:
            object.__setattr__(self, "boundary_layer",
                               _gain("boundary_layer", self.boundary_layer, "Phi", strictly_positive=True))
        if self.regime_velocity not in REGIME_VELOCITIES:
            raise ValueError(f"regime_velocity must be one of {REGIME_VELOCITIES}, got {self.regime_velocity!r}")
        _param_rows(self)


# --------------------------------------------------------------------------------------------
# the interface
# --------------------------------------------------------------------------------------------

class Controller(abc.ABC):
    """Digital controller: ``reset(batch, reference)``, then ``u = controller(k, x, v, reference)`` per period."""

    #: last sliding variable s (B,) for sliding-mode controllers, None otherwise
    sliding_variable: np.ndarray | None = None

    def __init__(self, params):
        self.params = params
        #: number of per-run parameter rows (1 = shared by any batch)
        self.n_param_rows = _param_rows(params)
        self._batch = None

    def reset(self, batch: int, reference: Reference) -> None:
        """Prepare for ``batch`` runs following ``reference`` (which must hold 1 or ``batch`` runs)."""
        batch = positive_int("batch", batch)
        if self.n_param_rows not in (1, batch):
            raise ValueError(f"{type(self).__name__} holds {self.n_param_rows} parameter rows; "
                             f"batch must be 1 or {self.n_param_rows}, got {batch}")
        if not isinstance(reference, Reference):
            raise ValueError(f"reference must be a Reference, got {type(reference).__name__}")
        if reference.batch not in (1, batch):
            raise ValueError(f"reference holds {reference.batch} runs, batch is {batch}")
        self._batch = batch

    def __call__(self, k: int, position, velocity, reference: Reference) -> np.ndarray:
        if self._batch is None:
            raise RuntimeError(f"{type(self).__name__}.reset(batch, reference) must be called first")
        x = np.asarray(position, dtype=float)
        v = np.asarray(velocity, dtype=float)
        if x.shape != (self._batch,) or v.shape != (self._batch,):
            raise ValueError(f"position {x.shape} and velocity {v.shape} must have shape ({self._batch},)")
        return self._control(int(k), x, v, reference)

    @abc.abstractmethod
    def _control(self, k: int, x: np.ndarray, v: np.ndarray, reference: Reference) -> np.ndarray:
        """The control law for step ``k`` (inputs checked)."""


class PD(Controller):
    """``u = Kp*(x_d - x) + Kd*(xdot_d - xdot)`` (``Kd = 0``: pure P)."""

    def __init__(self, params: PDParams):
        if not isinstance(params, PDParams):
            raise ValueError(f"params must be PDParams, got {type(params).__name__}")
        super().__init__(params)

    def _control(self, k, x, v, reference):
        p = self.params
        return (p.proportional_gain * (reference.position[:, k] - x)
                + p.derivative_gain * (reference.velocity[:, k] - v))


def P(proportional_gain) -> PD:
    """The proportional controller ``u = Kp*(x_d - x)``: a :class:`PD` with ``Kd = 0``."""
    return PD(PDParams(proportional_gain, 0.0))


class PFeedforward(Controller):
    """P (or PD) feedback plus the inverse model of the mass and its friction, driven by the reference.

    ``u[k] = Kp*(x_d - x) + Kd*(xdot_d - xdot) + m*abar_d[k] + fbar[k]``

    The feedforward for the hold interval ``[t_k, t_k+1]`` uses the reference
    over that interval (the reference is known in advance):

    - inertia: ``abar_d[k] = (xdot_d[k+1] - xdot_d[k]) / T``, the mean of
      ``xddot_d`` over the interval (for the filtered random reference it is
      exactly the trapezoidal mean of the sampled accelerations); on the last
      sample ``xddot_d[k]``.
    - friction: the estimate model is driven along the reference with
      ``friction_substeps`` steps per control period (positions interpolated
      by cubic Hermite interpolation of ``x_d`` and ``xdot_d``; the model's
      own compiled :meth:`~frictionlib.friction.FrictionModel.drive`), and
      ``fbar[k]`` is the mean of the model force at the start of each
      sub-step of the interval -- the force a plant integrated with the same
      sub-step would feel if it followed the reference exactly.

    Because the estimate depends only on the reference, it is computed once
    in :meth:`reset` for the whole record (compiled, batched). With
    ``friction_estimate=None`` only the inertia term is fed forward.
    """

    def __init__(self, params: PFeedforwardParams, friction_estimate: FrictionModel | None):
        if not isinstance(params, PFeedforwardParams):
            raise ValueError(f"params must be PFeedforwardParams, got {type(params).__name__}")
        if friction_estimate is not None and not isinstance(friction_estimate, FrictionModel):
            raise ValueError(f"friction_estimate must be a FrictionModel or None, "
                             f"got {type(friction_estimate).__name__}")
        super().__init__(params)
        self.friction_estimate = friction_estimate
        self.feedforward: np.ndarray | None = None  #: (B, n) feedforward force after reset
        self.friction_feedforward: np.ndarray | None = None  #: (B, n) friction part of it

    def reset(self, batch, reference):
        super().reset(batch, reference)
        ref = reference.broadcast(batch)
        T = ref.period
        accel = np.empty_like(ref.acceleration)
        accel[:, :-1] = np.diff(ref.velocity, axis=1) / T
        accel[:, -1] = ref.acceleration[:, -1]
        friction = np.zeros_like(accel)
        if self.friction_estimate is not None:
            self.friction_estimate.check_batch(batch)
            n_sub = self.params.friction_substeps
            fine = hermite_upsample(ref.position, ref.velocity, T, n_sub)
            forces = self.friction_estimate.drive(fine, T / n_sub)
            # mean of the force at the start of each sub-step of interval k: samples k*N .. k*N+N-1
            friction[:, :-1] = forces[:, :-1].reshape(batch, -1, n_sub).mean(axis=2)
            friction[:, -1] = forces[:, -1]
        self.friction_feedforward = friction
        self.feedforward = self.params.mass * accel + friction

    def _control(self, k, x, v, reference):
        p = self.params
        feedback = (p.proportional_gain * (reference.position[:, k] - x)
                    + p.derivative_gain * (reference.velocity[:, k] - v))
        return feedback + self.feedforward[:, k]


def hermite_upsample(position, velocity, period: float, n_sub: int) -> np.ndarray:
    """Cubic Hermite interpolation of samples ``(x, v)`` (B, n) onto ``n_sub`` points per period.

    Returns ``(B, (n-1)*n_sub + 1)`` positions; every ``n_sub``-th point is a sample.
    """
    x = np.asarray(position, dtype=float)
    v = np.asarray(velocity, dtype=float)
    tau = np.arange(n_sub) / n_sub
    h00 = 2 * tau ** 3 - 3 * tau ** 2 + 1
    h10 = tau ** 3 - 2 * tau ** 2 + tau
    h01 = -2 * tau ** 3 + 3 * tau ** 2
    h11 = tau ** 3 - tau ** 2
    x0, x1 = x[:, :-1, None], x[:, 1:, None]
    v0, v1 = v[:, :-1, None] * period, v[:, 1:, None] * period
    fine = h00 * x0 + h10 * v0 + h01 * x1 + h11 * v1
    return np.concatenate([fine.reshape(x.shape[0], -1), x[:, -1:]], axis=1)


class SlidingMode(Controller):
    """Sliding-mode control with the paper's switched friction estimate and uncertainty band.

    ``e = x - x_d``, ``s = edot + lambda*e``,
    ``u = m*(xddot_d - lambda*edot) + f_hat(w) - K(w)*switch(s)``, where
    ``w`` is the regime velocity (``params.regime_velocity``: the velocity
    the controller receives, or the reference velocity),
    ``f_hat(w) = F_s*sign(w)`` if ``|w| >= v1`` else 0,
    ``K(w) = Delta_f(w) + m*eta``, ``Delta_f = f_p`` if ``|w| >= v1`` else ``f_s``,
    ``switch(s) = sign(s)``, or ``clip(s/Phi, -1, 1)`` with a boundary layer.

    With ``|f - f_hat| <= Delta_f`` this gives ``s*sdot <= -eta*|s|`` in
    continuous time (Slotine & Li): ``s`` reaches 0 (or the layer) within
    ``|s(0)|/eta``. After every call, :attr:`sliding_variable` holds ``s`` (B,).
    """

    def __init__(self, params: SlidingModeParams):
        if not isinstance(params, SlidingModeParams):
            raise ValueError(f"params must be SlidingModeParams, got {type(params).__name__}")
        super().__init__(params)
        self.sliding_variable = None

    def reset(self, batch, reference):
        super().reset(batch, reference)
        self.sliding_variable = np.full(batch, np.nan)

    def _control(self, k, x, v, reference):
        p = self.params
        e = x - reference.position[:, k]
        edot = v - reference.velocity[:, k]
        s = edot + p.bandwidth * e
        w = v if p.regime_velocity == "measured" else np.broadcast_to(reference.velocity[:, k], v.shape)
        sliding = np.abs(w) >= p.presliding_velocity
        friction_estimate = np.where(sliding, p.static_friction * np.sign(w), 0.0)
        gain = np.where(sliding, p.sliding_uncertainty, p.presliding_uncertainty) + p.mass * p.reaching_rate
        if p.boundary_layer is None:
            switch = np.sign(s)
        else:
            switch = np.clip(s / p.boundary_layer, -1.0, 1.0)
        self.sliding_variable = s
        return (p.mass * (reference.acceleration[:, k] - p.bandwidth * edot)
                + friction_estimate - gain * switch)


def load_parameters(key: str, name: str = CONTROLLERS_FILE):
    """The parameter set stored under ``key`` in ``data/<name>`` (class from its ``"type"``).

    ``name`` defaults to ``controllers.json``; the tuned sets of chapter 3 are in
    ``controllers_tuned.json`` (same format).
    """
    import json

    from .params import data_path

    with open(data_path(name)) as fh:
        entries = json.load(fh)
    if key not in entries or not isinstance(entries[key], dict):
        raise ValueError(f"{name} has no parameter set {key!r}")
    entry = dict(entries[key])
    kind = entry.pop("type", None)
    classes = {"PD": PDParams, "PFeedforward": PFeedforwardParams, "SlidingMode": SlidingModeParams}
    if kind not in classes:
        raise ValueError(f"{name} entry {key!r}: type must be one of {sorted(classes)}, got {kind!r}")
    return classes[kind].from_dict(entry)


def load_parameter_sets(path) -> dict:
    """Every parameter set of a controllers file (``{name: ParameterSet}``), class from each entry's ``"type"``."""
    from pathlib import Path

    from .params import read_json

    path = Path(path)
    entries = read_json(path)
    if not isinstance(entries, dict):
        raise ValueError(f"{path}: expected a JSON object of parameter sets")
    classes = {"PD": PDParams, "PFeedforward": PFeedforwardParams, "SlidingMode": SlidingModeParams}
    out = {}
    for key, entry in entries.items():
        if key == "description":
            continue
        if not isinstance(entry, dict):
            raise ValueError(f"{path}: entry {key!r} must be a JSON object")
        entry = dict(entry)
        kind = entry.pop("type", None)
        if kind not in classes:
            raise ValueError(f"{path}: entry {key!r}: type must be one of {sorted(classes)}, got {kind!r}")
        out[key] = classes[kind].from_dict(entry, source=f"{path.name}[{key!r}]")
    return out
