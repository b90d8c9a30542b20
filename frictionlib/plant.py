"""The plant: a mass on a frictional surface, ``m*xddot + f(x, xdot) = u``.

Integration scheme (stated once, written once in :func:`plant_step`, used by
the simulator, the compiled loop, the open-loop and spring-driven runs and the
stability analysis): semi-implicit (symplectic) Euler with the friction force
lagged by one plant step, ::

    v[n+1] = v[n] + h * (u - F[n]) / m
    x[n+1] = x[n] + h * v[n+1]
    F[n+1] = friction.step(dx = x[n+1] - x[n], v[n+1])

The friction model receives position *increments*, so presliding (stick)
elements integrate displacement without drift. On a presliding spring of
stiffness ``k`` the scheme is the leapfrog of ``m*xddot = -k*x``, stable for
``h*sqrt(k/m) < 2``; :func:`check_step` enforces this with the friction
model's total presliding stiffness. With a linear viscous friction ``F = c*v``
the step is a linear map of ``(x, v, F)`` and the held force;
:func:`step_map` and :func:`period_map` give it exactly (built by applying
:func:`plant_step` itself to the unit vectors).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .friction.base import FrictionModel, specialise
from .validation import allocation, as_finite_array, finite, instance, nonnegative, positive, positive_int, steps

__all__ = ["Plant", "plant_step", "check_step", "step_map", "period_map", "compiled", "advance",
           "simulate_open_loop", "simulate_spring_drive", "STABILITY_LIMIT"]


@dataclass(frozen=True, eq=False)
class Plant:
    """The mass on a frictional surface, ``m*xddot + f = u``.

    Parameters
    ----------
    mass
        kg, scalar or (B,) (stored as a 1-D array of length 1 or B)
    friction
        the plant's :class:`~frictionlib.friction.base.FrictionModel`
    """

    mass: object
    friction: FrictionModel

    def __post_init__(self):
        mass = np.atleast_1d(as_finite_array("mass", self.mass))
        if mass.ndim != 1 or mass.shape[0] == 0:
            raise ValueError(f"mass must be a scalar or a 1-D array of shape (B,), got shape {mass.shape}")
        if np.any(mass <= 0):
            raise ValueError(f"mass must be > 0, got {self.mass!r}")
        mass = np.ascontiguousarray(mass)
        mass.setflags(write=False)
        object.__setattr__(self, "mass", mass)
        if not isinstance(self.friction, FrictionModel):
            raise ValueError(f"friction must be a FrictionModel, got {type(self.friction).__name__}")
        rows = {self.mass.shape[0], self.friction.n_param_rows} - {1}
        if len(rows) > 1:
            raise ValueError(f"mass has {self.mass.shape[0]} rows and friction {self.friction.n_param_rows}; "
                             "each must be 1 or the same B")


# ---------------------------------------------------------------------------------------------
# the one plant step

@numba.njit(cache=True)
def plant_step(x, v, force, u, mass, h):
    """One plant step of one run under the force ``u``: returns ``(x_new, v_new, dx)`` (the friction follows)."""
    v_new = v + h * (u - force) / mass
    dx = h * v_new
    return x + dx, v_new, dx


#: the integrator is stable while ``h*sqrt(k/m)`` stays below this (:func:`check_step`)
STABILITY_LIMIT = 2.0


def check_step(friction: FrictionModel, mass, h: float, extra_stiffness: float = 0.0) -> float:
    """Raise unless ``h*sqrt(k/m) < 2`` (``k`` = the friction's presliding stiffness + ``extra_stiffness``).

    Returns ``h*sqrt(k/m)`` (the largest over the runs); 0 if the model does not state its stiffness.

    Raises
    ------
    TypeError, ValueError
        ``friction`` not a FrictionModel; ``mass`` or ``h`` not > 0 (a negative step would pass the
        inequality); ``extra_stiffness`` negative; or the step beyond the limit
    """
    instance("friction", friction, FrictionModel)
    mass = _mass(mass)
    h = positive("h", h)
    extra_stiffness = nonnegative("extra_stiffness", extra_stiffness)
    k = friction.presliding_stiffness()
    if k is None and extra_stiffness == 0.0:
        return 0.0
    k = (np.zeros(1) if k is None else np.atleast_1d(np.asarray(k, dtype=float))) + extra_stiffness
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):     # inf: refused below
        ratio = float(np.max(h * np.sqrt(k[:, None] / mass[None, :] if k.size != mass.size else k / mass)))
    if not ratio < STABILITY_LIMIT:
        extra = f" (extra_stiffness {extra_stiffness:.4g} N/m included)" if extra_stiffness else ""
        raise ValueError(f"plant step h = {h:g} s is beyond the stability limit of the integrator: "
                         f"h*sqrt(k/m) = {ratio:.3g} >= {STABILITY_LIMIT:g} with the presliding stiffness "
                         f"k = {float(np.max(k)):.4g} N/m{extra} and mass m = {float(np.min(mass)):.4g} kg "
                         "(use a smaller h, i.e. more substeps)")
    return ratio


def step_map(mass: float, viscous: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """The plant step with the friction ``F = viscous*v`` as a linear map: ``state' = A @ state + B*w``.

    State ``(x, v, F)``, ``w`` the held force. Built by applying :func:`plant_step` to the unit states and to a
    unit force, so it is the integrator's own arithmetic (exact: the step is linear).
    """
    mass, h = positive("mass", mass), positive("h", h)
    viscous = nonnegative("viscous", viscous)

    def step(x, v, force, w):
        x_new, v_new, _ = plant_step(x, v, force, w, mass, h)
        return np.array([x_new, v_new, viscous * v_new])

    with np.errstate(over="ignore", invalid="ignore"):     # a non-finite map is refused below
        A = np.column_stack([step(*unit, 0.0) for unit in np.eye(3)])
        B = step(0.0, 0.0, 0.0, 1.0)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError(f"the plant step overflows for mass = {mass:g} kg, viscous = {viscous:g} N s/m and "
                         f"h = {h:g} s (h/mass = {h / mass:.3g}): out of any physical range")
    return A, B


def period_map(mass: float, viscous: float, period: float, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """One control period of ``substeps`` plant steps (``h = period/substeps``) under a held force, exact.

    ``state[k+1] = A @ state[k] + B*w`` with state ``(x, v, F)``: the sampled
    plant the linear loop analysis (:mod:`frictionlib.stability`) uses.
    """
    period, substeps = positive("period", period), positive_int("substeps", substeps)
    steps(f"period_map with substeps = {substeps}", substeps, "fewer substeps")
    if not period / substeps > 0:
        raise ValueError(f"period = {period:g} s over substeps = {substeps} underflows to a zero plant step")
    A_sub, B_sub = step_map(mass, viscous, period / substeps)
    A, B = np.eye(3), np.zeros(3)
    with np.errstate(over="ignore", invalid="ignore"):     # a non-finite map is refused below
        for _ in range(substeps):
            A, B = A_sub @ A, A_sub @ B + B_sub
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError(f"the plant map over period = {period:g} s overflows for mass = {mass:g} kg, "
                         f"viscous = {viscous:g} N s/m and substeps = {substeps}: out of any physical range")
    return A, B


# ---------------------------------------------------------------------------------------------
# compiled plant loops: one cached compilation per friction kernel (``kernel`` bound by ``specialise``)

def _advance(params, state, x, v, force, u, mass, h, n_sub):
    batch = x.shape[0]
    dx = np.empty(batch)
    for _ in range(n_sub):
        for b in range(batch):
            m = mass[b] if mass.shape[0] > 1 else mass[0]
            x[b], v[b], dx[b] = plant_step(x[b], v[b], force[b], u[b], m, h)
        kernel(params, state, dx, v, h, force)  # noqa: F821


def _open_loop(params, state, x, v, force, u, mass, h):
    batch, n = u.shape
    xs = np.empty((batch, n))
    vs = np.empty((batch, n))
    fs = np.empty((batch, n))
    dx = np.empty(batch)
    for k in range(n):
        for b in range(batch):
            m = mass[b] if mass.shape[0] > 1 else mass[0]
            x[b], v[b], dx[b] = plant_step(x[b], v[b], force[b], u[b, k], m, h)
        kernel(params, state, dx, v, h, force)  # noqa: F821
        xs[:, k] = x
        vs[:, k] = v
        fs[:, k] = force
    return xs, vs, fs


def compiled(py_func, model: FrictionModel):
    """``py_func`` compiled for the model's kernel (cached on disk; see :func:`frictionlib.friction.base.specialise`)."""
    return specialise(py_func, type(model).kernel, depends_on=(__name__,))


def advance(model: FrictionModel, state: tuple, x, v, force, u, mass, h: float, n_sub: int) -> None:
    """Advance the mass + friction batch by ``n_sub`` plant steps of ``h`` under a held force ``u``.

    ``x``, ``v``, ``force`` (shape ``(B,)``) are updated in place; ``mass`` has
    shape ``(1,)`` or ``(B,)``. Inputs are not re-validated here (this is the
    inner loop of the Python simulator, which validates once per run).
    """
    compiled(_advance, model)(model.params_tuple(), state, x, v, force, np.ascontiguousarray(u, dtype=float),
                              mass, h, n_sub)


def _mass(mass) -> np.ndarray:
    mass = np.atleast_1d(as_finite_array("mass", mass))
    if mass.ndim != 1 or mass.size == 0:
        raise ValueError(f"mass must be a scalar or a 1-D array of one value per run, got shape {mass.shape}")
    if np.any(mass <= 0):
        raise ValueError(f"mass must be > 0 (a scalar or one value per run), got {mass}")
    return np.ascontiguousarray(mass)


def simulate_open_loop(model: FrictionModel, u, mass, h: float, x0=0.0, v0=0.0) -> dict:
    """Open-loop response to a prescribed force history ``u`` (shape ``(n,)`` or ``(B, n)``), one plant step per sample.

    Returns a dict of arrays ``x``, ``v``, ``f`` with the shape of ``u``.
    Used by the friction experiments (break-away under a force ramp).
    """
    instance("model", model, FrictionModel)
    u = as_finite_array("u", u)
    if u.ndim not in (1, 2) or u.shape[-1] == 0:
        raise ValueError(f"u must have shape (n,) or (B, n) with n >= 1, got {u.shape}")
    squeeze = u.ndim == 1
    u2 = np.atleast_2d(u)
    batch, n = u2.shape
    model.check_batch(batch)
    h = positive("h", h)
    mass = _mass(mass)
    check_step(model, mass, h)
    state = model.initial_state(batch)
    x = np.full(batch, finite("x0", x0))
    v = np.full(batch, finite("v0", v0))
    f = np.zeros(batch)
    xs, vs, fs = compiled(_open_loop, model)(model.params_tuple(), state, x, v, f, np.ascontiguousarray(u2),
                                             mass, h)
    out = {"x": xs, "v": vs, "f": fs}
    return {k: a[0] for k, a in out.items()} if squeeze else out


# ---------------------------------------------------------------------------------------------
# the spring-driven plant (stick-slip)

def _spring_drive(params, state, drive_speed, spring_stiffness, damping, preload, mass, h, n, every):
    batch = drive_speed.shape[0]
    x = np.zeros(batch)
    v = np.zeros(batch)
    f = np.zeros(batch)
    dx = np.empty(batch)
    n_rec = n // every
    xs = np.empty((batch, n_rec))
    vs = np.empty((batch, n_rec))
    fs = np.empty((batch, n_rec))
    ss = np.empty((batch, n_rec))
    spring = np.empty(batch)
    for k in range(n):
        for b in range(batch):
            spring[b] = (preload + spring_stiffness * (drive_speed[b] * k * h - x[b])
                         + damping[b] * (drive_speed[b] - v[b]))
            x[b], v[b], dx[b] = plant_step(x[b], v[b], f[b], spring[b], mass, h)
        kernel(params, state, dx, v, h, f)  # noqa: F821
        if (k + 1) % every == 0:
            i = (k + 1) // every - 1
            for b in range(batch):
                xs[b, i] = x[b]
                vs[b, i] = v[b]
                fs[b, i] = f[b]
                ss[b, i] = spring[b]
    return xs, vs, fs, ss


def simulate_spring_drive(model: FrictionModel, drive_speed, spring_stiffness: float, duration: float,
                          mass: float = 1.0, h: float = 1e-4, preload: float = 0.0, damping: float = 0.0,
                          record_every: int = 10) -> dict:
    """Mass pulled through a spring (and optional parallel dashpot) whose far end moves at ``drive_speed``.

    One run per drive speed: ``m*xddot = preload + k_s*(V*t - x) + c*(V - xdot) - F``,
    the plant step :func:`plant_step` with the spring force as the applied
    force. Returns ``t`` and arrays ``(B, n_rec)`` ``x, v, friction, spring``
    (the pulling force) sampled every ``record_every`` steps.
    """
    instance("model", model, FrictionModel)
    speeds = as_finite_array("drive_speed", drive_speed, ndim=1)
    if speeds.size == 0:
        raise ValueError("drive_speed must hold at least one speed")
    k_s, duration = positive("spring_stiffness", spring_stiffness), positive("duration", duration)
    mass, h = positive("mass", mass), positive("h", h)
    preload = finite("preload", preload)
    damping = as_finite_array("damping", damping)
    if damping.shape not in ((), speeds.shape):
        raise ValueError(f"damping must be a scalar or one value per drive speed {speeds.shape}, got {damping.shape}")
    damping = np.broadcast_to(damping, speeds.shape).astype(float)
    if np.any(damping < 0):
        raise ValueError(f"damping must be >= 0, got {damping}")
    every = positive_int("record_every", record_every)
    steps = duration / h
    allocation(f"a spring-driven run of duration {duration:g} s at h = {h:g} s ({steps:.3g} steps, "
               f"{speeds.size} run(s))", speeds.size * steps / every, "shorten duration, or a larger h or record_every")
    if steps < every:
        raise ValueError(f"duration ({duration:g} s) must hold at least record_every = {every} steps of h = {h:g} s")
    model.check_batch(speeds.size)
    try:
        check_step(model, mass, h, extra_stiffness=k_s)
    except ValueError as exc:
        raise ValueError(f"spring_stiffness {k_s:g} N/m with h = {h:g} s: {exc}") from None
    if np.any(damping * h / mass >= STABILITY_LIMIT):
        raise ValueError(f"damping {float(np.max(damping)):g} N s/m with h = {h:g} s and mass {mass:g} kg is beyond "
                         f"the integrator's limit c*h/m < {STABILITY_LIMIT:g} (use a smaller h)")
    n = int(round(duration / h))
    state = model.initial_state(speeds.size)
    xs, vs, fs, ss = compiled(_spring_drive, model)(model.params_tuple(), state, speeds, k_s, damping,
                                                    preload, mass, h, n, every)
    t = (np.arange(xs.shape[1]) + 1) * every * h
    return {"t": t, "x": xs, "v": vs, "friction": fs, "spring": ss}
