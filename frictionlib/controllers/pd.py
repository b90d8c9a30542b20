"""The P and PD controllers: ``u = Kp*(x_d - x) + Kd*(xdot_d - xdot)``.

:func:`P` is the PD with ``Kd = 0``: on a mass whose only damping is a small
viscous term, a pure P loop sampled with a zero-order hold is at best
marginally stable (the hold adds phase lag), which is why both exist.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..params import ParameterSet
from .base import PD_LAW, Controller, LawTable, _gain, _param_rows, register

__all__ = ["PDParams", "P", "PD", "pd_feedback", "pd_table"]


@dataclass(frozen=True, eq=False)
class PDParams(ParameterSet):
    """PD gains: ``proportional_gain`` Kp [N/m], ``derivative_gain`` Kd [N s/m] (0 = pure P)."""

    proportional_gain: object
    derivative_gain: object = 0.0

    def __post_init__(self):
        object.__setattr__(self, "proportional_gain", _gain("proportional_gain", self.proportional_gain, "Kp"))
        object.__setattr__(self, "derivative_gain", _gain("derivative_gain", self.derivative_gain, "Kd"))
        _param_rows(self)


def pd_feedback(params, k, x, v, reference):
    """``Kp*(x_d - x) + Kd*(xdot_d - xdot)`` at step ``k`` (shared by PD and the feedforward controllers)."""
    return (params.proportional_gain * (reference.position[:, k] - x)
            + params.derivative_gain * (reference.velocity[:, k] - v))


def pd_table(params, batch: int) -> LawTable:
    """The compiled form of the PD part (no feedforward)."""
    table = LawTable.empty(batch, PD_LAW)
    table.set("proportional_gain", params.proportional_gain)
    table.set("derivative_gain", params.derivative_gain)
    return table


@register("PD", PDParams)
class PD(Controller):
    """``u = Kp*(x_d - x) + Kd*(xdot_d - xdot)`` (``Kd = 0``: pure P)."""

    def __init__(self, params: PDParams):
        if not isinstance(params, PDParams):
            raise ValueError(f"params must be PDParams, got {type(params).__name__}")
        super().__init__(params)

    def _control(self, k, x, v, reference):
        return pd_feedback(self.params, k, x, v, reference)

    def law_table(self):
        return pd_table(self.params, self._batch) if self._own_law(PD) else None


def P(proportional_gain) -> PD:
    """The proportional controller ``u = Kp*(x_d - x)``: a :class:`PD` with ``Kd = 0``."""
    return PD(PDParams(proportional_gain, 0.0))
