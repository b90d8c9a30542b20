"""Asperity-level friction: the plant of the book.

Our own reconstruction of the generic model at asperity level of Al-Bender,
Lampaert and Swevers :cite:p:`albender2004generic`, built from its published
description (its full equations are not available to us). It is a different
model from GMS: the junctions are born, age, break and are replaced, and the
velocity dependence of sliding friction is *not* prescribed by a Stribeck
curve but emerges from the ages of the contacts.

A population of ``N`` junctions (asperity contacts) acts in parallel. Junction
``i`` has a shear stiffness ``k_i``, a fresh-contact elastic limit
(yield deflection) ``D_i``, an age ``a_i``, an elastic deflection ``d_i`` and a
plastic slip ``p_i`` accumulated since it formed. Over a step with position
increment ``dx``:

1. ageing (adhesion creep): ``a_i += h`` and the elastic limit grows,

       lim_i = D_i * (1 + beta * a_i / (a_i + tau))

   a saturating dwell-time law (strength ``W_i = k_i * lim_i``);
2. elasto-plastic loading: ``d_i += dx``; if ``|d_i| > lim_i`` the junction
   yields, the excess goes into the plastic slip ``p_i`` and ``d_i`` is clipped
   to ``+-lim_i`` (rate-independent hysteresis, non-local memory);
3. rupture: when the *net* plastic slip reaches the contact size,
   ``|p_i| >= L_i``, the asperities have passed each other and the junction
   is gone (zero force);
4. re-formation: after a further random travel ``G_i`` a new junction forms in
   the same slot at zero deflection, age 0 and no slip, with fresh random
   ``k, D, L, G``.

The friction force is ``F = sum_i k_i * d_i + sigma2 * v``.

Why each ingredient: the elasto-plastic junctions in parallel give presliding
hysteresis with non-local memory and wiping-out (as long as no junction breaks,
a closed displacement loop returns every junction to its state); rupture and
re-formation turn the presliding force into steady sliding after a travel of
about one contact size; young contacts are weaker, so faster sliding (shorter
lifetimes ``~L/v``) gives lower friction, i.e. Stribeck-like velocity
weakening, a lag of the force behind speed changes (the ages adapt over a
travel ``~L``), and static friction that rises with dwell time.

Random numbers: every junction property is a deterministic function of
``(seed, slot, generation)`` through a counter-based generator (splitmix64
mixing), so a run is reproducible from the seed in ``data/`` regardless of the
batch it is part of, and renewal needs no stored pool.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numba
import numpy as np

from ..params import ParameterSet
from .. import validation
from ..validation import as_finite_array, nonnegative, positive, positive_int
from .base import FrictionModel, parameter_rows

__all__ = ["AsperityParams", "AsperityModel"]

_PARAM_ORDER = ("seed", "stiffness_mean", "stiffness_cv", "yield_deflection_min",
                "yield_deflection_max", "strength_gain", "aging_time", "contact_size",
                "contact_size_spread", "gap_mean", "sigma2", "initial_age")


@dataclass(frozen=True)
class AsperityParams(ParameterSet):
    """Parameters of the asperity-level model (SI units).

    Parameters
    ----------
    n_junctions
        number of junction slots ``N``.
    stiffness_total
        expected sum of the junction stiffnesses (N/m); junction
        stiffnesses are lognormal with mean ``stiffness_total / N``.
    stiffness_cv
        coefficient of variation of the junction stiffness (>= 0).
    yield_deflection_min, yield_deflection_max
        range of the fresh-contact
        elastic limit ``D_i`` (m), drawn uniformly.
    strength_gain
        ``beta``, relative strength gained by a fully aged contact (>= 0).
    aging_time
        ``tau`` (s), contact age at half the gain.
    contact_size
        mean net plastic slip ``L_i`` before a junction breaks (m).
    contact_size_spread
        ``L_i`` is uniform in ``contact_size * (1 +- spread)``, spread in [0, 1).
    gap_mean
        mean travel (m) before a broken junction is replaced (exponential; 0 = at once).
    sigma2
        viscous coefficient (N s/m).
    initial_age
        age of every contact in the virgin state (s), i.e. the dwell before the first motion.
    seed
        seed of the junction population (non-negative integer).
    """

    seed: int
    n_junctions: int
    stiffness_total: float
    stiffness_cv: float
    yield_deflection_min: float
    yield_deflection_max: float
    strength_gain: float
    aging_time: float
    contact_size: float
    contact_size_spread: float
    gap_mean: float
    sigma2: float
    initial_age: float

    def __post_init__(self):
        object.__setattr__(self, "seed", validation.seed("seed", self.seed))
        object.__setattr__(self, "n_junctions", positive_int("n_junctions", self.n_junctions))
        for name in ("stiffness_total", "yield_deflection_min", "yield_deflection_max",
                     "aging_time", "contact_size"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("stiffness_cv", "strength_gain", "gap_mean", "sigma2", "initial_age",
                     "contact_size_spread"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        if self.yield_deflection_max < self.yield_deflection_min:
            raise ValueError(f"yield_deflection_max ({self.yield_deflection_max}) must be >= "
                             f"yield_deflection_min ({self.yield_deflection_min})")
        if self.contact_size_spread >= 1.0:
            raise ValueError(f"contact_size_spread must be < 1, got {self.contact_size_spread}")

    @property
    def stiffness_mean(self) -> float:
        """Mean junction stiffness (N/m)."""
        return self.stiffness_total / self.n_junctions

    def aging_factor(self, age) -> np.ndarray:
        """``1 + beta * a / (a + tau)``: strength of a contact of age ``a`` relative to a fresh one."""
        a = np.asarray(age, dtype=float)
        return 1.0 + self.strength_gain * a / (a + self.aging_time)

    def steady_sliding_estimate(self, v, n_nodes: int = 16) -> np.ndarray:
        """Approximate steady-sliding force at speed(s) ``v`` (N), without simulation.

        Renewal-reward argument: every slot repeats the cycle "load elastically
        over ``l`` (mean force ``k*l/2``), slide ``L`` at ``k*l``, stay detached
        over ``G``"; the long-run mean force of a slot is the expected force-travel
        per cycle over the expected cycle length, ::

            F_ss(v) = N * E[k] * E[l (l/2 + L)] / E[l + L + G] + sigma2*v,

        with the aged limit ``l = D*(1 + beta*phi)`` and ``phi`` the mean of
        ``a/(a + tau)`` over the ages ``a`` in ``[l/v, (l + L)/v]`` of the slip phase, ::

            phi = 1 - (tau*v/L) * ln((l + L + tau*v) / (l + tau*v))

        (solved for ``l`` by fixed-point iteration). The expectations over the
        uniform ``D`` and ``L`` use Gauss-Legendre nodes. Approximations: the
        ageing during elastic loading and the rise of ``l`` within the slip
        phase are averaged.
        """
        v = as_finite_array("v", v)
        speed = np.abs(v)[..., None, None]
        nodes, weights = np.polynomial.legendre.leggauss(positive_int("n_nodes", n_nodes))
        d = 0.5 * (self.yield_deflection_min + self.yield_deflection_max) \
            + 0.5 * (self.yield_deflection_max - self.yield_deflection_min) * nodes
        size = self.contact_size * (1.0 + self.contact_size_spread * nodes)
        w = np.outer(weights, weights) / 4.0
        D, L = d[:, None], size[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = D * (1.0 + self.strength_gain) * np.ones_like(speed)
            tv = self.aging_time * speed
            for _ in range(50):
                phi = 1.0 - tv / L * np.log((lim + L + tv) / (lim + tv))
                lim = D * (1.0 + self.strength_gain * phi)
        work = (w * lim * (0.5 * lim + L)).sum(axis=(-2, -1))
        cycle = (w * (lim + L)).sum(axis=(-2, -1)) + self.gap_mean
        return np.sign(v) * self.stiffness_total * work / cycle + self.sigma2 * v

    def row(self) -> np.ndarray:
        """The kernel's parameter row (order of ``_PARAM_ORDER``)."""
        return np.array([float(getattr(self, name)) for name in _PARAM_ORDER])


