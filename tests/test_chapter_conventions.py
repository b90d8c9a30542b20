"""The reader conventions of a converted chapter, read from its stored notebook (tests/book.py).

- machinery hidden: a cell that prints a figure fingerprint carries ``remove-stdout``
  (nbval still compares the text); a cell that only glues numbers for the prose (its outputs
  are glue records and check lines) carries ``remove-input`` and ``remove-stdout``, so the page
  shows no glue code; nothing is written to stderr;
- figures: every image is a numbered, captioned figure (``mystnb.figure`` with
  ``name`` and ``caption``), stored at twice the size it is shown and no wider
  than the figure column (frictionlib.book.style);
- tables: every table is a ``display.table(df, name=..., caption=...)`` output
  (a named ``{list-table}``), never a pandas HTML table;
- every named figure and table is cited in the chapter with ``{numref}``; a table shown
  without its number (``display.table(..., numbered=False)``, on the scorecard page) with
  ``{ref}`text <tab-...>```.
"""
from __future__ import annotations

import base64
import re
import struct

import pytest

import book
from frictionlib.book import display
from frictionlib.book import style

NAME = re.compile(r"^:name: (\S+)$", re.M)


def _png_width(data: str) -> int:
    raw = base64.b64decode(data)
    assert raw[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">I", raw[16:20])[0]


def _only_glues(cell: dict) -> bool:
    """Whether a code cell's outputs are glue records and glue check lines only (at least one)."""
    outputs = cell.get("outputs", [])
    printed = [line for line in book.stdout(cell).splitlines() if line.strip()]
    return bool(printed) and all(book.GLUE_LINE.match(line) for line in printed) and all(
        (o.get("output_type") == "stream" and o.get("name") == "stdout") or
        (o.get("output_type") == "display_data" and o.get("metadata", {}).get("scrapbook"))
        for o in outputs)


def convention_problems(nb: dict) -> list[str]:
    problems, names, unnumbered = [], [], []
    prose = "\n".join(book.text(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    for index, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        where = f"cell {index}"
        printed = book.stdout(cell).splitlines()
        if any(book.FINGERPRINT_LINE.match(line) for line in printed) and "remove-stdout" not in book.tags(cell):
            problems.append(f"{where}: prints a figure fingerprint but is not tagged remove-stdout")
        if _only_glues(cell) and not {"remove-input", "remove-stdout"} <= book.tags(cell):
            problems.append(f"{where}: only glues numbers but shows its code (tag it remove-input, remove-stdout)")
        for output in cell.get("outputs", []):
            if output.get("output_type") == "stream" and output.get("name") == "stderr" \
                    and "remove-stderr" not in book.tags(cell):
                problems.append(f"{where}: writes to stderr: {book.text(output['text'])[:80]!r}")
            data = output.get("data", {})
            if "image/png" in data:
                figure = cell.get("metadata", {}).get("mystnb", {}).get("figure", {})
                if not figure.get("name") or not figure.get("caption"):
                    problems.append(f"{where}: a figure without mystnb.figure name and caption")
                else:
                    names.append(figure["name"])
                shown = output.get("metadata", {}).get("image/png", {}).get("width")
                if shown is None:
                    problems.append(f"{where}: figure stored without its shown size (not 2x; use display.setup)")
                else:
                    if _png_width(book.text(data["image/png"])) < 2 * shown:
                        problems.append(f"{where}: figure stored at less than twice its shown {shown} px")
                    if shown > style.FIGURE_WIDTH_PX:
                        problems.append(f"{where}: figure {shown} px wide, the column takes {style.FIGURE_WIDTH_PX}")
            if "text/html" in data and "dataframe" in book.text(data["text/html"]):
                problems.append(f"{where}: a pandas table; show it with display.table(df, name=..., caption=...)")
            markdown = book.text(data.get("text/markdown", ""))
            if markdown.startswith("```{list-table}"):
                (unnumbered if display.UNNUMBERED_CLASS in markdown.split("\n\n", 1)[0] else names).extend(
                    NAME.findall(markdown))
    for name in names:
        if f"{{numref}}`{name}`" not in prose and not re.search(r"\{numref\}`[^`<]*<" + re.escape(name) + ">`", prose):
            problems.append(f"{name} is never cited with {{numref}}")
    for name in unnumbered:  # a table shown without its number is cited with a text of its own
        if not re.search(r"\{(?:ref|numref)\}`[^`<]+<" + re.escape(name) + ">`", prose):
            problems.append(f"{name} (shown without its number) is never cited with {{ref}}`text <{name}>`")
    return problems


@pytest.mark.parametrize("name", book.CONVERTED)
def test_a_converted_chapter_follows_the_reader_conventions(name):
    problems = convention_problems(book.load(book.notebook_path(name)))
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


def test_an_unhidden_fingerprint_and_an_uncited_figure_are_reported():
    nb = book.load(book.notebook_path("01_derivation"))
    cell = next(c for c in nb["cells"] if c.get("metadata", {}).get("mystnb", {}).get("figure"))
    figure_name = cell["metadata"]["mystnb"]["figure"]["name"]
    cell["metadata"]["tags"] = []
    for c in nb["cells"]:
        if c["cell_type"] == "markdown":
            c["source"] = book.text(c["source"]).replace(f"{{numref}}`{figure_name}`", "the figure")
    glue_cell = next(c for c in nb["cells"] if c["cell_type"] == "code" and _only_glues(c))
    glue_cell["metadata"]["tags"] = ["remove-stdout"]
    problems = convention_problems(nb)
    assert any("fingerprint" in p for p in problems), problems
    assert any(figure_name in p and "never cited" in p for p in problems), problems
    assert any("only glues numbers but shows its code" in p for p in problems), problems
