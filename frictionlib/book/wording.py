"""Comparative words of the prose, decided on intervals.

A chapter that says one measured quantity is larger than, exceeds or overtakes
another does not write the word: it glues the word this module computes with
:func:`frictionlib.verdicts.compare` (or :func:`~frictionlib.verdicts.first_decided`
for a sweep), so the sentence says "within the noise" where the two intervals
overlap and can never contradict its own table.

- :func:`relation_word` gives the word for one comparison, in the sentence's own
  vocabulary (``"larger than"`` / ``"smaller than"``, ``"beats"`` / ``"loses to"``, ...).
- :func:`levels_text` words the relation along a sweep, grouping consecutive levels
  that share it ("within the noise of it at 1 and 2 times, below it at 4 and 8 times, ...").
"""
from __future__ import annotations

from collections.abc import Sequence

from frictionlib.verdicts import ABOVE, BELOW, RELATIONS, WITHIN_NOISE, Estimate, compare

__all__ = ["estimate", "relation_word", "levels_text"]


def estimate(value) -> Estimate:
    """An :class:`~frictionlib.verdicts.Estimate` from ``(point, low, high)``, an Estimate, or a plain number
    (an exact quantity)."""
    if isinstance(value, Estimate):
        return value
    if isinstance(value, (tuple, list)):
        if len(value) != 3:
            raise ValueError(f"an estimate is (point, low, high), got {len(value)} numbers: {value!r}")
        return Estimate(*value)
    return Estimate.exact(value)


def relation_word(a, b, above: str, below: str, within: str = WITHIN_NOISE) -> str:
    """``above`` when ``a`` is decidedly above ``b``, ``below`` when decidedly below, otherwise ``within``.

    Parameters
    ----------
    a, b : Estimate, (point, low, high) or float
        The two quantities (a float is exact).
    above, below, within : str
        The sentence's words for the three outcomes of :func:`frictionlib.verdicts.compare`.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If an estimate is malformed (its point outside its interval, a non-finite number).
    """
    words = {ABOVE: above, BELOW: below, WITHIN_NOISE: within}
    for name, word in words.items():
        if not isinstance(word, str) or not word.strip():
            raise ValueError(f"the word for {name!r} must be a non-empty string, got {word!r}")
    return words[compare(estimate(a), estimate(b))]


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def levels_text(levels: Sequence[float], relations: Sequence[str], words: dict | None = None,
                unit: str = "times") -> str:
    """The relation along a sweep in words, consecutive levels with the same relation grouped.

    ``levels_text([1, 2, 4], ["within the noise", "below", "above"])`` is
    ``"within the noise at 1 times, below at 2 times and above at 4 times"``. The
    last group, when it runs to the end of the sweep and has more than one level, reads
    ``from L times`` (the relation persists). ``words`` maps a relation (``above``,
    ``below``, ``within the noise``) to the sentence's phrase for it.

    Raises
    ------
    ValueError
        If the lengths differ, the sweep is empty, or a relation is not one of
        :data:`frictionlib.verdicts.RELATIONS`.
    """
    if len(levels) != len(relations):
        raise ValueError(f"levels and relations must have the same length, got {len(levels)} and {len(relations)}")
    if not levels:
        raise ValueError("levels must not be empty")
    bad = sorted({r for r in relations if r not in RELATIONS})
    if bad:
        raise ValueError(f"relations must be among {RELATIONS}, got {bad}")
    words = {**{r: r for r in RELATIONS}, **(words or {})}
    groups: list[list] = []
    for level, rel in zip(levels, relations):
        if groups and groups[-1][0] == rel:
            groups[-1][1].append(level)
        else:
            groups.append([rel, [level]])
    text = lambda x: f"{x:g}"  # noqa: E731
    parts = []
    for k, (rel, group) in enumerate(groups):
        if k == len(groups) - 1 and len(group) > 1 and k > 0:
            parts.append(f"{words[rel]} from {text(group[0])} {unit}")
        else:
            parts.append(f"{words[rel]} at {_join([text(x) for x in group])} {unit}")
    return _join(parts)
