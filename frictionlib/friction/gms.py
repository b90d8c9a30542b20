"""Generalized Maxwell-slip (GMS) friction model :cite:p:`albender2005gms`.

``N`` massless elasto-slide elements act in parallel. Element ``i`` has a
stiffness ``k_i`` and a weight ``alpha_i`` (the weights sum to 1) and carries
a force ``F_i``. The signed Stribeck curve ::

    s(v) = sign(v) * (Fc + (Fs - Fc) * exp(-|v / Vs|**delta))

sets every element's capacity ``alpha_i * |s(v)|``. Each element is in one of
two states, kept as a flag in the model state:

- stick: the element deforms elastically, ``dF_i = k_i * dx`` (added from the
  position increment, so a long stick phase does not drift); it breaks loose
  when ``|F_i|`` reaches its capacity, and on that step the force is clamped to
  the capacity;
- slip: ``dF_i/dt = sign(v) * C * (alpha_i - F_i / s(v))``, a first-order
  relaxation toward ``alpha_i * s(v)`` with time constant ``|s(v)| / C``. For the
  velocity held over a step this is integrated exactly,
  ``F_i <- alpha_i*s + (F_i - alpha_i*s) * exp(-h*C/|s|)``. A slipping element
  sticks again only when the velocity changes sign (or stops).

An element that saturates while loaded *against* the motion (the clamp).
The capacity ``alpha_i*|s(v)|`` falls as the speed rises through the Stribeck
range, so an element still loaded in the old direction after a reversal
(``F_i*v < 0``, being unloaded) can find its force above its capacity before it
has unloaded. The published equations leave this case open, and the two
literal readings both misbehave: read with ``|F_i|``, "stick until
``|F_i| = alpha_i*|s(v)|``" makes the element *slip*, and the slip law then
drags it through zero to ``+alpha_i*s(v)`` at the rate ``C`` whatever the
motion, a block that slides against its own spring's pull; read with signs,
"stick until ``F_i = alpha_i*s(v)``" never triggers, and ``|F_i|`` stays above
the capacity the model gives the element. This implementation does what the
Maxwell-slip picture behind GMS says (a spring on a block that slides whenever
the spring force exceeds the block's capacity): the force is *clamped* to
``-alpha_i*|s(v)|`` and the element stays stuck, so it goes on unloading with
the motion at ``k_i*dx`` and only slips once it has been loaded through zero
to ``+alpha_i*|s(v)|``. ``GMS(params, against_motion=...)`` runs either
literal reading instead (``"slip"`` or ``"unclamped"``, for comparison;
chapter 2 of the book shows what the choice changes); the default
``"clamp"`` is what every experiment of the book uses. With a flat curve
(``Fs == Fc``) the capacity never changes, the case cannot arise and the three
agree.

Energy. The published slip law is not passive: when the target ``alpha_i*s(v)``
rises (the speed falls through the Stribeck range into a creep) and the speed is
low, the relaxation loads a slipping element faster than the motion does,
``dF_i/dt > k_i*v``, its block slides back against its own force and the element
gives energy out; a closed slide -> creep -> reverse cycle can then dissipate
less than zero. :mod:`.gms_energy` measures it and bounds it per slip phase.
``GMS(params, slip_law="spring-limited")`` removes it: on every slip step the
relaxation's increment is limited to the spring's, ``k_i*dx``, so the block
never slides back (with ``sigma1 = 0`` and the clamp every step then dissipates
``>= 0``). That is a change of the published model, so it is not the default:
``"published"`` is what every experiment of the book uses.

The friction force is ``F = sum_i (F_i + sigma1_i * dF_i/dt / k_i) + sigma2 * v``;
the per-element micro-damping ``sigma1`` is zero by default. In steady sliding
every element sits at ``alpha_i * s(v)``, so ``F = s(v) + sigma2 * v`` exactly,
and the initial presliding stiffness is ``sum(k_i)``.

Two details that decide whether an implementation behaves (see the project
notes): ``s`` is signed, so the relaxation always pulls toward the force of the
current sliding direction; and the stick/slip decision is stored per element
instead of being re-derived from ``|F_i|`` each step, which would make elements
chatter near the threshold.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numba
import numpy as np

from ..params import ParameterSet
from ..validation import nonnegative, nonnegative_array, one_of, positive, positive_array
from .base import FrictionModel, parameter_rows
from .stribeck import stribeck, stribeck_magnitude

__all__ = ["GMSParams", "GMS", "WEIGHT_SUM_TOL", "AGAINST_MOTION", "SLIP_LAWS"]

#: tolerance on ``sum(alpha) == 1``
WEIGHT_SUM_TOL = 1e-9


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class GMSParams(ParameterSet):
    """GMS parameters (SI units).

    Parameters
    ----------
    k
        element stiffnesses (N/m), shape ``(N,)``, > 0.
    alpha
        element weights, shape ``(N,)``, >= 0, summing to 1.
    Fc, Fs
        Coulomb and static levels of the Stribeck curve (N), > 0.
    Vs
        Stribeck velocity (m/s), > 0.
    delta
        Stribeck exponent, > 0.
    C
        attraction parameter of the slip law (N/s), > 0.
    sigma2
        viscous coefficient (N s/m), >= 0.
    sigma1
        per-element micro-damping (N s/m), shape ``(N,)``, >= 0; ``None`` = 0.
    """

    k: np.ndarray
    alpha: np.ndarray
    Fc: float
    Fs: float
    Vs: float
    delta: float
    C: float
    sigma2: float = 0.0
    sigma1: np.ndarray | None = field(default=None)

    def __post_init__(self):
        k = positive_array("k", self.k, ndim=1)
        alpha = nonnegative_array("alpha", self.alpha, ndim=1)
        if k.size == 0:
            raise ValueError("k must hold at least one element stiffness")
        if alpha.shape != k.shape:
            raise ValueError(f"alpha must have the shape of k {k.shape}, got {alpha.shape}")
        if abs(alpha.sum() - 1.0) > WEIGHT_SUM_TOL:
            raise ValueError(f"alpha must sum to 1, got sum {alpha.sum()!r}")
        if self.sigma1 is None:
            sigma1 = np.zeros_like(k)
        else:
            sigma1 = nonnegative_array("sigma1", self.sigma1, ndim=1)
            if sigma1.shape != k.shape:
                raise ValueError(f"sigma1 must have the shape of k {k.shape}, got {sigma1.shape}")
        object.__setattr__(self, "k", _readonly(k))
        object.__setattr__(self, "alpha", _readonly(alpha))
        object.__setattr__(self, "sigma1", _readonly(sigma1))
        for name in ("Fc", "Fs", "Vs", "delta", "C"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        object.__setattr__(self, "sigma2", nonnegative("sigma2", self.sigma2))

    @property
    def n_elements(self) -> int:
        """The number of elements ``N``."""
        return int(self.k.size)

    @property
    def stiffness(self) -> float:
        """Initial presliding stiffness ``sum(k_i)`` (N/m)."""
        return float(self.k.sum())

    def stribeck(self, v) -> np.ndarray:
        """Signed Stribeck curve ``s(v)`` (N), 0 at ``v = 0``."""
        v = np.asarray(v, dtype=float)
        return stribeck(v, self.Fc, self.Fs, self.Vs, self.delta)

    def steady_sliding(self, v) -> np.ndarray:
        """Steady-sliding friction ``s(v) + sigma2 * v`` (N)."""
        v = np.asarray(v, dtype=float)
        return self.stribeck(v) + self.sigma2 * v

    def virgin_curve(self, x, v) -> np.ndarray:
        """Force along a virgin loading at constant speed ``v > 0`` to displacement ``x >= 0``.

        Piecewise linear: ``sum_i min(k_i*x, alpha_i*|s(v)|) + sigma2*v``.
        """
        x = np.asarray(x, dtype=float)
        cap = self.alpha * abs(float(self.stribeck(v)))
        return np.minimum(self.k * x[..., None], cap).sum(axis=-1) + self.sigma2 * float(v)


#: what an element that saturates while loaded against the motion does (see the module docstring)
AGAINST_MOTION = ("clamp", "slip", "unclamped")
#: the slip laws, as the module docstring describes them; the published relaxation, or the relaxation limited to the
#: spring's increment
SLIP_LAWS = ("published", "spring-limited")


@numba.njit(cache=True)
def _gms_kernel(params, state, dx, v, h, force):
    k, alpha, sigma1, Fc, Fs, Vs, delta, C, sigma2, modes = params
    elem_force, slipping, direction = state
    batch, n_el = elem_force.shape
    # 0: clamp and keep stuck (the book's GMS), 1: slip (|F_i| reading), 2: no clamp (signed reading)
    mode = int(modes[0, 0])
    # the slip law: 0 published, 1 limited to the spring's increment
    limited = modes[0, 1] != 0.0
    for b in range(batch):
        r = b if k.shape[0] > 1 else 0
        vb = v[b]
        sgn = 1.0 if vb > 0.0 else (-1.0 if vb < 0.0 else 0.0)
        if sgn == 0.0 or sgn != direction[b]:
            # velocity reversal (or stop): every slipping element sticks again
            for i in range(n_el):
                slipping[b, i] = False
            if sgn != 0.0:
                direction[b] = sgn
        mag = stribeck_magnitude(np.abs(vb), Fc[r, 0], Fs[r, 0], Vs[r, 0], delta[r, 0])
        s = sgn * mag
        decay = np.exp(-h * C[r, 0] / mag)
        total = 0.0
        for i in range(n_el):
            f_old = elem_force[b, i]
            if slipping[b, i]:
                target = alpha[r, i] * s
                f_new = target + (f_old - target) * decay
                if limited:
                    spring = f_old + k[r, i] * dx[b]
                    if sgn * (f_new - spring) > 0.0:
                        f_new = spring      # the block may not slide back against its force
            else:
                f_new = f_old + k[r, i] * dx[b]
                cap = alpha[r, i] * mag
                if np.abs(f_new) >= cap:
                    with_motion = f_new * sgn > 0.0
                    if with_motion or mode != 2:
                        f_new = cap if f_new > 0.0 else -cap
                    # dragged along with the motion it slides; loaded against the motion it is being
                    # unloaded and stays stuck (the clamp), unless the |F_i| reading is asked for
                    if with_motion or (mode == 1 and sgn != 0.0):
                        slipping[b, i] = True
            elem_force[b, i] = f_new
            total += f_new
            if sigma1[r, i] != 0.0:
                total += sigma1[r, i] * (f_new - f_old) / (k[r, i] * h)
        force[b] = total + sigma2[r, 0] * vb


class GMS(FrictionModel):
    """GMS friction for a batch of runs.

    ``GMS(params)`` shares one parameter set across any batch;
    ``GMS([p_0, ..., p_{B-1}])`` gives run ``b`` its own parameters (all with
    the same number of elements), for parameter sweeps in one batched call.

    ``against_motion`` says what an element does when it saturates while loaded
    against the motion (module docstring): ``"clamp"`` (default, the book's GMS),
    or one of the two literal readings, ``"slip"`` and ``"unclamped"``.
    ``slip_law`` is ``"published"`` (default, the book's GMS) or ``"spring-limited"``,
    the passive variant (module docstring).

    State: ``(element_force (B, N), slipping (B, N) bool, direction (B,))``,
    where ``direction`` is the sign of the last non-zero velocity.
    """

    kernel = _gms_kernel

    def __init__(self, params: GMSParams | Sequence[GMSParams], against_motion: str = "clamp",
                 slip_law: str = "published"):
        self.rows, self.n_elements = parameter_rows(params, GMSParams, "n_elements")
        self.params = params if isinstance(params, GMSParams) else self.rows
        self.n_param_rows = len(self.rows)
        self.against_motion = one_of("against_motion", against_motion, AGAINST_MOTION)
        self.slip_law = one_of("slip_law", slip_law, SLIP_LAWS)

        def stack(name):
            return np.ascontiguousarray(np.array([np.atleast_1d(getattr(p, name)) for p in self.rows], dtype=float))

        self._params = tuple(stack(name) for name in
                             ("k", "alpha", "sigma1", "Fc", "Fs", "Vs", "delta", "C", "sigma2")) + (
            np.array([[float(AGAINST_MOTION.index(self.against_motion)), float(SLIP_LAWS.index(self.slip_law))]]),)

    def params_tuple(self):
        return self._params

    def break_away_force(self) -> np.ndarray:
        """``Fs`` per parameter row [N]: every element saturates at ``alpha_i * s(0)``, ``s(0) = Fs``."""
        return np.array([p.Fs for p in self.rows], dtype=float)

    def viscous_coefficient(self) -> np.ndarray:
        """``sigma2`` per parameter row [N s/m]."""
        return np.array([p.sigma2 for p in self.rows], dtype=float)

    def presliding_stiffness(self) -> np.ndarray:
        """``sum(k_i)`` per parameter row [N/m]."""
        return self._params[0].sum(axis=1)

    def initial_state(self, batch: int = 1):
        batch = self.check_batch(batch)
        return (np.zeros((batch, self.n_elements)), np.zeros((batch, self.n_elements), dtype=np.bool_),
                np.zeros(batch))