# ---------------------------------------------------------------------------
# counter-based random numbers: property = f(seed, slot, generation, stream)

@numba.njit(cache=True)
def _splitmix(z):
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True)
def _uniform(seed, slot, generation, stream):
    """A uniform number in (0, 1), a pure function of its four integer arguments."""
    z = _splitmix(np.uint64(seed))
    z = _splitmix(z ^ np.uint64(slot))
    z = _splitmix(z ^ np.uint64(generation))
    z = _splitmix(z ^ np.uint64(stream))
    return (np.float64(z >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True)
def _draw_junction(seed, slot, generation, k_mean, k_cv, d_min, d_max, size, spread, gap_mean):
    """Properties of junction ``generation`` in ``slot``: (stiffness, yield deflection, contact size, gap)."""
    s = np.int64(seed)
    g = np.int64(generation)
    u1 = _uniform(s, slot, g, 1)
    u2 = _uniform(s, slot, g, 2)
    sig2 = np.log(1.0 + k_cv * k_cv)
    z = np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)
    k = k_mean * np.exp(np.sqrt(sig2) * z - 0.5 * sig2)
    d = d_min + (d_max - d_min) * _uniform(s, slot, g, 3)
    contact = size * (1.0 + spread * (2.0 * _uniform(s, slot, g, 4) - 1.0))
    gap = -gap_mean * np.log(_uniform(s, slot, g, 5))
    return k, d, contact, gap


