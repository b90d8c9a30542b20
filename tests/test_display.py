"""display.table, display.glue and the figure style: what a chapter shows, and the errors for bad input."""
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from IPython.core.interactiveshell import InteractiveShell  # noqa: E402
from IPython.utils.capture import capture_output  # noqa: E402

from frictionlib import units  # noqa: E402
from frictionlib.book import display  # noqa: E402
from frictionlib.book import plotting
from frictionlib.book import style  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def shell():
    return InteractiveShell.instance()


def _shown(df, **kw):
    with capture_output() as cap:
        display.table(df, **kw)
    (out,) = cap.outputs
    return out.data


def test_table_is_a_named_captioned_list_table_with_the_same_cells_as_text():
    df = pd.DataFrame({"scheme": ["P", "SMC"], "RMS error (µm)": [61.04321, np.nan], "runs": [3, 12]})
    data = _shown(df, name="tab-schemes", caption="Tracking error of each scheme.")
    md = data["text/markdown"]
    assert md.startswith("```{list-table} Tracking error of each scheme.\n:name: tab-schemes\n:header-rows: 1\n")
    assert md.rstrip().endswith("```")
    assert "* - scheme\n  - RMS error (µm)\n  - runs" in md
    assert "* - P\n  - 61.04\n  - 3" in md          # 4 significant figures, no row index
    assert "* - SMC\n  - –\n  - 12" in md           # NaN shows a dash
    plain = data["text/plain"].splitlines()
    assert plain[0] == "tab-schemes: Tracking error of each scheme."
    assert plain[2].split() == ["P", "61.04", "3"] and plain[3].split() == ["SMC", "–", "12"]
    assert "NaN" not in md + data["text/plain"] and "..." not in md


@pytest.mark.parametrize("empty", ["", "   ", "\u00a0", None, np.nan, pd.NA, "nan", "None"])
def test_every_empty_cell_shows_the_dash_in_both_forms(empty):
    df = pd.DataFrame({"quantity": ["gain", "seeds"], "unit": ["N/m", empty]}, dtype=object)
    header, rows = display.table_cells(df)
    assert rows == [["gain", "N/m"], ["seeds", display.EMPTY_CELL]]
    data = _shown(df, name="tab-units", caption="Units.")
    assert f"* - seeds\n  - {display.EMPTY_CELL}\n" in data["text/markdown"]
    assert data["text/plain"].splitlines()[-1].split() == ["seeds", display.EMPTY_CELL]


def test_every_stored_table_shows_no_blank_cell():
    """The chapters as stored: no list-table cell of a display.table output is blank (a stale chapter
    re-executed after display.table learned the dash passes)."""
    import book

    blank = re.compile(r"^(\* -|  -)\s*$", re.M)
    found = []
    for name in book.chapter_names():
        for cell in book.load(book.notebook_path(name))["cells"]:
            for output in cell.get("outputs", []):
                md = book.text(output.get("data", {}).get("text/markdown", ""))
                if md.startswith("```{list-table}") and blank.search(md):
                    found.append(f"{name}: {md.splitlines()[0][:70]}")
    assert not found, "tables with blank cells (re-execute the chapter):\n  " + "\n  ".join(found)


def test_an_unnumbered_table_carries_the_class_that_hides_its_number():
    df = pd.DataFrame({"a": [1.0]})
    assert ":class: frictionlib-table\n" in _shown(df, name="tab-a", caption="A.")["text/markdown"]
    md = _shown(df, name="tab-a", caption="A.", numbered=False)["text/markdown"]
    assert f":class: frictionlib-table {display.UNNUMBERED_CLASS}\n" in md
    css = (Path(__file__).resolve().parent.parent / "_assets" / "frictionlib.css").read_text()
    assert f"table.{display.UNNUMBERED_CLASS} caption .caption-number" in css


