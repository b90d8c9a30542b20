"""LuGre friction model :cite:p:`canudas1995lugre`, the independent cross-check.

One internal state ``z`` (the mean bristle deflection)::

    dz/dt = v - sigma0 * |v| * z / g(v)
    g(v)  = Fc + (Fs - Fc) * exp(-|v / vs|**delta)
    F     = sigma0 * z + sigma1 * dz/dt + sigma2 * v

with ``delta = 2`` in the original paper. The bristle equation is stiff
(``sigma0 = 1e5`` N/m in the benchmark), so an explicit Euler step is unusable
at plant steps of 0.1 ms during fast sliding. For the velocity ``w = dx/h``
held over the step the equation is linear in ``z``, with rate
``a = sigma0*|w|/g(w)`` and fixed point ``z_ss = sign(w)*g(w)/sigma0``, and we
integrate it exactly::

    z <- z_ss + (z - z_ss) * exp(-sigma0 * |dx| / g(w))

This is unconditionally stable, keeps ``|z| <= max(Fs, Fc)/sigma0`` once
there, reduces to ``z <- z + dx`` in the small-displacement limit (position
increments, no drift) and gives the steady-sliding force
``g(v)*sign(v) + sigma2*v`` exactly. ``dz/dt`` in the force is the mean rate
``(z_new - z_old)/h`` over the step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..params import ParameterSet
from ..validation import nonnegative, positive
from .base import FrictionModel
from .stribeck import stribeck_level, stribeck_magnitude

__all__ = ["LuGreParams", "LuGre"]


@dataclass(frozen=True)
class LuGreParams(ParameterSet):
    """LuGre parameters (SI): sigma0 (N/m), sigma1 (N s/m), sigma2 (N s/m), Fc, Fs (N), vs (m/s), delta."""

    sigma0: float
    sigma1: float
    sigma2: float
    Fc: float
    Fs: float
    vs: float
    delta: float = 2.0

    def __post_init__(self):
        for name in ("sigma0", "Fc", "Fs", "vs", "delta"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("sigma1", "sigma2"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))

    def g(self, v) -> np.ndarray:
        """Stribeck magnitude ``g(v)`` (N)."""
        v = np.asarray(v, dtype=float)
        return stribeck_level(v, self.Fc, self.Fs, self.vs, self.delta)

    def steady_sliding(self, v) -> np.ndarray:
        """Steady-sliding friction ``g(v)*sign(v) + sigma2*v`` (N)."""
        v = np.asarray(v, dtype=float)
        return self.g(v) * np.sign(v) + self.sigma2 * v


@numba.njit(cache=True)
def _lugre_kernel(params, state, dx, v, h, force):
    sigma0, sigma1, sigma2, Fc, Fs, vs, delta = params
    (z,) = state
    for b in range(z.shape[0]):
        r = b if sigma0.shape[0] > 1 else 0
        z_old = z[b]
        d = dx[b]
        if d != 0.0:
            w = d / h
            g = stribeck_magnitude(np.abs(w), Fc[r, 0], Fs[r, 0], vs[r, 0], delta[r, 0])
            z_ss = (g / sigma0[r, 0]) if d > 0.0 else (-g / sigma0[r, 0])
            z[b] = z_ss + (z_old - z_ss) * np.exp(-sigma0[r, 0] * np.abs(d) / g)
        force[b] = sigma0[r, 0] * z[b] + sigma1[r, 0] * (z[b] - z_old) / h + sigma2[r, 0] * v[b]


class LuGre(FrictionModel):
    """LuGre friction for a batch of runs (one shared parameter set or one per run).

    State: ``(z,)`` with ``z`` of shape ``(B,)`` (m).
    """

    kernel = _lugre_kernel

    def __init__(self, params: LuGreParams | list[LuGreParams] | tuple[LuGreParams, ...]):
        if not isinstance(params, (LuGreParams, list, tuple)):
            raise TypeError(f"params must be a LuGreParams or a non-empty sequence of LuGreParams, "
                            f"got {type(params).__name__}")
        rows = [params] if isinstance(params, LuGreParams) else list(params)
        if not rows or not all(isinstance(p, LuGreParams) for p in rows):
            raise ValueError("params must be a LuGreParams or a non-empty sequence of LuGreParams")
        self.params = params if isinstance(params, LuGreParams) else tuple(rows)
        self.rows = tuple(rows)
        self.n_param_rows = len(rows)
        self._params = tuple(np.array([[getattr(p, name)] for p in rows], dtype=float)
                             for name in ("sigma0", "sigma1", "sigma2", "Fc", "Fs", "vs", "delta"))

    def params_tuple(self):
        return self._params

    def break_away_force(self) -> np.ndarray:
        """``Fs`` per parameter row [N] (the bristles hold ``g(0) = Fs``)."""
        return np.array([p.Fs for p in self.rows], dtype=float)

    def viscous_coefficient(self) -> np.ndarray:
        """``sigma2`` per parameter row [N s/m]."""
        return np.array([p.sigma2 for p in self.rows], dtype=float)

    def presliding_stiffness(self) -> np.ndarray:
        """``sigma0`` per parameter row [N/m]."""
        return self._params[0][:, 0].copy()

    def initial_state(self, batch: int = 1):
        batch = self.check_batch(batch)
        return (np.zeros(batch),)
