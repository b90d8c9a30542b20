"""Parameter checks shared by every constructor and entry point in frictionlib.

Each check raises ``ValueError`` (a value out of range, NaN, inf, a wrong
shape) or ``TypeError`` (not a number at all) with a message that names the
offending parameter, so a bad input never turns into a silent NaN run or an
error from deep inside numpy.
"""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["as_array", "as_finite_array", "finite", "positive", "nonnegative", "fraction", "positive_array",
           "nonnegative_array", "integer", "positive_int", "nonnegative_int", "seed", "seeds", "one_of", "instance",
           "same_length", "per_run", "SEED_LIMIT"]


#: most values (e.g. runs x samples) one array sized by the caller's arguments may hold, checked before it is
#: allocated (8e8 bytes of float64; the book's largest batch, a chunk of the study, holds 8e6)
MAX_VALUES = 10 ** 8


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _not_a_number(value) -> str | None:
    """"a boolean" or "a string" if ``value`` is one or a (nested) list/tuple/array holds one (numpy would
    silently turn ``True`` into 1.0 and ``"2"`` into 2.0), else None."""
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if isinstance(value, (str, bytes)):
        return "a string"
    if isinstance(value, np.ndarray):
        if value.dtype == np.bool_:
            return "a boolean"
        if value.dtype.kind in "USO":
            return next(filter(None, (_not_a_number(v) for v in value.flat)), None)
        return None
    if isinstance(value, (list, tuple)):
        return next(filter(None, (_not_a_number(v) for v in value)), None)
    return None