@numba.njit(cache=True)
def _virgin_state(rows, batch, n):
    """Virgin population for ``batch`` runs: generation 0 of every slot, relaxed, aged ``initial_age``."""
    deflection = np.zeros((batch, n))
    plastic_slip = np.zeros((batch, n))
    age = np.empty((batch, n))
    stiffness = np.empty((batch, n))
    yield_deflection = np.empty((batch, n))
    contact_size = np.empty((batch, n))
    gap_travel = np.empty((batch, n))
    gap_left = np.zeros((batch, n))
    attached = np.ones((batch, n), dtype=np.bool_)
    generation = np.zeros((batch, n))
    for b in range(batch):
        r = b if rows.shape[0] > 1 else 0
        p = rows[r]
        for j in range(n):
            k, d, c, g = _draw_junction(p[0], j, 0, p[1], p[2], p[3], p[4], p[7], p[8], p[9])
            stiffness[b, j] = k
            yield_deflection[b, j] = d
            contact_size[b, j] = c
            gap_travel[b, j] = g
            age[b, j] = p[11]
    return (deflection, plastic_slip, age, stiffness, yield_deflection, contact_size, gap_travel,
            gap_left, attached, generation)


@numba.njit(cache=True)
def _step_run(rows, state, b, dx, v, h):
    """Advance run ``b`` by one step; return its friction force."""
    (deflection, plastic_slip, age, stiffness, yield_deflection, contact_size, gap_travel,
     gap_left, attached, generation) = state
    r = b if rows.shape[0] > 1 else 0
    p = rows[r]
    seed = p[0]
    beta = p[5]
    tau = p[6]
    n = deflection.shape[1]
    travel = abs(dx)
    direction = 1.0 if dx > 0.0 else -1.0
    total = 0.0
    for j in range(n):
        form = False
        leftover = 0.0
        if attached[b, j]:
            a = age[b, j] + h
            age[b, j] = a
            lim = yield_deflection[b, j] * (1.0 + beta * a / (a + tau))
            d = deflection[b, j] + dx
            if d > lim:
                plastic_slip[b, j] += d - lim
                d = lim
            elif d < -lim:
                plastic_slip[b, j] += d + lim
                d = -lim
            excess = abs(plastic_slip[b, j]) - contact_size[b, j]
            if excess < 0.0:
                deflection[b, j] = d
                total += stiffness[b, j] * d
                continue
            # rupture: the slip beyond the contact size already counts as gap travel
            attached[b, j] = False
            deflection[b, j] = 0.0
            gap_left[b, j] = gap_travel[b, j] - excess
            if gap_left[b, j] <= 0.0:
                form = True
                leftover = -gap_left[b, j]
        else:
            gap_left[b, j] -= travel
            if gap_left[b, j] <= 0.0:
                form = True
                leftover = -gap_left[b, j]
        if form:
            g = generation[b, j] + 1.0
            generation[b, j] = g
            k, dlim, c, gap = _draw_junction(seed, j, g, p[1], p[2], p[3], p[4], p[7], p[8], p[9])
            stiffness[b, j] = k
            yield_deflection[b, j] = dlim
            contact_size[b, j] = c
            gap_travel[b, j] = gap
            gap_left[b, j] = 0.0
            attached[b, j] = True
            age[b, j] = 0.0
            # the travel past the formation point loads the new junction
            d = direction * min(leftover, travel)
            slip = 0.0
            if d > dlim:
                slip = d - dlim
                d = dlim
            elif d < -dlim:
                slip = d + dlim
                d = -dlim
            plastic_slip[b, j] = slip
            deflection[b, j] = d
            total += k * d
    return total + p[10] * v


@numba.njit(cache=True)
def _asperity_kernel(params, state, dx, v, h, force):
    rows = params[0]
    for b in range(dx.shape[0]):
        force[b] = _step_run(rows, state, b, dx[b], v[b], h)


@numba.njit(cache=True)
def _drive_per_run_step(rows, state, x, h):
    """Prescribed motion with a step length per run (``h`` shape ``(B,)``)."""
    batch, n = x.shape
    out = np.zeros((batch, n))
    for b in range(batch):
        for k in range(1, n):
            dx = x[b, k] - x[b, k - 1]
            out[b, k] = _step_run(rows, state, b, dx, dx / h[b], h[b])
    return out


