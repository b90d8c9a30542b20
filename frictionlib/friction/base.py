"""The one stepping interface shared by every friction model.

A friction model is a batch of independent runs. Its state is a tuple of numpy
arrays whose first axis is the batch (length ``B``). One step advances all runs::

    force = model.step(state, dx, v, h)

with ``dx`` the position increment over the step (shape ``(B,)``), ``v`` the
velocity at the end of the step, and ``h`` the step length in seconds. The
state is updated in place and the friction force at the end of the step is
returned.

Underneath, each model provides a numba kernel with the fixed signature
``kernel(params, state, dx, v, h, force_out)``; ``params`` is a tuple of numpy
arrays. Every parameter array has a leading axis of length 1 (shared by all
runs) or ``B`` (one value per run); kernels pick row ``b`` or row 0
accordingly, so a batch can sweep parameters. Because the kernel is a plain
compiled function, the plant integrator (:func:`frictionlib.plant.advance`)
and the prescribed-motion driver (:meth:`FrictionModel.drive`) call it inside their own
compiled loops, and all models run at compiled speed through one code path.
"""
from __future__ import annotations

import abc
import hashlib
import inspect
import sys
import types

import numba
import numpy as np

from ..validation import allocation, as_finite_array, positive, positive_int

__all__ = ["FrictionModel", "batch_rows", "parameter_rows", "specialise"]


