"""The Stribeck curve, written once for every model and fit::

    s(v) = sign(v) * (Fc + (Fs - Fc) * exp(-(|v| / Vs)**delta))

``Fc`` is the Coulomb level, ``Fs`` the static (break-away) level, ``Vs`` the
Stribeck velocity and ``delta`` the shape exponent (2 in LuGre's benchmark).
:func:`stribeck_magnitude` is the compiled scalar that the friction kernels
(GMS, LuGre, the static map) call inside their loops; :func:`stribeck` is the
same function as a numpy ufunc (compiled from the same scalar, so both give
the same bits) for the models' methods and the fits.
"""
from __future__ import annotations

import numba
import numpy as np

__all__ = ["stribeck", "stribeck_magnitude", "stribeck_level"]


@numba.njit(cache=True)
def stribeck_magnitude(speed, Fc, Fs, Vs, delta):
    """``|s|`` at ``speed = |v| >= 0``: ``Fc + (Fs - Fc) * exp(-(speed/Vs)**delta)`` [N]."""
    return Fc + (Fs - Fc) * np.exp(-(speed / Vs) ** delta)


@numba.vectorize(["float64(float64, float64, float64, float64, float64)"], cache=True)
def _signed(v, Fc, Fs, Vs, delta):
    if v > 0.0:
        return stribeck_magnitude(v, Fc, Fs, Vs, delta)
    if v < 0.0:
        return -stribeck_magnitude(-v, Fc, Fs, Vs, delta)
    return 0.0


@numba.vectorize(["float64(float64, float64, float64, float64, float64)"], cache=True)
def _level(v, Fc, Fs, Vs, delta):
    return stribeck_magnitude(abs(v), Fc, Fs, Vs, delta)


def stribeck_level(v, Fc, Fs, Vs, delta) -> np.ndarray:
    """The magnitude ``|s(v)|`` [N] (``Fs`` at ``v = 0``), broadcasting over its arguments."""
    return _level(np.asarray(v, dtype=float), Fc, Fs, Vs, delta)


def stribeck(v, Fc, Fs, Vs, delta) -> np.ndarray:
    """Signed Stribeck curve ``s(v)`` [N] (0 at ``v = 0``), broadcasting over its arguments."""
    return _signed(np.asarray(v, dtype=float), Fc, Fs, Vs, delta)
