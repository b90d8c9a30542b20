"""Chapter 2: the energy the published GMS slip law creates, on the identified GMS (:mod:`frictionlib.friction.gms_energy`).

Two closed cycles, each repeated until its state repeats and measured on its last repetition:

- the *creep cycle*: a slide of :data:`CREEP_CYCLE` ``slide`` at ``speed`` (only the weakest elements
  break loose), a creep at ``creep_speed`` for ``creep_time``, and the slide back at ``speed``; the
  published law gives energy out over it;
- the *sliding cycle*: +-``amplitude`` at ``speed`` with a creep of ``creep_time`` at ``creep_speed`` at
  each end (every element slips): the created energy against what the cycle dissipates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.friction.gms import GMS, GMSParams
from frictionlib.friction.gms_energy import creation_bound, energy_balance
from frictionlib.validation import positive

__all__ = ["STEP", "REPEATS", "CREEP_CYCLE", "SLIDING_CYCLE", "cycle", "EnergyNumbers", "energy_numbers"]

#: the step of the prescribed paths [s] and the repetitions of each cycle
STEP = 1e-4
REPEATS = 6
#: the creep cycle: slide [m] at speed [m/s], creep at creep_speed [m/s] for creep_time [s], slide back
CREEP_CYCLE = {"slide": 1e-5, "speed": 2e-2, "creep_speed": 1e-8, "creep_time": 2.0}
#: the sliding cycle: +-amplitude [m] at speed [m/s], a creep at creep_speed [m/s] for creep_time [s] at each end
SLIDING_CYCLE = {"amplitude": 1e-4, "speed": 5e-3, "creep_speed": 5e-6, "creep_time": 0.2}


def _run(distance: float, speed: float, h: float) -> np.ndarray:
    n = max(1, int(np.ceil(abs(distance) / (speed * h) - 1e-9)))
    return np.full(n, distance / n)


def cycle(legs, h: float = STEP) -> np.ndarray:
    """Position increments of a closed cycle: ``legs`` are ``(distance [m], speed [m/s])`` pairs, a last leg
    back to the start at the first leg's speed closes it."""
    h = positive("h", h)
    dx = np.concatenate([_run(d, positive("speed", v), h) for d, v in legs])
    return np.concatenate([dx, _run(-dx.sum(), legs[0][1], h)]) if abs(dx.sum()) > 0 else dx


def _last_cycle(model: GMS, dx: np.ndarray, h: float):
    x = np.concatenate([[0.0], np.cumsum(np.tile(dx, REPEATS))])
    b = energy_balance(model, x, h)
    last = slice((REPEATS - 1) * dx.size, REPEATS * dx.size)
    return float(b.work[last].sum()), float(b.created[last].sum()), float(b.dissipated[last].sum())


@dataclass(frozen=True)
class EnergyNumbers:
    """Energies [J] of the identified GMS: ``bound`` the most the published law creates per slip phase;
    on the creep cycle the net work ``creep_net`` (negative: energy out), the energy created
    ``creep_created`` and the net work with the spring-limited law ``creep_net_limited``; on the sliding
    cycle the energy created ``sliding_created`` and dissipated ``sliding_dissipated``."""

    bound: float
    creep_net: float
    creep_created: float
    creep_net_limited: float
    sliding_created: float
    sliding_dissipated: float

    @property
    def sliding_share(self) -> float:
        """The created energy of the sliding cycle over the energy it dissipates."""
        return self.sliding_created / self.sliding_dissipated


def energy_numbers(params: GMSParams, h: float = STEP) -> EnergyNumbers:
    """The :class:`EnergyNumbers` of ``params`` on the two cycles of the module docstring."""
    c, s = CREEP_CYCLE, SLIDING_CYCLE
    creep = cycle([(c["slide"], c["speed"]), (c["creep_speed"] * c["creep_time"], c["creep_speed"])], h)
    sliding = cycle([(s["amplitude"], s["speed"]), (s["creep_speed"] * s["creep_time"], s["creep_speed"]),
                     (-2 * s["amplitude"], s["speed"]), (-s["creep_speed"] * s["creep_time"], s["creep_speed"])], h)
    net, created, _ = _last_cycle(GMS(params), creep, h)
    net_limited, _, _ = _last_cycle(GMS(params, slip_law="spring-limited"), creep, h)
    _, s_created, s_dissipated = _last_cycle(GMS(params), sliding, h)
    return EnergyNumbers(bound=float(creation_bound(GMS(params))[0]), creep_net=net, creep_created=created,
                         creep_net_limited=net_limited, sliding_created=s_created, sliding_dissipated=s_dissipated)
