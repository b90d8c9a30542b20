"""No result number is typed into the prose: the prose of a converted chapter holds numbers only
through ``{glue:text}``, apart from a short allowlist of setup constants and citations.

The scanner reads a chapter's markdown cells, its figure captions (cell
metadata) and its table captions (the ``{list-table}`` that display.table
stores) with the MyST parser the book uses, and looks at the prose only:
math, code, roles (``{glue:text}``, ``{numref}``, ``{cite}``, ``{eq}``), link
targets and labels are skipped. References are not results either: "eq. 5",
"eqs. 9, 16 and 18", "chapter 7", "(5)", "the paper's Figure 7". Every other
numeric literal fails unless :data:`ALLOWED` names it. Two more rules:

- a figure or table is "the paper's Figure N" / "the paper's Table N"; the
  book's own figures and tables are cited with ``{numref}``, never typed;
- a result must not hide inside math: ``$\\lambda = 300$`` fails (``= <number>``
  in inline math), unless :data:`ALLOWED_MATH` names it; ``= 0`` is structure
  (``$s = 0$``), not a result.
"""
from __future__ import annotations

import re

import pytest

import book

#: typed numbers allowed in the prose: "number unit" (or the number alone) -> why it is a constant
ALLOWED = {
    "2 Hz": "the cutoff of the paper's reference filter, a setup constant (data/reference_random.json)",
    "4th": "the order of the paper's reference filter (a 4th-order Butterworth), a setup constant",
    "1 kg": "the plant mass of the paper's setup and of the book's (data/setup.json)",
}
#: ``symbol = number`` allowed inside inline math: the math source -> why it is a constant
ALLOWED_MATH: dict[str, str] = {}

#: directives whose argument and body are prose (others, such as math or code, are skipped)
PROSE_DIRECTIVES = {"table", "list-table", "note", "admonition", "tip", "warning", "important", "seealso",
                    "margin", "sidebar", "topic", "dropdown", "attention", "caution", "hint", "epigraph"}

NUMBER = re.compile(r"(?<![\w.])[-+−]?\d+(?:[.,]\d+)*(?:[eE][-+]?\d+)?(?:st|nd|rd|th)?")
UNIT = re.compile(r"\s*(%|[A-Za-zµμ°Ω][\w/²³⁻¹µμ°]*)")
REFERENCE = re.compile(
    r"\b(?:eqs?\.|equations?|chapters?|sections?|figures?|figs?\.|tables?|§)\s*\(?\d+(?:\.\d+)?\)?"
    r"(?:\s*(?:,|and|or|to|–|-)\s*\(?\d+(?:\.\d+)?\)?)*|\(\d+\)", re.I)
TYPED_FIGURE = re.compile(r"\b(Figures?|Figs?\.|Tables?)\s+\d+", re.I)
MATH_RESULT = re.compile(r"(?<![<>!=])=\s*(?P<number>[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)(?![\w.])")
PLACEHOLDER = "\x00"


def _parser():
    from markdown_it.renderer import RendererHTML
    from myst_parser.config.main import MdParserConfig
    from myst_parser.parsers.mdit import create_md_parser

    return create_md_parser(MdParserConfig(enable_extensions={"dollarmath", "amsmath", "colon_fence",
                                                              "deflist"}), RendererHTML)


def prose_and_math(markdown: str, md=None) -> tuple[list[str], list[str]]:
    """The prose runs (math, code and roles replaced by a placeholder) and the inline math of ``markdown``."""
    md = md or _parser()
    prose, math = [], []
    for token in md.parse(markdown):
        if token.type == "inline":
            run = []
            for child in token.children or []:
                if child.type == "text":
                    run.append(child.content)
                elif child.type in ("softbreak", "hardbreak"):
                    run.append(" ")
                else:
                    if child.type == "math_inline":
                        math.append(child.content)
                    run.append(f" {PLACEHOLDER} ")
            prose.append("".join(run))
        elif token.type in ("fence", "colon_fence") and token.info.startswith("{"):
            name, _, argument = token.info[1:].partition("}")
            if name.strip() in PROSE_DIRECTIVES:
                body = "\n".join(line for line in token.content.split("\n") if not re.match(r"^:[\w-]+:", line))
                for part in (argument, body):
                    p, m = prose_and_math(part, md)
                    prose += p
                    math += m
    return prose, math


