"""The two controllers the readings need beyond the library's: a feedforward on the measured motion and a
controller whose output carries a multiplicative noise.

Both are Python-only laws (:class:`~frictionlib.controllers.Controller` subclasses without a compiled form),
so :func:`frictionlib.simulate.simulate` runs them with its Python engine, the readable reference the
compiled loop is tested against.
"""
from __future__ import annotations

import numpy as np

from frictionlib.controllers import Controller, PFeedforward
from frictionlib.controllers.pd import pd_feedback
from frictionlib.validation import as_finite_array, fraction, instance

__all__ = ["MeasuredFeedforward", "MultiplicativeNoise"]


class MeasuredFeedforward(PFeedforward):
    """P (or PD) plus the inverse model, its friction estimate driven by the *measured* motion.

    ``u[k] = Kp*(x_d - x) + Kd*(xdot_d - xdot) + m*abar_d[k] + f_hat[k]``: the inertia term is the reference's
    (as in :class:`~frictionlib.controllers.PFeedforward`); ``f_hat[k]`` is the friction estimate advanced from
    the previous fed-back position to the current one in ``friction_substeps`` equal steps, with the fed-back
    velocity, so it is the estimate of the friction the plant feels now rather than the friction of the
    reference.
    """

    def reset(self, batch, reference):
        super().reset(batch, reference)
        if self.friction_estimate is None:
            raise ValueError("MeasuredFeedforward needs a friction estimate")
        self._state = self.friction_estimate.initial_state(batch)
        self._previous = None
        self.measured_friction = np.zeros((batch, reference.n_samples))  #: (B, n) the estimate it used

    def _control(self, k, x, v, reference):
        n_sub = self.params.friction_substeps
        step = reference.period / n_sub
        dx = np.zeros_like(x) if self._previous is None else (x - self._previous) / n_sub
        force = np.zeros_like(x)
        for _ in range(n_sub):
            force = self.friction_estimate.step(self._state, dx, v, step)
        self._previous = x.copy()
        self.measured_friction[:, k] = force
        inertia = self.feedforward[:, k] - self.friction_feedforward[:, k]
        return pd_feedback(self.params, k, x, v, reference) + inertia + force


class MultiplicativeNoise(Controller):
    """``u[k] * (1 + level * xi[k])``: the output of ``inner`` with a relative white error.

    inner : the controller; level : the relative standard deviation (0.05 = 5 %);
    unit_noise : (B, n) standard-normal samples, one per run and control period.
    """

    def __init__(self, inner: Controller, level: float, unit_noise):
        instance("inner", inner, Controller)
        super().__init__(inner.params)
        self.inner = inner
        self.level = fraction("level", level)
        self.unit_noise = as_finite_array("unit_noise", unit_noise, ndim=2)
        self.last_clean: np.ndarray | None = None   #: the inner controller's output of the last step

    def reset(self, batch, reference):
        super().reset(batch, reference)
        if self.unit_noise.shape != (batch, reference.n_samples):
            raise ValueError(f"unit_noise has shape {self.unit_noise.shape}, expected ({batch}, {reference.n_samples})")
        self.inner.reset(batch, reference)

    def _control(self, k, x, v, reference):
        clean = self.inner(k, x, v, reference)
        self.last_clean = clean
        self.sliding_variable = getattr(self.inner, "sliding_variable", None)
        return clean * (1.0 + self.level * self.unit_noise[:, k])