def test_a_meaningful_index_becomes_the_first_column():
    df = pd.DataFrame({"RMS (mm)": [0.061, 0.0138]}, index=pd.Index(["P", "SMC"], name="scheme"))
    header, rows = display.table_cells(df)
    assert header == ["scheme", "RMS (mm)"] and rows == [["P", "0.061"], ["SMC", "0.0138"]]
    header, rows = display.table_cells(df.reset_index())  # a plain 0..n-1 index is dropped
    assert header == ["scheme", "RMS (mm)"]


def test_table_escapes_markdown_outside_math_only():
    df = pd.DataFrame({"law": ["sign(s)*sdot", "f_hat [N]"], "$\\hat f$ (N)": ["$a_1 * b$", "x|y"]})
    md = _shown(df, name="tab-escape", caption="c")["text/markdown"]
    assert "sign(s)\\*sdot" in md and "f\\_hat \\[N\\]" in md and "$a_1 * b$" in md and "x\\|y" in md


@pytest.mark.parametrize("header, advice", [("error (um)", "µm"), ("lambda (1/s)", "symbol"),
                                            ("a (m/s^2)", "superscript"), ("v1 (mm/s)", "math")])
def test_table_refuses_ascii_spellings_in_headers(header, advice):
    with pytest.raises(ValueError, match=advice):
        _shown(pd.DataFrame({header: [1.0]}), name="tab-x", caption="c")


def test_table_headers_may_use_math_and_symbols():
    _shown(pd.DataFrame({"$\\lambda$ (1/s)": [1.0], "error (µm)": [2.0], "a (m/s²)": [3.0]}),
           name="tab-ok", caption="c")


@pytest.mark.parametrize("kw, match", [({"name": "Table 1", "caption": "c"}, "name"),
                                       ({"name": "tab-x", "caption": " "}, "caption"),
                                       ({"name": "tab-x"}, "caption")])
def test_table_needs_a_name_and_a_caption(kw, match):
    with pytest.raises(ValueError, match=match):
        display.table(pd.DataFrame({"a": [1.0]}), **kw)


def test_table_without_name_returns_the_rounded_frame_for_unconverted_chapters():
    out = display.table(pd.DataFrame({"a": [1.234567]}))
    assert out["a"].iloc[0] == 1.235


def test_glue_stores_the_rounded_value_and_prints_the_same_text():
    with capture_output() as cap:
        display.glue("ratio", np.float64(0.996123))
        display.glue("share", 37.7466, sig=2)
        display.glue("count", np.int64(10515))
        display.glue("mass", 2.0)
    records = [o.data["application/papermill.record/text/plain"] for o in cap.outputs]
    assert records == ["0.9961", "38", "10515", "2"]
    assert cap.stdout.splitlines() == ["glue ratio = 0.9961", "glue share = 38", "glue count = 10515",
                                       "glue mass = 2"]


@pytest.mark.parametrize("name, value, error", [("bad:name", 1.0, ValueError), ("ok", float("nan"), ValueError),
                                                ("ok", [1.0], TypeError), ("ok", True, TypeError)])
def test_glue_rejects_bad_input_naming_the_parameter(name, value, error):
    with pytest.raises(error, match="name|value"):
        display.glue(name, value)


def test_a_styled_figure_fits_the_column_and_passes_the_style_check():
    fig, ax = style.figure(aspect=0.5)
    ax.plot([0, 1], [0, 1], label="$\\lambda$")
    ax.set_xlabel("position (µm)")
    assert fig.get_figwidth() * style.DPI == pytest.approx(style.FIGURE_WIDTH_PX)
    assert style.problems(fig) == []
    plt.close(fig)


def test_the_style_check_names_what_is_wrong():
    fig, ax = style.figure()
    ax.set_xlabel("position (um)")
    ax.set_ylabel("lambda*T")
    ax.set_title("small", fontsize=7)
    found = "\n".join(style.problems(fig))
    assert "µm" in found and "mathtext" in found and "7 pt" in found
    with pytest.raises(ValueError, match="style"):
        plotting.show(fig)
    plt.close(fig)
    wide = plt.figure(figsize=(10, 3))
    assert "px wide" in "\n".join(style.problems(wide))
    plt.close(wide)