def typed_numbers(markdown: str, md=None) -> list[str]:
    """Every typed number of ``markdown`` that the rules above do not allow, with its context."""
    prose, math = prose_and_math(markdown, md)
    found = []
    for run in prose:
        for m in TYPED_FIGURE.finditer(run):
            if not run[max(0, m.start() - 12):m.start()].rstrip().endswith("paper's"):
                found.append(f"{m.group(0)!r} in {run.strip()[:80]!r}: cite the book's own with {{numref}}, "
                             "the paper's as \"the paper's Figure N\"")
        bare = REFERENCE.sub(lambda m: PLACEHOLDER * len(m.group(0)), run)
        for m in NUMBER.finditer(bare):
            unit = UNIT.match(bare, m.end())
            with_unit = f"{m.group(0)} {unit.group(1)}" if unit else m.group(0)
            if with_unit not in ALLOWED and m.group(0) not in ALLOWED:
                found.append(f"{m.group(0)!r} in {run.strip()[:80]!r}")
    for source in math:
        for m in MATH_RESULT.finditer(source):
            if float(m.group("number")) != 0 and source.strip() not in ALLOWED_MATH:
                found.append(f"${source}$: a number inside math; glue it outside the math")
    return found


def chapter_prose(nb: dict) -> list[tuple[str, str]]:
    """(where, markdown) of everything a reader reads as prose in a stored chapter."""
    parts = []
    for index, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "markdown":
            parts.append((f"cell {index}", book.text(cell["source"])))
            continue
        caption = cell.get("metadata", {}).get("mystnb", {}).get("figure", {}).get("caption")
        if caption:
            parts.append((f"cell {index} figure caption", caption))
        for output in cell.get("outputs", []):
            markdown = book.text(output.get("data", {}).get("text/markdown", ""))
            if markdown.startswith("```{list-table}"):
                parts.append((f"cell {index} table caption", markdown.split("\n", 1)[0] + "\n```"))
    return parts


@pytest.mark.parametrize("name", book.CONVERTED)
def test_no_result_number_is_typed_into_the_prose(name):
    md = _parser()
    found = [f"{where}: {hit}" for where, markdown in chapter_prose(book.load(book.notebook_path(name)))
             for hit in typed_numbers(markdown, md)]
    assert not found, f"{name}: typed numbers (glue them, or add a setup constant to ALLOWED):\n  " + \
        "\n  ".join(found)


def test_the_allowlist_is_short_and_says_why():
    assert len(ALLOWED) + len(ALLOWED_MATH) <= 12
    for entry, why in {**ALLOWED, **ALLOWED_MATH}.items():
        assert len(why) > 20, f"{entry!r}: say why it is a constant"


@pytest.mark.parametrize("markdown, flagged", [
    ("the P+FF ratio is 1.073 here", ["'1.073'"]),
    ("the layer is 20 µm thick", ["'20'"]),
    ("a gain of $\\lambda = 300$ 1/s", ["$\\lambda = 300$"]),
    ("Figure 7 shows the ripple", ["'Figure 7'"]),
    ("the mass is 2 kg", ["'2'"]),
    (":::{note}\nthe ratio is 0.996\n:::", ["'0.996'"]),
    ("```{list-table} RMS of 13.8 µm\n:name: tab-x\n\n* - a\n```", ["'13.8'"]),
    ("see [the 3rd part](#sec-2)", ["'3rd'"]),
])
def test_the_scanner_flags_typed_results(markdown, flagged):
    found = typed_numbers(markdown)
    for expected in flagged:
        assert any(expected in hit for hit in found), (markdown, found)


@pytest.mark.parametrize("markdown", [
    "the paper's eq. 5 and eqs. 9, 16 and 18 (chapter 7 of {cite}`slotine1991applied`)",
    "the paper's Figure 7 and the paper's Table 2; {numref}`fig-switching-law`",
    "a ratio of {glue:text}`ratio:.3g` and $s = 0$ and $|z| \\le 1$, see [the part](#sec-2)",
    "the 4th-order filter at 2 Hz on a 1 kg mass; `code 42`",
    "```{math}\nK = 300\n```",
    "the signum function (5) of the control law",
])
def test_the_scanner_passes_references_constants_and_glue(markdown):
    assert typed_numbers(markdown) == []
