"""Sliding-mode control with the paper's switched friction estimate and uncertainty band.

The corrected law of the seed paper (Slotine & Li, ch. 7): with
``e = x - x_d``, ``s = edot + lambda*e``,
``u = m*(xddot_d - lambda*edot) + f_hat(w) - K(w)*switch(s)``,
``f_hat(w) = F_s*sign(w)`` for ``|w| >= v1`` else 0,
``K(w) = Delta_f(w) + m*eta`` with ``Delta_f = f_p`` (``|w| >= v1``) or
``f_s`` (``|w| < v1``); ``switch = sign`` or ``sat(s/Phi)`` with a
boundary layer ``Phi``. The switched estimate and band are one method,
:meth:`SlidingModeParams.estimate_and_band`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import ParameterSet
from .base import FC, SMC_LAW, Controller, LawTable, _gain, _param_rows, register

__all__ = ["SlidingModeParams", "SlidingMode", "smc_table", "REGIME_VELOCITIES"]

#: the velocities that can decide the SMC regime (``regime_velocity`` of :class:`SlidingModeParams`)
REGIME_VELOCITIES = ("measured", "reference")


@dataclass(frozen=True, eq=False)
class SlidingModeParams(ParameterSet):
    """Sliding-mode controller variables (symbols of the seed paper in brackets).

    Parameters
    ----------
    mass
        model mass [kg] (m)
    bandwidth
        slope of the sliding surface ``s = edot + lambda*e`` [1/s] (lambda)
    reaching_rate
        ``s*sdot <= -eta*|s|`` outside the layer [m/s^2] (eta)
    static_friction
        friction estimate level in sliding [N] (F_s)
    presliding_uncertainty
        uncertainty band for ``|v| < v1`` [N] (f_s)
    sliding_uncertainty
        uncertainty band for ``|v| >= v1`` [N] (f_p)
    presliding_velocity
        presliding regime limit [m/s] (v1)
    boundary_layer
        ``Phi`` [m/s] of ``sat(s/Phi)``; ``None`` = ``sign(s)``
    regime_velocity
        which velocity decides the regime and the sign of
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

    def estimate_and_band(self, velocity, presliding_velocity=None) -> tuple[np.ndarray, np.ndarray]:
        """The switched friction estimate ``f_hat(w)`` [N] and switching gain ``K(w) = Delta_f + m*eta`` [N].

        ``velocity`` is the regime velocity ``w``; ``presliding_velocity``
        overrides ``v1`` (the adaptive controller's band of this period).
        """
        v1 = self.presliding_velocity if presliding_velocity is None else presliding_velocity
        w = np.asarray(velocity, dtype=float)
        sliding = np.abs(w) >= v1
        estimate = np.where(sliding, self.static_friction * np.sign(w), 0.0)
        gain = np.where(sliding, self.sliding_uncertainty, self.presliding_uncertainty) + self.mass * self.reaching_rate
        return estimate, gain


@register("SlidingMode", SlidingModeParams)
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
    ``|s(0)|/eta``. After every call,
    :attr:`~frictionlib.controllers.base.Controller.sliding_variable` holds ``s`` (B,).
    """

    def __init__(self, params: SlidingModeParams):
        if not isinstance(params, SlidingModeParams):
            raise ValueError(f"params must be SlidingModeParams, got {type(params).__name__}")
        super().__init__(params)
        self.sliding_variable = None

    def reset(self, batch, reference):
        super().reset(batch, reference)
        self.sliding_variable = np.full(batch, np.nan)

    def law(self, k, x, v, reference, presliding_velocity=None) -> np.ndarray:
        """The control at step ``k`` with the band ``presliding_velocity`` (default ``params.presliding_velocity``).

        Sets :attr:`~frictionlib.controllers.base.Controller.sliding_variable`. The public form of the law, for
        controllers that schedule the band (:class:`~frictionlib.controllers.adaptive.AdaptiveSlidingMode`).
        """
        p = self.params
        e = x - reference.position[:, k]
        edot = v - reference.velocity[:, k]
        s = edot + p.bandwidth * e
        w = v if p.regime_velocity == "measured" else np.broadcast_to(reference.velocity[:, k], v.shape)
        friction_estimate, gain = p.estimate_and_band(w, presliding_velocity)
        if p.boundary_layer is None:
            switch = np.sign(s)
        else:
            switch = np.clip(s / p.boundary_layer, -1.0, 1.0)
        self.sliding_variable = s
        return (p.mass * (reference.acceleration[:, k] - p.bandwidth * edot)
                + friction_estimate - gain * switch)

    def _control(self, k, x, v, reference):
        return self.law(k, x, v, reference)

    def law_table(self, band: np.ndarray | None = None) -> LawTable | None:
        """The compiled form; ``band`` (B, n) is a per-sample presliding band (the adaptive controller's)."""
        if band is None and not self._own_law(SlidingMode):
            return None
        table = smc_table(self.params, self._batch, band)
        table.owners.append((self, 0, self._batch))
        return table

    def finish_compiled(self, diverged, sliding_variable):
        self.sliding_variable = sliding_variable.copy()


def smc_table(params: SlidingModeParams, batch: int, band: np.ndarray | None = None) -> LawTable:
    """The compiled form of the SMC law for ``batch`` runs.

    ``band``, if given, is a per-sample ``v1`` schedule [m/s], (n,) or (batch, n).
    """
    table = LawTable.empty(batch, SMC_LAW)
    for name in ("mass", "bandwidth", "reaching_rate", "static_friction", "presliding_uncertainty",
                 "sliding_uncertainty", "presliding_velocity"):
        table.set(name, getattr(params, name))
    table.set("boundary_layer", 0.0 if params.boundary_layer is None else params.boundary_layer)
    table.flags[:, FC["reference_regime"]] = int(params.regime_velocity == "reference")
    if band is not None:
        table.band = np.ascontiguousarray(np.broadcast_to(band, (batch, band.shape[-1])), dtype=float)
        table.flags[:, FC["band_row"]] = np.arange(batch)
    return table
