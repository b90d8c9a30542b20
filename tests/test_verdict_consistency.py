"""One verdict per claim, plant and reading on every page.

Every verdict word a chapter glues for a claim comes from the scorecard's one rule
(:func:`frictionlib.book.scorecard.build`, :mod:`frictionlib.verdicts`). The glue names say
which claim, plant and reading it is: ``verdict_<claim>`` (the book's plant and reading),
``verdict_real_<claim>`` (the plant with real measured friction) and
``verdict_reading_<reading>__<claim>`` (the book's plant under another reading). This test
reads the glue check lines of every stored chapter and holds each to the scorecard; and no
markdown cell types a verdict word where a claim's verdict belongs.
"""
import ast
import re

import pytest

import book
from frictionlib import verdicts
from frictionlib.book import scorecard
from frictionlib.book.config import BookConfig

NAME = re.compile(r"^verdict_(?:(?P<real>real)_|reading_(?P<reading>[a-z0-9_]+?)__)?(?P<claim>[a-z0-9_]+)$")
#: a typed verdict: a bold sentence ending with a verdict word, "...: reproduces.**"
TYPED = re.compile(r":\s*(reproduces|does not reproduce|partly|undecided)\.?\*\*", re.I)


@pytest.fixture(scope="module")
def card():
    return scorecard.build(BookConfig.load()).set_index("id")


def _glued_verdicts():
    for name in book.chapter_names():
        nb = book.load(book.notebook_path(name))
        for cell in nb["cells"]:
            if cell["cell_type"] != "code":
                continue
            for key, value in book.glue_lines(cell).items():
                m = NAME.match(key)
                if m:
                    yield name, key, m, ast.literal_eval(value)


def test_the_name_pattern_reads_plant_and_reading():
    m = NAME.match("verdict_reading_fast_period__t2_ff_equal")
    assert (m["reading"], m["claim"], m["real"]) == ("fast_period", "t2_ff_equal", None)
    m = NAME.match("verdict_real_t3_ff")
    assert (m["real"], m["claim"]) == ("real", "t3_ff")


def test_every_glued_verdict_is_the_scorecards(card):
    seen = 0
    for chapter, key, m, word in _glued_verdicts():
        claim = m["claim"]
        assert claim in card.index, f"{chapter}: {key} names no claim of data/scorecard.json"
        assert word in verdicts.VERDICTS, f"{chapter}: {key} = {word!r} is no verdict word"
        if m["real"]:
            expected = card.loc[claim, "real_verdict"]
        elif m["reading"]:
            expected = card.loc[claim, "readings"].get(m["reading"])
        else:
            expected = card.loc[claim, "verdict"]
        assert word == expected, f"{chapter}: {key} = {word!r}, the scorecard says {expected!r}"
        seen += 1
    assert seen >= 10, "the chapters glue their verdicts from the scorecard (verdict_<claim>)"


def test_no_chapter_types_a_verdict():
    typed = []
    for name in book.chapter_names():
        for cell in book.load(book.notebook_path(name))["cells"]:
            if cell["cell_type"] == "markdown":
                typed += [f"{name}: {m.group(0)}" for m in TYPED.finditer(book.text(cell["source"]))]
    assert not typed, f"typed verdicts (glue verdict_<claim> from the scorecard instead): {typed}"
