"""The energy balance of the GMS model: where its slip law creates energy, and a bound on how much.

Each GMS element is a spring ``k_i`` on a block; its force is the spring's,
``F_i = k_i * (x - y_i)``, with ``y_i`` the block's position, and it stores
``F_i**2 / (2 k_i)``. Over a step the work done on the element is
``(F_i_old + F_i_new)/2 * dx`` (exact for a spring whose force changes linearly with ``x``),
so the energy the element dissipates over the step is ::

    D_i = (F_i_old + F_i_new)/2 * dx
          - (F_i_new**2 - F_i_old**2) / (2 k_i)
        = (F_i_old + F_i_new)/2 * dy_i,
    dy_i = dx - (F_i_new - F_i_old) / k_i,

the force times the block's slide. A sticking element has ``dy_i = 0`` and
dissipates nothing; the clamp (:mod:`.gms`) lets the block slide with its
force and dissipates. A slipping element follows the slip law, a relaxation
of ``F_i`` toward ``alpha_i*s(v)`` at the rate ``C``; when the target rises
(the speed falls through the Stribeck range, toward a creep) and the speed is
so low that the relaxation loads the element faster than the motion does,
``dF_i/dt > k_i*v``, the block moves *back* against its own force and the
element gives energy out: ``D_i < 0``. That is the published slip law's
behaviour, not a discretisation error (the exact exponential update does it on
any step), and it is the only source of created energy with ``sigma1 = 0``
(the viscous part ``sigma2*v`` dissipates ``sigma2*dx**2/h >= 0`` per step).

A closed cycle can therefore dissipate less than zero: slide a little (one
element breaks loose), creep (its force relaxes up toward ``alpha_i*Fs``
while the block moves back), reverse before it slips back. The amount is
bounded. In one slip phase of an element (from its break-away to the next
reversal) over which ``|s(v)|`` changes monotonically (a slide that slows into a
creep and then reverses, as a reference does at its turning points), the
element's force moves monotonically between ``alpha_i*min(Fc, Fs)`` and
``alpha_i*max(Fc, Fs)``, and the energy it gives out is at most the rise of its
stored energy, so the created energy per such phase is at most ::

    E_bound = sum_i alpha_i**2 * |Fs**2 - Fc**2| / (2 k_i)

(:func:`creation_bound`). With a flat curve (``Fs == Fc``, the GMS of
chapter 9) the bound is 0: that model never creates energy. The ``"slip"``
reading has no such bound: an element loaded against the motion is dragged
through zero toward ``+alpha_i*s(v)`` at the rate ``C``, and while its force is
still against the motion its block slides *with* the motion whenever
``C*alpha_i < k_i*|v|``, so the energy it gives out grows with the distance it is
dragged (the reading is for comparison only; the book uses the clamp).

Removing the creation means changing the slip law: ``GMS(params,
slip_law="spring-limited")`` limits each slip step's increment to the spring's,
``k_i*dx``, so no block slides back, and with the clamp (or the signed
reading) every step dissipates ``>= 0``; its bound is 0. The book keeps the
published law (the default) and states the bound.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..validation import as_finite_array, instance, positive
from .gms import GMS, _gms_kernel

__all__ = ["EnergyBalance", "energy_balance", "creation_bound"]


@dataclass(frozen=True, eq=False)
class EnergyBalance:
    """The energy balance of a GMS run along a prescribed path, per step (arrays of shape ``(n - 1,)``) [J].

    Attributes
    ----------
    work
        the work done on the friction over each step (the elements' trapezoid work plus ``sigma2*v*dx``)
    stored
        the energy stored in the elements' springs at the end of each step
    dissipated
        the energy dissipated over each step, summed over the elements and the viscous part where positive
    created
        the energy the elements gave out over each step (their negative dissipation, as a positive number)
    """

    work: np.ndarray
    stored: np.ndarray
    dissipated: np.ndarray
    created: np.ndarray

    @property
    def net(self) -> np.ndarray:
        """The net dissipation of each step, ``dissipated - created`` (= work minus the change of stored energy)."""
        return self.dissipated - self.created


@numba.njit(cache=True)
def _element_history(params, state, x, h):
    n = x.shape[0]
    n_el = state[0].shape[1]
    forces = np.empty((n, n_el))
    forces[0] = state[0][0]
    dx = np.empty(1)
    v = np.empty(1)
    f = np.empty(1)
    for k in range(1, n):
        dx[0] = x[k] - x[k - 1]
        v[0] = dx[0] / h
        _gms_kernel(params, state, dx, v, h, f)
        forces[k] = state[0][0]
    return forces


def energy_balance(model: GMS, x, h: float) -> EnergyBalance:
    """The per-step energy balance of ``model`` driven along the positions ``x`` from a virgin state.

    The velocity of each step is the backward difference, as in :meth:`frictionlib.friction.base.FrictionModel.drive`.

    Parameters
    ----------
    model
        a :class:`~frictionlib.friction.gms.GMS` of one parameter set with ``sigma1 = 0``
    x
        positions [m], shape ``(n,)``, ``n >= 2``
    h
        step length [s], > 0

    Returns
    -------
    EnergyBalance

    Raises
    ------
    TypeError, ValueError
        ``model`` not a GMS, or one with several parameter rows or a micro-damping ``sigma1`` (its
        power is not the springs' and this balance does not cover it); ``x`` not a finite 1-D array of
        at least two positions, or with a step so long that it spans an element's whole presliding range
        (``k_i*|dx| > alpha_i*min(Fc, Fs)``: the trapezoid is then not the step's work); ``h`` not > 0
    """
    instance("model", model, GMS)
    if model.n_param_rows != 1:
        raise ValueError(f"model must hold one parameter set, got {model.n_param_rows} rows")
    p = model.rows[0]
    if np.any(p.sigma1 != 0.0):
        raise ValueError("model: energy_balance covers sigma1 = 0 only (the micro-damping's power is not the springs')")
    x = np.ascontiguousarray(as_finite_array("x", x, ndim=1))
    if x.size < 2:
        raise ValueError(f"x must hold at least two positions, got {x.size}")
    h = positive("h", h)
    dx = np.diff(x)
    live = p.alpha > 0
    reach = np.max(np.abs(dx)) * p.k[live] / (p.alpha[live] * min(p.Fc, p.Fs))
    if np.any(reach > 1.0):
        raise ValueError(f"x: a step of {np.max(np.abs(dx)):.3g} m spans an element's whole presliding range "
                         f"(k_i*|dx| up to {reach.max():.3g} times alpha_i*min(Fc, Fs)); the trapezoid is then "
                         "not that step's work: use finer steps")
    forces = _element_history(model.params_tuple(), model.initial_state(1), x, h)
    energy = forces ** 2 / (2.0 * p.k)
    per_element = 0.5 * (forces[1:] + forces[:-1]) * dx[:, None] - np.diff(energy, axis=0)
    viscous = p.sigma2 * dx ** 2 / h
    work = (0.5 * (forces[1:] + forces[:-1]).sum(axis=1)) * dx + viscous
    return EnergyBalance(work=work, stored=energy[1:].sum(axis=1),
                         dissipated=np.clip(per_element, 0.0, None).sum(axis=1) + viscous,
                         created=np.clip(-per_element, 0.0, None).sum(axis=1))


def creation_bound(model: GMS) -> np.ndarray:
    """The largest energy the slip law can give out in one slip phase with a monotone ``|s(v)|`` [J] per row.

    ``sum_i alpha_i**2 * |Fs**2 - Fc**2| / (2 k_i)`` (module docstring): 0 for a flat Stribeck curve,
    and 0 for the spring-limited slip law.

    Raises
    ------
    TypeError
        ``model`` not a GMS
    ValueError
        ``model`` with the ``"slip"`` reading, whose created energy has no per-phase bound (module docstring)
    """
    instance("model", model, GMS)
    if model.against_motion == "slip":
        raise ValueError("model: the 'slip' reading drags elements against their force; its created energy grows "
                         "with the distance dragged and has no per-phase bound")
    if model.slip_law == "spring-limited":
        return np.zeros(len(model.rows))
    return np.array([float(np.sum(p.alpha ** 2 / (2.0 * p.k))) * abs(p.Fs ** 2 - p.Fc ** 2)
                     for p in model.rows])