def test_the_style_sets_fonts_of_at_least_the_minimum():
    with matplotlib.rc_context():
        style.apply()
        for key in ("font.size", "axes.labelsize", "xtick.labelsize", "ytick.labelsize", "legend.fontsize",
                    "axes.titlesize"):
            size = matplotlib.rcParams[key]
            assert not isinstance(size, str) and size >= style.MIN_FONT_PT, key


def test_glue_with_a_unit_converts_from_si_before_rounding():
    with capture_output() as cap:
        display.glue("rms", 1.23456e-5, sig=3, unit="µm")
        display.glue("v1", np.float64(0.0021), unit="mm/s")
        display.glue("share", 0.377466, sig=2, unit="%")
        display.glue("period", 1e-3, unit="ms")
    assert cap.stdout.splitlines() == ["glue rms = 12.3", "glue v1 = 2.1", "glue share = 38",
                                       "glue period = 1"]


def test_glue_with_a_unit_prints_what_the_cell_arithmetic_printed():
    # the unit multiplies exactly as a cell's literal factor did, so no check line moves
    values = np.random.default_rng(1).lognormal(-9, 3, 500)
    for unit, factor in (("µm", 1e6), ("mm", 1e3), ("ms", 1e3), ("kN/m", 1e-3), ("%", 100)):
        for v in values:
            assert units.to_display(v, unit) == factor * v
            assert display.glue_value(units.to_display(v, unit), 3) == display.glue_value(factor * v, 3)


@pytest.mark.parametrize("value, unit, error, match", [
    (1e-6, "um", ValueError, "unit must be one of"),
    (1e-6, "m", ValueError, "unit must be one of"),
    ("text", "µm", TypeError, "value must be a number"),
    (True, "%", TypeError, "value must be a number"),
])
def test_glue_rejects_an_unknown_unit_or_a_value_it_cannot_convert(value, unit, error, match):
    with pytest.raises(error, match=match):
        display.glue("ok", value, unit=unit)


def test_every_display_unit_names_its_si_unit_and_a_positive_factor():
    assert units.DISPLAY_UNITS[units.UM_LABEL][1] == units.UM
    assert units.DISPLAY_UNITS[units.MM_LABEL][1] == units.MM
    for unit, (si, factor) in units.DISPLAY_UNITS.items():
        assert isinstance(si, str) and si and factor > 0, unit


def _log_figure(low, high, plain: bool):
    fig, ax = style.figure(aspect=0.5)
    ax.loglog([low, high], [low, high])
    ax.set_xlim(low, high)
    ax.set_ylim(low, high)
    if plain:
        style.plain_log_ticks(ax)
    return fig, ax


def test_plain_log_ticks_label_with_plain_numbers_that_do_not_collide():
    # matplotlib's own labels of a log axis over 1.6 decades collide (3×10¹ next to 4×10¹): the check sees it
    fig, _ = _log_figure(22.0, 900.0, plain=False)
    assert style.overlapping_tick_labels(fig)
    plt.close(fig)
    for low, high in ((22.0, 900.0), (0.004, 0.6), (0.07, 150.0), (1.5, 4.0)):
        fig, ax = _log_figure(low, high, plain=True)
        assert style.overlapping_tick_labels(fig) == [], (low, high)
        shown = [t.get_text() for t in ax.get_xticklabels(which="both") + ax.get_yticklabels(which="both")
                 if t.get_text() and low <= t.get_position()[0 if t in ax.get_xticklabels(which="both") else 1]
                 <= high]
        assert shown and all(re.fullmatch(r"\d+(\.\d+)?", t) for t in shown), shown
        plt.close(fig)
    with pytest.raises(ValueError, match="which"):
        style.plain_log_ticks(ax, which="z")
