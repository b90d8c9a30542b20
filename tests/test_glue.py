"""Every number glued into the prose is the number its cell printed, and nbval checks it.

``frictionlib.book.display.glue`` stores a glue record (what ``{glue:text}`` pastes)
and prints a check line ``glue name = value`` beside it, in a cell tagged
``remove-stdout``. Here, in every converted chapter (tests/book.py): each record
has its check line with the same text, each check line its record, each glued
name is glued once, every ``{glue:...}`` role of the prose names a record, and
the cells that glue hide their check lines. A copy of chapter 1 with one stored
glued value edited by hand fails both this check and nbval.
"""
from __future__ import annotations

import json
import re

import pytest

import book

GLUE_ROLE = re.compile(r"\{glue(?::\w+)?\}`([^`:]+)(?::[^`]*)?`")


def glue_problems(nb: dict) -> list[str]:
    """What is wrong with the glue of a stored notebook (empty when every glued value is checked)."""
    problems, glued = [], {}
    for index, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        records, lines = book.glue_records(cell), book.glue_lines(cell)
        for name, value in records.items():
            if name in glued:
                problems.append(f"cell {index}: {name!r} glued again (first in cell {glued[name]})")
            glued[name] = index
            if name not in lines:
                problems.append(f"cell {index}: {name!r} glued without its check line (use display.glue)")
            elif lines[name] != value:
                problems.append(f"cell {index}: {name!r} stored as {value!r} but printed as {lines[name]!r}")
        for name in lines.keys() - records.keys():
            problems.append(f"cell {index}: check line for {name!r} without a glue record")
        if records and "remove-stdout" not in book.tags(cell):
            problems.append(f"cell {index}: glues values but is not tagged remove-stdout")
    prose = "\n".join(book.text(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    for name in sorted(set(GLUE_ROLE.findall(prose)) - glued.keys()):
        problems.append(f"the prose pastes {name!r}, which no cell glues")
    return problems


@pytest.mark.parametrize("name", book.CONVERTED)
def test_every_glued_value_is_the_printed_value(name):
    nb = book.load(book.notebook_path(name))
    assert not glue_problems(nb), "\n".join(glue_problems(nb))


@pytest.mark.parametrize("name", book.CONVERTED)
def test_the_prose_of_a_converted_chapter_uses_glue(name):
    nb = book.load(book.notebook_path(name))
    assert any(book.glue_records(c) for c in nb["cells"] if c["cell_type"] == "code"), \
        f"{name} glues no number: its prose numbers must come from glue"


def _edit_first_glued_value(nb: dict) -> tuple[str, str]:
    for cell in nb["cells"]:
        for output in cell.get("outputs", []):
            scrapbook = output.get("metadata", {}).get("scrapbook")
            if scrapbook:
                key = scrapbook.get("mime_prefix", "") + "text/plain"
                old = book.text(output["data"][key])
                output["data"][key] = old + "1"  # 0.25 -> 0.251: a plausible hand edit
                return scrapbook["name"], old
    raise AssertionError("the chapter glues nothing")


def test_a_hand_edited_glued_value_fails_the_glue_check_and_nbval(tmp_path):
    source = book.notebook_path("01_derivation")
    nb = book.load(source)
    assert not glue_problems(nb)
    name, old = _edit_first_glued_value(nb)
    problems = glue_problems(nb)
    assert any(name in p and "printed as" in p for p in problems), problems
    copy = tmp_path / source.name
    copy.write_text(json.dumps(nb))
    proc = book.run_nbval(copy)
    assert proc.returncode != 0 and "failed" in proc.stdout, proc.stdout[-2000:]


def test_a_glued_value_without_its_check_line_or_tag_is_reported():
    nb = book.load(book.notebook_path("01_derivation"))
    cell = next(c for c in nb["cells"] if book.glue_records(c))
    name = next(iter(book.glue_records(cell)))
    cell["metadata"]["tags"] = []
    for output in cell["outputs"]:
        if output.get("output_type") == "stream":
            output["text"] = "".join(line for line in book.text(output["text"]).splitlines(True)
                                     if not line.startswith(f"glue {name} = "))
    problems = glue_problems(nb)
    assert any("without its check line" in p and name in p for p in problems), problems
    assert any("remove-stdout" in p for p in problems), problems
