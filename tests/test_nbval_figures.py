"""nbval really checks figures: a changed curve must fail, the stored chapter must pass.

nbval ignores PNG data, so every figure prints a text fingerprint of its data
(frictionlib.book.plotting.show). These tests prove the mechanism end to end on
chapter 1: a copy with one plotted number changed fails nbval; the untouched
chapter passes.
"""
import json
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from book import notebook_path, run_nbval  # noqa: E402
from frictionlib.book.plotting import figure_fingerprint  # noqa: E402

CHAPTER = notebook_path("01_derivation")
FIGURE_NAME = "fig-switching-law"
ORIGINAL, MUTATED = "boundary_layer=1.0", "boundary_layer=1.2"


def _figure_cell(nb: dict) -> dict:
    for cell in nb["cells"]:
        if cell.get("metadata", {}).get("mystnb", {}).get("figure", {}).get("name") == FIGURE_NAME:
            return cell
    raise AssertionError(f"no cell with figure name {FIGURE_NAME} in {CHAPTER.name}")


def test_nbval_fails_when_a_plotted_number_changes(tmp_path):
    nb = json.loads(CHAPTER.read_text())
    cell = _figure_cell(nb)
    source = "".join(cell["source"])
    assert ORIGINAL in source, "the figure cell no longer holds the number this test mutates"
    cell["source"] = source.replace(ORIGINAL, MUTATED)
    copy = tmp_path / CHAPTER.name
    copy.write_text(json.dumps(nb))
    proc = run_nbval(copy)
    assert proc.returncode != 0, proc.stdout[-2000:]
    assert "failed" in proc.stdout


def test_nbval_passes_on_the_stored_chapter(tmp_path):
    copy = tmp_path / CHAPTER.name
    shutil.copy(CHAPTER, copy)
    proc = run_nbval(copy)
    assert proc.returncode == 0, proc.stdout[-3000:]


def test_nbval_fails_when_a_stored_table_cell_is_edited(tmp_path):
    """display.table stores text/markdown and text/plain; nbval compares both (not only printed text)."""
    for mime in ("text/markdown", "text/plain"):
        nb = json.loads(CHAPTER.read_text())
        output = next(o for c in nb["cells"] for o in c.get("outputs", [])
                      if "text/markdown" in o.get("data", {}))
        text = "".join(output["data"][mime])
        assert "62.25" in text, "the reaching-check table no longer holds the number this test edits"
        output["data"][mime] = text.replace("62.25", "62.35")
        copy = tmp_path / mime.replace("/", "_") / CHAPTER.name
        copy.parent.mkdir()
        copy.write_text(json.dumps(nb))
        proc = run_nbval(copy)
        assert proc.returncode != 0 and "failed" in proc.stdout, (mime, proc.stdout[-2000:])


def _line_figure(y):
    fig, ax = plt.subplots()
    ax.plot(np.arange(y.size), y, label="curve")
    ax.fill_between([0, 1], [0, 0], [1, 1])
    return fig


def test_fingerprint_sees_a_changed_curve_and_ignores_rounding_noise():
    y = np.sin(np.linspace(0, 6, 500))
    base = figure_fingerprint(_line_figure(y))
    assert figure_fingerprint(_line_figure(y * (1 + 1e-12))) == base
    assert figure_fingerprint(_line_figure(1.01 * y)) != base
    shifted = y.copy()
    shifted[200:260] += 0.2
    assert figure_fingerprint(_line_figure(shifted)) != base
    assert len(base) == 2  # one line for the curve, one for the filled area
    plt.close("all")
