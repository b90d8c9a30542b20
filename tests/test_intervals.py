"""The book's one interval notation, ``point [low, high]``: the formatter and the stored chapters.

:func:`frictionlib.book.display.interval_text` writes every number with an
interval. Its contract, checked on arbitrary inputs with hypothesis: the printed
point lies inside the printed interval, and the printed ends differ whenever the
interval has a width. The scan then reads every stored chapter (markdown, text
outputs, glued texts) for an interval written ``x [a, b]`` whose printed point
lies outside its printed ends, or whose ends print alike, and for the other
notations the book no longer uses (``x ± h``, ``x (a–b)``).
"""
from __future__ import annotations

import math
import re

import pytest
from hypothesis import assume, example, given, settings, strategies as st

from frictionlib.book import display
import book

finite = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False)


def _parse(text: str) -> tuple[float, float, float]:
    m = re.fullmatch(r"(\S+)[ \u00a0]\[(\S+),\u00a0(\S+)\](?:\u00a0.*)?", text)
    assert m, f"not 'point [low, high]': {text!r}"
    return tuple(float(g) for g in m.groups())


@settings(max_examples=400, deadline=None)
@given(st.lists(finite, min_size=3, max_size=3))
@example([1.0075, 0.990, 1.025])        # Table 3's P+FF noise ratio, once printed "1.01 [0.99, 1]"
@example([0.995, 0.976, 1.014])
@example([11.5, 11.4, 11.7])
@example([0.102, 0.093, 0.111])
@example([0.0, -1e-9, 1e-9])
@example([1e12, 1e12 - 0.001, 1e12 + 0.001])
def test_printed_point_lies_inside_the_printed_interval(values):
    low, point, high = sorted(values)
    assume(low < high)
    p, lo, hi = _parse(display.interval_text(point, low, high))
    assert lo <= p <= hi
    assert lo < hi, "the printed ends must be told apart when the interval has a width"
    assert lo <= low and high <= hi, "the ends are rounded outwards"


@given(finite)
def test_a_degenerate_interval_prints_its_point_alone(x):
    assert "[" not in display.interval_text(x, x, x)


@pytest.mark.parametrize("point, low, high", [(1.0, 1.1, 1.2), (1.3, 1.1, 1.2), (math.nan, 0.0, 1.0),
                                              (0.5, 0.0, math.inf)])
def test_interval_text_refuses_a_point_outside_or_non_finite_numbers(point, low, high):
    with pytest.raises(ValueError, match="interval|finite"):
        display.interval_text(point, low, high)


def test_interval_cell_shows_undefined_estimates_as_the_reader_should_see_them():
    assert display.interval_cell(math.nan, math.nan, math.nan) == display.EMPTY_CELL
    assert display.interval_cell(math.inf) == "∞"
    assert display.interval_cell(4.5) == "4.5" and display.interval_cell(7.7081, sig=3) == "7.71"
    assert display.interval_cell(1.0134, 1.0061, 1.0206) == display.interval_text(1.0134, 1.0061, 1.0206)
    assert display.interval_cell(3.61, 3.53, 3.69, unit="µm") == "3.61 [3.53,\u00a03.69]\u00a0µm"
    with pytest.raises(TypeError, match="numbers"):
        display.interval_cell("1.0", "x", 2)


def test_plus_minus_is_gone():
    assert not hasattr(display, "plus_minus")


# ---- the stored chapters ------------------------------------------------------------------------------

_NUM = r"-?\d+(?:\.\d+)?"
#: ``x [a, b]`` (brackets possibly escaped for markdown, spaces possibly no-break)
_INTERVAL = re.compile(rf"(?<![\w.\]])({_NUM})\s*\\?\[\s*({_NUM})\s*,\s*({_NUM})\s*\\?\]")
#: the notations the book no longer uses for an estimate: ``x ± h`` and ``x (a–b)``
_OTHER = [re.compile(rf"(?<![\w.])\d+(?:\.\d+)?[ \u00a0]?±[ \u00a0]?\d"), re.compile(rf"\d\s*\({_NUM}\s*–\s*{_NUM}\)")]


def _texts(nb: dict):
    """Every text a reader can see in a stored chapter: markdown, text outputs, glued texts."""
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "markdown":
            yield i, book.text(cell["source"])
            continue
        if cell["cell_type"] != "code":
            continue
        for output in cell.get("outputs", []):
            if "text" in output:
                yield i, book.text(output["text"])
            for mime in ("text/plain", "text/markdown"):
                if mime in output.get("data", {}):
                    yield i, book.text(output["data"][mime])


def interval_misprints(text: str) -> list[str]:
    """The intervals ``x [a, b]`` in ``text`` whose printed point lies outside ``[a, b]`` or whose ends
    print alike."""
    bad = []
    for m in _INTERVAL.finditer(text):
        x, a, b = (float(g) for g in m.groups())
        if not (a <= x <= b) or a == b:
            bad.append(m.group(0))
    return bad


def test_the_scan_finds_the_misprints_it_is_meant_to_find():
    assert interval_misprints("ratio 1.01 [0.99, 1] here") == ["1.01 [0.99, 1]"]
    assert interval_misprints("0.995 \\[0.98, 1\\]") == []
    assert interval_misprints("11.5\u00a0[11,\u00a011]") == ["11.5\u00a0[11,\u00a011]"]
    assert interval_misprints("gains = [1e2, 3e2] and x[0, 1] and 1.02 [0.99, 1.05]") == []
    assert _OTHER[0].search("102 ± 9") and _OTHER[1].search("1.013 (1.006–1.021)")
    assert not _OTHER[0].search("a band of ±1 standard deviation")


@pytest.mark.parametrize("name", book.chapter_names())
def test_stored_chapters_print_every_interval_with_its_point_inside(name):
    nb = book.load(book.notebook_path(name))
    bad = [f"cell {i}: {m!r}" for i, t in _texts(nb) for m in interval_misprints(t)]
    assert not bad, f"{name}: intervals whose printed point lies outside them: {bad}"


@pytest.mark.parametrize("name", book.chapter_names())
def test_stored_chapters_write_intervals_one_way(name):
    nb = book.load(book.notebook_path(name))
    bad = [f"cell {i}: {m.group(0)!r}" for i, t in _texts(nb) for p in _OTHER for m in p.finditer(t)]
    assert not bad, f"{name}: an interval written other than 'point [low, high]': {bad[:8]}"


def test_landing_page_intervals():
    text = (book.ROOT / "intro.md").read_text()
    assert not interval_misprints(text)
    assert not [m.group(0) for p in _OTHER for m in p.finditer(text)]
