"""What a record did not identify, and why: :class:`NotIdentified` and :class:`IdentificationWarning`.

:func:`~frictionlib.identification.record_smc.identify_record` returns every
quantity the record identifies; each one it does not is a
:class:`NotIdentified` in its place, holding the reason (and, for a quantity
that is not resolved, the bound the record sets on it). Its ``value``,
``std``, ``ci_low`` and ``ci_high`` are NaN, so code that reads an estimate's
value sees a missing number, never a made-up one; :func:`identified` tells
the two apart. Things the caller should know about an identified result (a
direction that dropped out of the mass estimate, a presliding distance too
short to resolve) are issued as :class:`IdentificationWarning` and kept in
the result's ``warnings``.

The intervals of the identified quantities are bootstrap intervals: they
cover the noise of the record (and, for the maps, the spread between its
strokes), not the choice of the smoothing window or of the model, nor the
drift of a contact over time; two parts of a record, or two records, are the
sterner test.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

#: value of every numeric field of a quantity that is not identified
_NAN = float("nan")


class IdentificationWarning(UserWarning):
    """Something the caller of an identification should know about its (partial) result."""


@dataclass(frozen=True)
class NotIdentified:
    """A quantity the record does not identify: ``reason`` in words; ``bound``, for a quantity that is not
    resolved, the largest value the record allows (``None`` otherwise). ``std``, ``ci_low`` and ``ci_high``
    are NaN, and ``value`` too unless there is a bound (then it is the bound: see :attr:`value`)."""

    reason: str
    bound: float | None = None

    std = _NAN
    ci_low = _NAN
    ci_high = _NAN

    def __post_init__(self):
        if not isinstance(self.reason, str) or not self.reason:
            raise TypeError(f"reason must be a non-empty str, got {self.reason!r}")

    def __bool__(self) -> bool:
        return False

    @property
    def value(self) -> float:
        """NaN; for a quantity that is not resolved, its bound (the largest value the record allows), which is
        not an estimate (no interval; :func:`identified` is False)."""
        return _NAN if self.bound is None else float(self.bound)


def identified(quantity) -> bool:
    """True unless ``quantity`` is ``None`` or a :class:`NotIdentified`."""
    return quantity is not None and not isinstance(quantity, NotIdentified)


def warn(message: str, collected: list | None = None) -> None:
    """Issue ``message`` as an :class:`IdentificationWarning` and append it to ``collected``."""
    if collected is not None:
        collected.append(message)
    warnings.warn(message, IdentificationWarning, stacklevel=3)


__all__ = ["IdentificationWarning", "NotIdentified", "identified", "warn"]