def batch_rows(arr, batch: int, name: str) -> np.ndarray:
    """Return a parameter as a 2-D array with leading axis 1 or ``batch``."""
    a = np.asarray(arr, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[0] not in (1, batch):
        raise ValueError(f"{name} must have leading axis 1 or {batch}, got shape {a.shape}")
    return np.ascontiguousarray(a)


def parameter_rows(params, cls, size_attr: str):
    """Normalise one parameter set or a sequence of them (one per run).

    Returns ``(rows, size)``: a tuple of ``cls`` instances and their common
    ``size_attr`` (number of elements or junctions), which every row must share
    so the kernel's state arrays are rectangular.
    """
    if not isinstance(params, (cls, list, tuple)):
        raise TypeError(f"params must be a {cls.__name__} or a non-empty sequence of {cls.__name__}, "
                        f"got {type(params).__name__}")
    rows = [params] if isinstance(params, cls) else list(params)
    if not rows or not all(isinstance(p, cls) for p in rows):
        raise ValueError(f"params must be a {cls.__name__} or a non-empty sequence of {cls.__name__}")
    sizes = {getattr(p, size_attr) for p in rows}
    if len(sizes) != 1:
        raise ValueError(f"params: all rows need the same {size_attr}, got {sorted(sizes)}")
    return tuple(rows), sizes.pop()


class FrictionModel(abc.ABC):
    """Base class: subclasses set ``kernel`` and implement ``params_tuple`` and ``initial_state``."""

    #: numba kernel ``kernel(params, state, dx, v, h, force_out)``
    kernel = None
    #: number of runs the parameters describe (1 = shared by any batch)
    n_param_rows: int = 1

    @abc.abstractmethod
    def params_tuple(self) -> tuple:
        """Parameters as a tuple of float64 arrays, as the kernel expects."""

    @abc.abstractmethod
    def initial_state(self, batch: int = 1) -> tuple:
        """A fresh (virgin, at rest) state for ``batch`` runs."""

    def presliding_stiffness(self) -> np.ndarray | None:
        """Total presliding stiffness per parameter row [N/m] (the stiffest the model gets), None if unknown.

        The plant integrator is stable for ``h*sqrt(k/m) < 2`` with this ``k``
        (checked by :func:`frictionlib.plant.check_step`).
        """
        return None

    def viscous_coefficient(self) -> np.ndarray | None:
        """The viscous friction coefficient per parameter row [N s/m], None if the model states none.

        It is the part of the friction a linear analysis of the loop keeps
        (:mod:`frictionlib.stability`) and the slope of the steady-sliding force at high speed.
        """
        return None

    def break_away_force(self) -> np.ndarray | None:
        """The quasi-static break-away force of a fresh surface per parameter row [N], None if unknown:
        the largest friction the model holds before it slides under a slowly rising force."""
        return None

    def check_batch(self, batch: int) -> int:
        """``batch`` as an int: a positive integer, and 1 or the number of parameter rows (else an error)."""
        batch = positive_int("batch", batch)
        allocation(f"a state of batch {batch}", batch, "a smaller batch")
        if self.n_param_rows not in (1, batch):
            raise ValueError(
                f"{type(self).__name__} holds {self.n_param_rows} parameter rows; batch must be "
                f"1 or {self.n_param_rows}, got {batch}"
            )
        return batch

    def step(self, state: tuple, dx, v, h: float) -> np.ndarray:
        """Advance every run by one step; return the friction force (N) per run."""
        _check_state(state)
        dx = as_finite_array("dx", dx, ndim=1)
        v = as_finite_array("v", v, ndim=1)
        if dx.shape != v.shape or dx.shape[0] != state[0].shape[0]:
            raise ValueError(f"dx {dx.shape}, v {v.shape} and state batch {state[0].shape[0]} disagree")
        h = positive("h", h)
        force = np.empty_like(v)
        type(self).kernel(self.params_tuple(), state, dx, v, h, force)
        return force

    def drive(self, x, h: float, state: tuple | None = None) -> np.ndarray:
        """Friction along a prescribed motion.

        ``x`` has shape ``(n,)`` or ``(B, n)``: positions at steps ``0..n-1``
        (``x[..., 0]`` is the start). The velocity on each step is the backward
        difference. Returns forces of the same shape (the first sample is the
        force of the initial state at rest, 0 for a virgin state).
        """
        x = as_finite_array("x", x)
        squeeze = x.ndim == 1
        x2 = np.ascontiguousarray(np.atleast_2d(x))
        if x2.ndim != 2 or x2.shape[1] < 2:
            raise ValueError(f"x must have shape (n,) or (B, n) with n >= 2, got {x.shape}")
        h = positive("h", h)
        self.check_batch(x2.shape[0])
        if state is None:
            state = self.initial_state(x2.shape[0])
        _check_state(state)
        if state[0].shape[0] != x2.shape[0]:
            raise ValueError(f"state holds {state[0].shape[0]} runs, x {x2.shape[0]}")
        out = _driver(type(self).kernel)(self.params_tuple(), state, x2, h)
        return out[0] if squeeze else out


def _check_state(state) -> None:
    if not (isinstance(state, tuple) and state and all(isinstance(a, np.ndarray) and a.ndim >= 1 for a in state)):
        raise TypeError(f"state must be the tuple of arrays of the model's initial_state, got {type(state).__name__}")


_SPECIALISED: dict = {}


def _source_digest(modules) -> str:
    digest = hashlib.sha1()
    for name in modules:
        with open(inspect.getsourcefile(sys.modules[name]), "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()[:16]


def specialise(py_func, kernel, depends_on=(), nogil: bool = False):
    """A ``numba.njit(cache=True)`` copy of ``py_func`` in which the global name ``kernel`` is the given kernel.

    Why: a loop that takes the kernel as an argument compiles per kernel type
    but numba cannot load it from its disk cache in a new process (the type of
    a dispatcher argument is tied to the process), and a closure over the
    kernel is not cacheable either. A copy of the function with the kernel as
    a compile-time global is an ordinary cached function. Its cache name holds
    the kernel's name and a digest of the kernel's module source and of the
    modules in ``depends_on`` (numba does not track changes in called code),
    so an edited friction model never loads a stale loop.
    """
    key = (py_func, kernel, nogil)
    if key not in _SPECIALISED:
        target = kernel.py_func
        digest = _source_digest((target.__module__, *depends_on))
        globals_ = dict(py_func.__globals__, kernel=kernel)
        copy = types.FunctionType(py_func.__code__, globals_, py_func.__name__, py_func.__defaults__)
        copy.__qualname__ = f"{py_func.__qualname__}__{target.__module__.rsplit('.', 1)[-1]}_{target.__name__}_{digest}"
        copy.__module__ = py_func.__module__
        copy.__doc__ = py_func.__doc__
        _SPECIALISED[key] = numba.njit(cache=True, nogil=nogil)(copy)
    return _SPECIALISED[key]


def _drive_loop(params, state, x, h):
    """The prescribed-motion loop; ``kernel`` is bound by :func:`specialise`."""
    batch, n = x.shape
    out = np.zeros((batch, n))
    dx = np.empty(batch)
    v = np.empty(batch)
    f = np.empty(batch)
    for k in range(1, n):
        for b in range(batch):
            dx[b] = x[b, k] - x[b, k - 1]
            v[b] = dx[b] / h
        kernel(params, state, dx, v, h, f)  # noqa: F821 (bound by specialise)
        for b in range(batch):
            out[b, k] = f[b]
    return out


def _driver(kernel):
    """The compiled prescribed-motion loop for one kernel (cached on disk, see :func:`specialise`)."""
    return specialise(_drive_loop, kernel)