def as_array(name: str, value, ndim: int | None = None, allow_inf: bool = False,
             allow_nan: bool = False) -> np.ndarray:
    """``value`` as a float64 array; refuses non-numbers (TypeError), NaN and inf (unless ``allow_nan`` /
    ``allow_inf``) and a wrong rank.

    Booleans are not numbers here (``True`` would silently become 1.0, e.g. a
    JSON ``true`` in a parameter file): a ``TypeError``.
    """
    if value is None or isinstance(value, (str, bytes, dict)):
        raise TypeError(f"{name} must be numeric, got {_describe(value)}")
    what = _not_a_number(value)
    if what:
        raise TypeError(f"{name} must be numeric, not {what}, got {_describe(value)}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(f"{name} must be numeric (a number or a rectangular array of numbers), "
                        f"got {_describe(value)}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    if not allow_nan and np.any(np.isnan(arr)):
        raise ValueError(f"{name} must be finite (no NaN{'' if allow_inf else ' or inf'}), got {_describe(value)}")
    if not allow_inf and np.any(np.isinf(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {_describe(value)}")
    return arr


def as_finite_array(name: str, value, ndim: int | None = None) -> np.ndarray:
    """A finite float64 array (see :func:`as_array`)."""
    return as_array(name, value, ndim)


def finite(name: str, value) -> float:
    """A finite scalar."""
    arr = as_array(name, value)
    if arr.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got shape {arr.shape}")
    return float(arr)


def positive(name: str, value) -> float:
    """A finite scalar > 0."""
    x = finite(name, value)
    if x <= 0:
        raise ValueError(f"{name} must be > 0, got {x}")
    return x


def nonnegative(name: str, value) -> float:
    """A finite scalar >= 0."""
    x = finite(name, value)
    if x < 0:
        raise ValueError(f"{name} must be >= 0, got {x}")
    return x


def fraction(name: str, value, inclusive: bool = False) -> float:
    """A finite scalar in (0, 1) (or [0, 1] with ``inclusive``)."""
    x = finite(name, value)
    ok = 0.0 <= x <= 1.0 if inclusive else 0.0 < x < 1.0
    if not ok:
        raise ValueError(f"{name} must be in {'[0, 1]' if inclusive else '(0, 1)'}, got {x}")
    return x


def positive_array(name: str, value, ndim: int | None = None) -> np.ndarray:
    """``value`` as a finite float array (of ``ndim`` dimensions if given) with every element > 0."""
    arr = as_array(name, value, ndim)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0 everywhere, got {_describe(value)}")
    return arr


def nonnegative_array(name: str, value, ndim: int | None = None) -> np.ndarray:
    """``value`` as a finite float array (of ``ndim`` dimensions if given) with every element >= 0."""
    arr = as_array(name, value, ndim)
    if np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0 everywhere, got {_describe(value)}")
    return arr


def integer(name: str, value) -> int:
    """An integral number (int, numpy integer, or a float with no fractional part); bool is refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, numbers.Real)):
        raise TypeError(f"{name} must be an integer, got {_describe(value)}")
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        if not np.isfinite(value) or float(value) != int(value):
            raise ValueError(f"{name} must be an integer, got {_describe(value)}")
    n = int(value)
    if abs(n) >= 2 ** 63:
        raise ValueError(f"{name} must be an integer below 2**63 in magnitude, got {_describe(value)}")
    return n


def positive_int(name: str, value) -> int:
    """An integer > 0."""
    n = integer(name, value)
    if n <= 0:
        raise ValueError(f"{name} must be a positive integer, got {_describe(value)}")
    return n


def nonnegative_int(name: str, value) -> int:
    """An integer >= 0."""
    n = integer(name, value)
    if n < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {_describe(value)}")
    return n


#: seeds are non-negative integers below 2**53 (exact in a float64 and in JSON)
SEED_LIMIT = 2 ** 53


def seed(name: str, value) -> int:
    """One random seed: a non-negative integer below 2**53."""
    s = nonnegative_int(name, value)
    if s >= SEED_LIMIT:
        raise ValueError(f"{name} must be below 2**53, got {s}")
    return s


def seeds(name: str, values, distinct: bool = True) -> tuple[int, ...]:
    """A non-empty 1-D sequence of seeds (distinct unless ``distinct=False``), as a tuple of ints."""
    if isinstance(values, (numbers.Number, np.generic, str, bytes)) or values is None:
        raise TypeError(f"{name} must be a sequence of integer seeds, got {_describe(values)}")
    try:
        items = list(values)
    except TypeError as exc:
        raise TypeError(f"{name} must be a sequence of integer seeds, got {_describe(values)}") from exc
    if not items:
        raise ValueError(f"{name} must not be empty")
    out = tuple(seed(f"{name}[{i}]", s) for i, s in enumerate(items))
    if distinct and len(set(out)) != len(out):
        raise ValueError(f"{name} must hold distinct seeds, got {list(out)}")
    return out


def boolean(name: str, value) -> bool:
    """A flag: ``True`` or ``False`` (a numpy bool too); anything else (``1``, ``"no"``, None) is a TypeError."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {_describe(value)}")
    return bool(value)


def one_of(name: str, value, choices) -> str:
    """``value`` must be one of ``choices`` (compared with ``==``)."""
    try:
        known = isinstance(value, (str, numbers.Number)) and value in tuple(choices)
    except TypeError:
        known = False
    if not known:
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {_describe(value)}")
    return value


def instance(name: str, value, cls, allow_none: bool = False):
    """``value`` must be an instance of ``cls`` (a class or a tuple of classes)."""
    if value is None and allow_none:
        return None
    if not isinstance(value, cls):
        names = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
        raise TypeError(f"{name} must be a {names}{' or None' if allow_none else ''}, got {type(value).__name__}")
    return value


def allocation(what: str, values: float, advice: str) -> None:
    """Refuse, before allocating, an array of more than :data:`MAX_VALUES` values (``values`` may be inf)."""
    if not values <= MAX_VALUES:
        raise ValueError(f"{what} would hold {values:.3g} values, more than the {MAX_VALUES:.0e} allowed ({advice})")


def steps(what: str, count: float, advice: str) -> None:
    """Refuse, before starting, a loop of more than :data:`MAX_VALUES` steps (``count`` may be inf)."""
    if not count <= MAX_VALUES:
        raise ValueError(f"{what} would take {count:.3g} steps, more than the {MAX_VALUES:.0e} allowed ({advice})")


def same_length(**arrays) -> int:
    """All 1-D arrays given by keyword have one length; return it."""
    lengths = {name: np.shape(a)[0] for name, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"inconsistent shapes: {lengths}")
    return next(iter(lengths.values()))


def per_run(name: str, value, batch: int, what: str = "run", strictly_positive: bool = False) -> np.ndarray:
    """A scalar or one value per run, returned as a ``(batch,)`` array, >= 0 (or > 0)."""
    arr = as_array(name, value)
    if arr.ndim == 0:
        arr = np.full(batch, float(arr))
    if arr.shape != (batch,):
        raise ValueError(f"{name} must be a scalar or hold one value per {what} ({batch}), got shape {arr.shape}")
    if np.any(arr <= 0 if strictly_positive else arr < 0):
        raise ValueError(f"{name} must be {'> 0' if strictly_positive else '>= 0'}, got {_describe(value)}")
    return arr