class AsperityModel(FrictionModel):
    """The asperity-level friction model for a batch of runs.

    ``AsperityModel(params)`` shares one population (one seed) across any
    batch, so every run of a batch starts from the same surface;
    ``AsperityModel([p_0, ..., p_{B-1}])`` or :meth:`from_seeds` gives run
    ``b`` its own parameters / population (all with the same ``n_junctions``).

    State (arrays ``(B, N)``): ``deflection, plastic_slip, age, stiffness,
    yield_deflection, contact_size, gap_travel, gap_left, attached (bool),
    generation``.
    """

    kernel = _asperity_kernel
    STATE_NAMES = ("deflection", "plastic_slip", "age", "stiffness", "yield_deflection",
                   "contact_size", "gap_travel", "gap_left", "attached", "generation")

    def __init__(self, params: AsperityParams | Sequence[AsperityParams]):
        self.rows, self.n_junctions = parameter_rows(params, AsperityParams, "n_junctions")
        self.params = params if isinstance(params, AsperityParams) else self.rows
        self.n_param_rows = len(self.rows)
        self._rows = np.ascontiguousarray(np.array([p.row() for p in self.rows], dtype=float))

    @classmethod
    def from_seeds(cls, params: AsperityParams, seeds) -> "AsperityModel":
        """One run per seed: same distributions, different junction populations."""
        if not isinstance(params, AsperityParams):
            raise TypeError(f"params must be AsperityParams, got {type(params).__name__}")
        if isinstance(seeds, np.ndarray):
            seeds = seeds.tolist()
        # one validator for every seed (repeats allowed: runs of one surface under different motions)
        return cls([dataclasses.replace(params, seed=s) for s in validation.seeds("seeds", seeds, distinct=False)])

    def params_tuple(self):
        return (self._rows,)

    def initial_state(self, batch: int = 1):
        batch = self.check_batch(batch)
        return _virgin_state(self._rows, batch, self.n_junctions)

    def state_dict(self, state) -> dict:
        """The state arrays by name (views, not copies)."""
        return dict(zip(self.STATE_NAMES, state))

    # --- analytical properties of the virgin state --------------------------
    def _virgin_rows(self):
        st = self.state_dict(self.initial_state(self.n_param_rows))
        factor = np.array([p.aging_factor(p.initial_age) for p in self.rows])[:, None]
        return st["stiffness"], st["yield_deflection"] * factor

    def break_away_force(self) -> np.ndarray:
        """The virgin population's static capacity per row [N] (:meth:`virgin_static_force`)."""
        return self.virgin_static_force()

    def viscous_coefficient(self) -> np.ndarray:
        """``sigma2`` per parameter row [N s/m]."""
        return np.array([p.sigma2 for p in self.rows], dtype=float)

    def presliding_stiffness(self) -> np.ndarray:
        """The virgin population's ``sum_i k_i`` per row [N/m] (renewed junctions draw from the same law)."""
        if getattr(self, "_stiffness", None) is None:
            self._stiffness = self.virgin_stiffness()
        return self._stiffness

    def virgin_stiffness(self) -> np.ndarray:
        """Initial presliding stiffness ``sum_i k_i`` of the virgin population, per parameter row (N/m)."""
        k, _ = self._virgin_rows()
        return k.sum(axis=1)

    def virgin_curve(self, x) -> np.ndarray:
        """Quasi-static virgin loading curve ``sum_i k_i * min(x, lim_i)`` for ``x >= 0`` (per row, N).

        Exact for the model when the loading is fast compared with ageing of
        the (already aged) contacts and before any junction breaks; no viscous term.
        """
        x = np.asarray(x, dtype=float)
        k, lim = self._virgin_rows()
        return (k[:, None, :] * np.minimum(x[..., None], lim[:, None, :])).sum(axis=-1)

    def virgin_static_force(self) -> np.ndarray:
        """Static capacity of the virgin population ``sum_i k_i * lim_i`` (N), per row."""
        k, lim = self._virgin_rows()
        return (k * lim).sum(axis=1)

    def drive(self, x, h, state: tuple | None = None) -> np.ndarray:
        """Friction along a prescribed motion (see :meth:`~frictionlib.friction.base.FrictionModel.drive`).

        ``h`` may also be an array of shape ``(B,)``, one step length per run,
        so a batch can cover speeds decades apart with the same displacement
        per step.
        """
        if np.ndim(h) == 0:
            return super().drive(x, h, state)
        x = as_finite_array("x", x)
        x2 = np.ascontiguousarray(np.atleast_2d(x))
        if x2.ndim != 2 or x2.shape[1] < 2:
            raise ValueError(f"x must have shape (n,) or (B, n) with n >= 2, got {x.shape}")
        h = as_finite_array("h", h, ndim=1)
        if h.shape[0] != x2.shape[0] or np.any(h <= 0):
            raise ValueError(f"h must be > 0 with one value per run ({x2.shape[0]}), got {h}")
        self.check_batch(x2.shape[0])
        if state is None:
            state = self.initial_state(x2.shape[0])
        out = _drive_per_run_step(self._rows, state, x2, np.ascontiguousarray(h))
        return out[0] if x.ndim == 1 else out
