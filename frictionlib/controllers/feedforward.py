"""P (or PD) feedback plus the inverse model of the mass and its friction, driven by the reference."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.interpolate

from ..friction.base import FrictionModel
from ..params import ParameterSet
from ..validation import positive, positive_int
from .base import FC, Controller, _gain, _param_rows, register
from .pd import pd_feedback, pd_table

__all__ = ["PFeedforwardParams", "PFeedforward", "hermite_upsample"]


@dataclass(frozen=True, eq=False)
class PFeedforwardParams(ParameterSet):
    """P/PD part plus inverse-model feedforward.

    Parameters
    ----------
    proportional_gain
        Kp [N/m]
    derivative_gain
        Kd [N s/m] (0 = the paper's P + feedforward)
    mass
        model mass used in the inertia term ``m*xddot_d`` [kg]
    friction_substeps
        sub-steps per control period over which the friction
        estimate is advanced along the reference
    """

    proportional_gain: object
    derivative_gain: object = 0.0
    mass: object = field(kw_only=True)
    friction_substeps: int = 10

    def __post_init__(self):
        object.__setattr__(self, "proportional_gain", _gain("proportional_gain", self.proportional_gain, "Kp"))
        object.__setattr__(self, "derivative_gain", _gain("derivative_gain", self.derivative_gain, "Kd"))
        object.__setattr__(self, "mass", _gain("mass", self.mass, "m", strictly_positive=True))
        object.__setattr__(self, "friction_substeps", positive_int("friction_substeps", self.friction_substeps))
        _param_rows(self)


def hermite_upsample(position, velocity, period: float, n_sub: int) -> np.ndarray:
    """Cubic Hermite interpolation of samples ``(x, v)`` (B, n) onto ``n_sub`` points per period.

    ``scipy.interpolate.CubicHermiteSpline`` through the samples with their
    slopes. Returns ``(B, (n-1)*n_sub + 1)`` positions; every ``n_sub``-th
    point is a sample (exactly).
    """
    x = np.atleast_2d(np.asarray(position, dtype=float))
    v = np.atleast_2d(np.asarray(velocity, dtype=float))
    period = positive("period", period)
    n_sub = positive_int("n_sub", n_sub)
    n = x.shape[1]
    t = np.arange(n) * period
    fine_t = (np.arange((n - 1) * n_sub + 1) / n_sub) * period
    fine = scipy.interpolate.CubicHermiteSpline(t, x, v, axis=1)(fine_t)
    fine[:, ::n_sub] = x          # the samples themselves, not their last-bit re-evaluation
    return fine


@register("PFeedforward", PFeedforwardParams)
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
      by cubic Hermite interpolation of ``x_d`` and ``xdot_d``, :func:`hermite_upsample`;
      the model's own compiled :meth:`~frictionlib.friction.base.FrictionModel.drive`), and
      ``fbar[k]`` is the mean of the model force at the start of each
      sub-step of the interval -- the force a plant integrated with the same
      sub-step would feel if it followed the reference exactly.

    Because the estimate depends only on the reference, it is computed once
    in :meth:`~frictionlib.controllers.base.Controller.reset` for the whole record (compiled, batched). With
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

    @classmethod
    def from_params(cls, params, friction_estimate: FrictionModel | None = None) -> "PFeedforward":
        return cls(params, friction_estimate)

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
        # the model mass is one value or one per run
        self.feedforward = np.reshape(np.asarray(self.params.mass, dtype=float), (-1, 1)) * accel + friction

    def _control(self, k, x, v, reference):
        return pd_feedback(self.params, k, x, v, reference) + self.feedforward[:, k]

    def law_table(self):
        if not self._own_law(PFeedforward):
            return None
        table = pd_table(self.params, self._batch)
        table.feedforward = np.ascontiguousarray(self.feedforward)
        table.flags[:, FC["feedforward_row"]] = np.arange(self._batch)
        return table
