"""Verdicts decided on intervals: one rule for every claim, comparison and summary the book states.

A claim about a measured quantity is decided on the quantity's 95 % interval,
never on its point value alone, and has three outcomes:

- ``reproduces``: the whole interval satisfies the claim;
- ``does not reproduce``: the whole interval violates it;
- ``undecided``: the interval straddles the boundary, so more runs (or a
  longer record) would be needed to decide.

Three kinds of claim use it:

- :func:`equivalence`, a quantitative claim ("the ratio is 4.42"): an
  equivalence test against a tolerance band ``target * (1 +- tolerance)``.
  It reproduces when the interval lies inside the band, does not when it lies
  wholly outside, and is undecided otherwise. An interval wider than the band
  can therefore never reproduce: resolution comes before conclusions.
- :func:`threshold`, a qualitative claim ("P+FF is very sensitive", read as a
  factor of at least 2): the interval against a threshold, from above or below.
- :func:`check`, a computed yes/no (a picture's feature is present or not).

:func:`compare` decides a comparative sentence between two independent
intervals ("A exceeds B", or "within the noise" when they overlap), and
:func:`first_decided` the first level of a sweep at which one curve is
decidedly above another. :func:`across_readings` summarises the verdicts of
one claim under several readings of the paper.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

__all__ = ["REPRODUCES", "DOES_NOT", "UNDECIDED", "VERDICTS", "ABOVE", "BELOW", "WITHIN_NOISE", "RELATIONS",
           "Estimate", "equivalence", "threshold", "check", "compare", "first_decided", "across_readings",
           "AcrossReadings", "shares"]

REPRODUCES = "reproduces"
DOES_NOT = "does not reproduce"
UNDECIDED = "undecided"
#: the three verdict words, in the order tables count them
VERDICTS = (REPRODUCES, DOES_NOT, UNDECIDED)

ABOVE = "above"
BELOW = "below"
WITHIN_NOISE = "within the noise"
#: the three outcomes of :func:`compare`
RELATIONS = (ABOVE, BELOW, WITHIN_NOISE)


def _finite(name: str, x) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a number, got {x!r}") from exc
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return v


@dataclass(frozen=True)
class Estimate:
    """A measured quantity: ``value`` with its 95 % interval ``[low, high]``.

    An exact quantity (a computed constant, no sampling) has ``low == high == value``;
    build it with :meth:`exact`. NaN or infinite ends, or ``low <= value <= high``
    violated, are refused.
    """

    value: float
    low: float
    high: float

    def __post_init__(self):
        v = _finite("value", self.value)
        lo = _finite("low", self.low)
        hi = _finite("high", self.high)
        if not lo <= v <= hi:
            raise ValueError(f"an estimate needs low <= value <= high, got {lo} <= {v} <= {hi}")
        object.__setattr__(self, "value", v)
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)

    @classmethod
    def exact(cls, value) -> "Estimate":
        """A quantity known without sampling error (its interval is the point)."""
        v = _finite("value", value)
        return cls(v, v, v)

    @property
    def width(self) -> float:
        return self.high - self.low


def _tolerance(tolerance) -> float:
    tol = _finite("tolerance", tolerance)
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tolerance must be in (0, 1), got {tolerance!r}")
    return tol


def equivalence(estimate: Estimate, target, tolerance) -> str:
    """The equivalence verdict of ``estimate`` against ``target * (1 +- tolerance)``.

    ``target`` must be positive (the claims are ratios, errors and exponents).
    """
    t = _finite("target", target)
    if t <= 0.0:
        raise ValueError(f"target must be > 0 for a relative tolerance band, got {target!r}")
    tol = _tolerance(tolerance)
    band_low, band_high = t * (1.0 - tol), t * (1.0 + tol)
    if band_low <= estimate.low and estimate.high <= band_high:
        return REPRODUCES
    if estimate.high < band_low or estimate.low > band_high:
        return DOES_NOT
    return UNDECIDED


def threshold(estimate: Estimate, level, side: str) -> str:
    """The verdict of a qualitative claim "the quantity is ``side`` ``level``".

    ``side="above"``: reproduces when the whole interval is above ``level``
    (``low > level``), does not when it is at or below it (``high <= level``).
    ``side="below"`` is the mirror image. Otherwise undecided.
    """
    lv = _finite("level", level)
    if side == ABOVE:
        if estimate.low > lv:
            return REPRODUCES
        return DOES_NOT if estimate.high <= lv else UNDECIDED
    if side == BELOW:
        if estimate.high < lv:
            return REPRODUCES
        return DOES_NOT if estimate.low >= lv else UNDECIDED
    raise ValueError(f"side must be {ABOVE!r} or {BELOW!r}, got {side!r}")


def check(value) -> str:
    """The verdict of a computed yes/no (1 or 0; True or False)."""
    if isinstance(value, bool):
        return REPRODUCES if value else DOES_NOT
    v = _finite("value", value)
    if v not in (0.0, 1.0):
        raise ValueError(f"a check must be 0 or 1, got {value!r}")
    return REPRODUCES if v == 1.0 else DOES_NOT


def compare(a: Estimate, b: Estimate) -> str:
    """Whether ``a`` is decidedly above or below ``b``, or the two are within the noise.

    For two independently estimated quantities: ``above`` when ``a``'s whole
    interval lies above ``b``'s, ``below`` when it lies below, ``within the
    noise`` when the intervals overlap. (Quantities measured on the same runs
    are better compared through the interval of their paired ratio with
    :func:`threshold` at 1.)
    """
    if a.low > b.high:
        return ABOVE
    if a.high < b.low:
        return BELOW
    return WITHIN_NOISE


def first_decided(levels: Sequence, a: Sequence[Estimate], b: Sequence[Estimate], relation: str = ABOVE):
    """The first level of a sweep from which ``a`` is decidedly ``relation`` ``b`` at every later level.

    Returns ``(index, level)``, or ``None`` when no level qualifies (the curves
    stay within the noise, or the relation does not persist to the end of the
    sweep). Persistence matters: a single noisy level does not make a crossing.
    """
    if relation not in (ABOVE, BELOW):
        raise ValueError(f"relation must be {ABOVE!r} or {BELOW!r}, got {relation!r}")
    n = len(levels)
    if len(a) != n or len(b) != n:
        raise ValueError(f"levels, a and b must have the same length, got {n}, {len(a)}, {len(b)}")
    found = None
    for i in range(n - 1, -1, -1):
        if compare(a[i], b[i]) != relation:
            break
        found = i
    return None if found is None else (found, levels[found])


@dataclass(frozen=True)
class AcrossReadings:
    """One claim's verdicts under several readings, summarised."""

    holds: tuple[str, ...]
    fails: tuple[str, ...]
    undecided: tuple[str, ...]

    @property
    def kind(self) -> str:
        """``all``, ``none`` or ``some``: under how many readings tried the claim reproduces."""
        if not self.holds:
            return "none"
        return "all" if not self.fails and not self.undecided else "some"

    def text(self, labels: Mapping[str, str] | None = None) -> str:
        """The summary sentence: ``holds under every reading tried``, ``holds under no reading tried``,
        ``holds only under X`` or, where most readings hold, ``holds under every reading tried except Y``
        (an undecided reading named in brackets)."""
        name = (lambda k: labels.get(k, k)) if labels else (lambda k: k)

        def join(keys):
            words = [name(k) for k in keys]
            return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]

        if self.kind == "all":
            return "holds under every reading tried"
        if self.kind == "none":
            text = "holds under no reading tried"
            return text + (f" (undecided under {join(self.undecided)})" if self.undecided else "")
        tail = f" (undecided under {join(self.undecided)})" if self.undecided else ""
        if len(self.holds) > len(self.fails) + len(self.undecided):
            # most readings hold: name the exceptions, not the majority
            if self.fails:
                return f"holds under every reading tried except {join(self.fails)}{tail}"
            return f"holds under every reading tried where it is decided{tail}"
        return f"holds only under {join(self.holds)}{tail}"


def across_readings(verdicts: Mapping[str, str]) -> AcrossReadings:
    """Summarise ``{reading: verdict}`` (insertion order kept) for one claim."""
    if not verdicts:
        raise ValueError("verdicts must name at least one reading")
    bad = {k: v for k, v in verdicts.items() if v not in VERDICTS}
    if bad:
        raise ValueError(f"verdicts must be among {VERDICTS}, got {bad}")
    pick = lambda word: tuple(k for k, v in verdicts.items() if v == word)  # noqa: E731
    return AcrossReadings(pick(REPRODUCES), pick(DOES_NOT), pick(UNDECIDED))


def shares(verdicts: Sequence[str]) -> dict[str, float]:
    """The share of each verdict word in a list of verdicts (e.g. over the setups of a study)."""
    n = len(verdicts)
    if n == 0:
        raise ValueError("verdicts must not be empty")
    bad = sorted({v for v in verdicts if v not in VERDICTS})
    if bad:
        raise ValueError(f"verdicts must be among {VERDICTS}, got {bad}")
    return {word: sum(v == word for v in verdicts) / n for word in VERDICTS}
