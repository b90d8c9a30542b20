"""Memoryless friction maps: Coulomb + viscous, and the static Stribeck curve.

They are the simple estimates a controller can use and the reference curves
the dynamic models are checked against. As plant models they have no stick
state (the force is a function of the current velocity only), which is why
the plant is the asperity model and not one of these.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..params import ParameterSet
from ..validation import instance, nonnegative, positive
from .base import FrictionModel
from .stribeck import stribeck, stribeck_magnitude

__all__ = ["CoulombViscousParams", "CoulombViscous", "StribeckParams", "StaticStribeck", "stribeck_curve"]


@dataclass(frozen=True)
class CoulombViscousParams(ParameterSet):
    """``F = Fc*sign(v) + sigma2*v`` (N, N s/m)."""

    Fc: float
    sigma2: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "Fc", nonnegative("Fc", self.Fc))
        object.__setattr__(self, "sigma2", nonnegative("sigma2", self.sigma2))


@dataclass(frozen=True)
class StribeckParams(ParameterSet):
    """Signed Stribeck curve plus viscous term.

    ``F(v) = sign(v)*(Fc + (Fs - Fc)*exp(-|v/Vs|**delta)) + sigma2*v``
    """

    Fc: float
    Fs: float
    Vs: float
    delta: float = 2.0
    sigma2: float = 0.0

    def __post_init__(self):
        for name in ("Fc", "Fs", "sigma2"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        for name in ("Vs", "delta"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))

    def curve(self, v) -> np.ndarray:
        """Steady-sliding force at velocity ``v`` (the curve GMS must reproduce)."""
        v = np.asarray(v, dtype=float)
        return stribeck_curve(v, self.Fc, self.Fs, self.Vs, self.delta) + self.sigma2 * v


def stribeck_curve(v, Fc, Fs, Vs, delta):
    """Signed Stribeck curve ``s(v)`` without the viscous term (0 at v = 0)."""
    return stribeck(v, Fc, Fs, Vs, delta)


@numba.njit(cache=True)
def _coulomb_viscous_kernel(params, state, dx, v, h, force):
    Fc, sigma2 = params
    for b in range(v.shape[0]):
        r = b if Fc.shape[0] > 1 else 0
        force[b] = Fc[r, 0] * np.sign(v[b]) + sigma2[r, 0] * v[b]


@numba.njit(cache=True)
def _stribeck_kernel(params, state, dx, v, h, force):
    Fc, Fs, Vs, delta, sigma2 = params
    for b in range(v.shape[0]):
        r = b if Fc.shape[0] > 1 else 0
        vb = v[b]
        mag = stribeck_magnitude(np.abs(vb), Fc[r, 0], Fs[r, 0], Vs[r, 0], delta[r, 0])
        force[b] = np.sign(vb) * mag + sigma2[r, 0] * vb


def _column(x) -> np.ndarray:
    return np.array([[float(x)]])


class _Memoryless(FrictionModel):
    """What the memoryless maps share: stored kernel parameters, no presliding spring, a dummy state."""

    _params_tuple: tuple

    def params_tuple(self):
        return self._params_tuple

    def presliding_stiffness(self) -> np.ndarray:
        """0: a memoryless map has no presliding spring."""
        return np.zeros(1)

    def viscous_coefficient(self) -> np.ndarray:
        """``sigma2`` [N s/m] (one parameter row)."""
        return np.array([float(self.params.sigma2)])

    def initial_state(self, batch: int = 1):
        batch = self.check_batch(batch)
        return (np.zeros(batch),)


class CoulombViscous(_Memoryless):
    """Coulomb + viscous friction as a (stateless) model."""

    kernel = _coulomb_viscous_kernel

    def __init__(self, params: CoulombViscousParams):
        self.params = instance("params", params, CoulombViscousParams)
        self._params_tuple = (_column(params.Fc), _column(params.sigma2))

    def break_away_force(self) -> np.ndarray:
        """``Fc`` [N]: the map holds up to its Coulomb level at rest."""
        return np.array([float(self.params.Fc)])


class StaticStribeck(_Memoryless):
    """Static Stribeck map as a (stateless) model."""

    kernel = _stribeck_kernel

    def __init__(self, params: StribeckParams):
        self.params = instance("params", params, StribeckParams)
        self._params_tuple = tuple(_column(x) for x in (params.Fc, params.Fs, params.Vs, params.delta,
                                                         params.sigma2))

    def break_away_force(self) -> np.ndarray:
        """``Fs`` [N]: the map's level at zero speed."""
        return np.array([float(self.params.Fs)])

