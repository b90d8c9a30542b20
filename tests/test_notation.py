"""One meaning per symbol: the notation page, the symbols the chapters no longer use for a second
meaning, and the paper's numbers quoted as the paper prints them."""
import math
import re

import pytest
import yaml

import book
from frictionlib.book import paper

#: (pattern in a chapter's markdown math, the chapters that may use it, what it would mean elsewhere)
RETIRED = [
    (r"\\kappa(?![a-zA-Z])", {"01_derivation"}, "the paper's switching gain: the v1 law's coefficient is \\gamma"),
    (r"\\delta(?![a-zA-Z])", {"06_boundary_layer"}, "the sampling step: Stribeck exponent \\xi, v1 tolerance \\epsilon"),
    (r"K_p(?![a-zA-Z])", {"03_smc_tuning", "03b_readings", "05_noise_robustness", "10_study"},
     "the proportional gain: the sliding switching gain is K_{\\mathrm{sl}}"),
    (r"K_s(?![a-zA-Z])", set(), "K_s: the presliding switching gain is K_{\\mathrm{pre}}"),
]


def _markdown(name: str) -> str:
    nb = book.load(book.notebook_path(name))
    return "\n".join(book.text(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")


def _math(text: str) -> str:
    return " ".join(re.findall(r"\$\$.*?\$\$|\$[^$]*\$", text, flags=re.S))


@pytest.mark.parametrize("name", book.chapter_names())
def test_a_retired_symbol_keeps_its_one_meaning(name):
    math_text = _math(_markdown(name))
    bad = [f"{pat!r} ({why})" for pat, allowed, why in RETIRED if name not in allowed and re.search(pat, math_text)]
    assert not bad, f"{name} uses a symbol with another meaning in the book: {bad}"


def test_the_stribeck_static_level_is_not_the_smcs_estimate():
    # chapter 2's GMS Stribeck curve writes its static level F_st; F_s is the SMC's sliding estimate
    assert not re.search(r"F_s(?![a-zA-Z_])", _math(_markdown("02_friction_models")))


def test_the_notation_page_is_in_the_reference_part_before_the_api():
    toc = yaml.safe_load((book.ROOT / "_toc.yml").read_text())
    files = [c["file"] for c in toc["parts"][-1]["chapters"]]
    assert files.index("notation") < files.index("api")
    page = (book.ROOT / "notation.md").read_text()
    for symbol in (r"\gamma", r"\epsilon", r"F_{\mathrm{st}}", r"\xi", r"k_\Sigma", r"K_{\mathrm{sl}}", r"\kappa"):
        assert symbol in page, f"the notation page does not define {symbol}"
    assert page.count("**departs**") >= 2, "the page must say where it departs from the paper's notation"


@pytest.mark.parametrize("value, text", [(0.1705, "0.1705\u00a0mm"), (0.061, "0.061\u00a0mm"), (0.2009, "0.2009\u00a0mm"),
                                         (2.0, "2\u00a0mm")])
def test_a_paper_number_is_quoted_with_the_papers_digits(value, text):
    assert paper.as_printed(value) == text
    assert paper.as_printed(value * 1e-3, si=True) == text      # from metres, the conversion's residue removed
    assert paper.as_printed(value, None) == text.split("\u00a0")[0]


@pytest.mark.parametrize("bad, error", [(math.nan, ValueError), (-0.1, ValueError), ("0.17", TypeError)])
def test_as_printed_refuses_what_the_paper_cannot_print(bad, error):
    with pytest.raises(error):
        paper.as_printed(bad)


def test_every_number_of_paper_results_json_prints_as_stored():
    from frictionlib.book.config import BookConfig

    tables = BookConfig.load().paper
    for table in ("table2", "table3", "figure9"):
        for row, errors in tables[table].items():
            if isinstance(errors, dict):
                for value in errors.values():
                    assert float(paper.as_printed(value, None)) == value
