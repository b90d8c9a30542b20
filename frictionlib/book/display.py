"""What a chapter shows the reader, in a form nbval can check.

Every chapter calls :func:`setup` first, so numpy, pandas and matplotlib print
and draw the same way in every chapter and on every machine (the figure style
is :mod:`frictionlib.book.style`).

- :func:`table` shows a DataFrame as a numbered, captioned table
  (``Table 3.1``, cited with ``{numref}`tab-...```): a MyST ``{list-table}``
  as ``text/markdown``, with the same cells as aligned ``text/plain`` beside it.
  nbval compares both.
- :func:`glue` gives the prose a computed number (``{glue:text}`name```) and
  prints a check line ``glue name = value`` for nbval; the cell is tagged
  ``remove-stdout`` so the reader does not see it.
- :func:`fingerprint` turns the data behind a figure into a short rounded text
  line; :func:`frictionlib.book.plotting.show` prints it with each figure (hidden
  by ``remove-stdout``), so a changed curve fails nbval, which ignores PNGs.
"""
from __future__ import annotations

import re
import sys

import numpy as np
from frictionlib.book import style

__all__ = ["SIG_FIGS", "setup", "format_float", "round_sig", "fingerprint", "rounded", "EMPTY_CELL",
           "UNNUMBERED_CLASS", "table", "table_cells", "interval_text", "interval_parts", "interval_cell",
           "glue_value", "glue", "glue_interval", "markdown"]

from frictionlib import units

#: significant figures used in fingerprints and tables
SIG_FIGS = 4


def setup() -> None:
    """Fix print options for numpy, pandas and matplotlib (call once at the top of a chapter)."""
    import pandas as pd

    np.set_printoptions(precision=4, suppress=True, linewidth=100, legacy=False)
    pd.set_option("display.precision", 4)
    pd.set_option("display.width", 120)
    pd.set_option("display.max_columns", 30)
    pd.set_option("display.float_format", format_float)
    style.apply()


def format_float(x: float) -> str:
    """Table cell format: 4 significant figures, plain digits for large values (96100, not 9.61e+04)."""
    if not np.isfinite(x):
        return str(x)
    if 1e4 <= abs(x) < 1e9:
        return f"{round_sig(x):.0f}"
    return f"{x:.{SIG_FIGS}g}"


def round_sig(x, sig: int = SIG_FIGS):
    """Round to ``sig`` significant figures (arrays elementwise); -0.0 becomes 0.0.

    Rounds through decimal text, so the result is the float nearest the
    printed value (``round_sig(123456.0) == 123500.0`` exactly).
    """
    a = np.asarray(x, dtype=float)
    out = np.array([float(f"{v:.{sig - 1}e}") if np.isfinite(v) else v for v in a.ravel()],
                   dtype=float).reshape(a.shape) + 0.0
    return out.item() if out.ndim == 0 else out


def _fmt(x) -> str:
    if not np.isfinite(x):
        return str(x)
    return f"{round_sig(x):.{SIG_FIGS}g}"


def fingerprint(values, sig: int = SIG_FIGS) -> str:
    """Short text summary of an array: n, mean, rms, min, max, and 4 sample quantiles.

    Rounded to ``sig`` significant figures so last-bit floating point noise
    does not show, while any visible change of the curve does.
    """
    a = np.asarray(values, dtype=float).ravel()
    a = a[np.isfinite(a)]
    if a.size == 0:
        return "n=0"
    # statistics smaller than 1e-9 of the data's scale are rounding residue (a mean
    # of a symmetric curve, say): print them as 0 so they cannot differ between machines
    floor = 1e-9 * np.max(np.abs(a))
    clean = lambda v: 0.0 if abs(v) <= floor else v  # noqa: E731
    q = np.quantile(a, [0.1, 0.25, 0.75, 0.9])
    parts = [f"n={a.size}", f"mean={_fmt(clean(a.mean()))}", f"rms={_fmt(np.sqrt(np.mean(a**2)))}",
             f"min={_fmt(a.min())}", f"max={_fmt(a.max())}",
             "q=" + ",".join(_fmt(clean(v)) for v in q)]
    return " ".join(parts)


def rounded(df, sig: int = SIG_FIGS):
    """Round every float column of a DataFrame to ``sig`` significant figures."""
    import pandas as pd

    out = df.copy()
    for col in out.columns:
        if pd.api.types.is_float_dtype(out[col].dtype):
            out[col] = round_sig(out[col].to_numpy(), sig)
    return out


#: a table name: what {numref} cites (``tab-`` then lower-case words joined by ``-``)
_TABLE_NAME = re.compile(r"^tab-[a-z0-9]+(-[a-z0-9]+)*$")
#: a glue name: what {glue:text} pastes (no ``:``, which starts the role's format)
_GLUE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
#: ASCII spellings a table header must not use outside $...$: (pattern, what to write instead)
_HEADER_SPELLINGS = [
    (re.compile(r"\bum\b"), "µm"),
    (re.compile(r"\^"), "a superscript character (m/s², s⁻¹) or $...$"),
    (re.compile(r"\b(lambda|eta|Phi|phi|delta|Delta|sigma|mu|tau|kappa)\b"), "a symbol ($\\lambda$ or λ)"),
    (re.compile(r"\b(f_hat|x_d|v_1|v1|F_s|f_s|f_p)\b"), "math: $\\hat f$, $x_d$, $v_1$, $F_s$"),
]
#: what an empty (NaN) cell shows
EMPTY_CELL = "–"
#: the class of a table shown without its number (_assets/frictionlib.css hides it)
UNNUMBERED_CLASS = "frictionlib-unnumbered"


def table(df, sig: int = SIG_FIGS, *, name: str | None = None, caption: str | None = None,
          index: bool | None = None, markup: tuple = (), numbered: bool = True):
    """Show ``df`` as a numbered, captioned table, floats rounded to ``sig`` significant figures.

    ``name`` (``tab-...``) is the label ``{numref}`name``` cites; ``caption`` is
    MyST text (``$...$`` math, ``{cite}``). The index is shown as the first
    column only if it carries meaning (``index=None``: any index but a plain
    0..n-1 range). An empty cell (NaN, None, an empty or blank string) shows
    :data:`EMPTY_CELL`, the dash. Headers use µm, typeset
    symbols (``$\\lambda$`` or λ) and superscripts; ASCII spellings (``um``,
    ``lambda``, ``m/s^2``) raise ValueError. ``markup`` names columns whose
    cells are MyST markup kept as written (cross-references such as
    ``{ref}`text <sec-label>```); every other cell is escaped.
    ``numbered=False`` hides the table's number, for the pages outside the
    numbered chapters (the scorecard, the landing page), where Sphinx would
    number it "Table 2" and the reader would take it for the paper's; cite it
    there with a text of its own, ``{ref}`the verdicts <tab-...>```.
    Displays the table and returns None.

    Without ``name`` and ``caption`` (chapters not yet converted) it returns the
    rounded DataFrame, for the notebook to display as before.
    """
    if name is None and caption is None:
        return rounded(df, sig)
    if not isinstance(name, str) or not _TABLE_NAME.match(name):
        raise ValueError(f"name must look like 'tab-what-it-shows' (lower case, digits, '-'), got {name!r}")
    if not isinstance(caption, str) or not caption.strip():
        raise ValueError(f"caption of table {name!r} must be a non-empty string, got {caption!r}")
    header, rows = table_cells(df, sig, index=index)
    for text in header:
        _check_header(text, name)
    unknown = [c for c in markup if c not in header]
    if unknown:
        raise ValueError(f"markup names column(s) {unknown} that table {name!r} does not have")
    keep = {header.index(c) for c in markup}
    from IPython.display import display

    display({"text/markdown": _list_table(name, caption, header, rows, keep, numbered),
             "text/plain": _plain_table(name, caption, header, rows)}, raw=True)


def table_cells(df, sig: int = SIG_FIGS, *, index: bool | None = None) -> tuple[list[str], list[list[str]]]:
    """The header and the rows of cell texts that :func:`table` shows."""
    import pandas as pd

    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"df must be a pandas DataFrame, got {type(df).__name__}")
    frame = df
    if index is None:
        index = not (isinstance(df.index, pd.RangeIndex) and df.index.start == 0 and df.index.step == 1
                     and df.index.name is None)
    if index:
        frame = df.reset_index()
    header = [" ".join(str(level) for level in col if str(level)) if isinstance(col, tuple) else str(col)
              for col in frame.columns]
    rows = [[_cell(value, sig) for value in record] for record in frame.itertuples(index=False, name=None)]
    return header, rows


def _cell(value, sig: int) -> str:
    if value is None:
        return EMPTY_CELL
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            if np.isnan(value):
                return EMPTY_CELL
            return "∞" if value > 0 else "-∞"
        v = round_sig(float(value), sig)
        return str(int(v)) if v == int(v) and abs(v) < 1e15 else f"{v:.{sig}g}"
    text = str(value)
    # a cell with nothing to show (no value, or only blanks) shows the dash, never a blank
    if not text.strip() or text.strip().lower() in ("nan", "none", "<na>", "nat"):
        return EMPTY_CELL
    return text


def _check_header(text: str, name: str) -> None:
    plain = re.sub(r"\$[^$]*\$", "", text)
    for pattern, instead in _HEADER_SPELLINGS:
        if pattern.search(plain):
            raise ValueError(f"table {name!r}: header {text!r}: write {instead}")


def _escape(text: str) -> str:
    """Markdown-escape a cell's text outside its ``$...$`` math."""
    parts = re.split(r"(\$[^$]*\$)", text)
    out = []
    for part in parts:
        if part.startswith("$") and part.endswith("$") and len(part) > 1:
            out.append(part)
        else:
            out.append(re.sub(r"([\\`*_\[\]<>|#])", r"\\\1", part))
    return "".join(out) or " "


def _list_table(name: str, caption: str, header: list[str], rows: list[list[str]], keep=frozenset(),
                numbered: bool = True) -> str:
    classes = "frictionlib-table" + ("" if numbered else " " + UNNUMBERED_CLASS)
    lines = [f"```{{list-table}} {caption.strip()}", f":name: {name}", ":header-rows: 1",
             ":widths: auto", f":class: {classes}", ""]
    for i, row in enumerate([header, *rows]):
        for j, text in enumerate(row):
            cell = text if (i > 0 and j in keep) else _escape(text)
            lines.append(("* - " if j == 0 else "  - ") + cell)
    lines.append("```")
    return "\n".join(lines) + "\n"


def _plain_table(name: str, caption: str, header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(r[j]) for r in [header, *rows]) for j in range(len(header))]
    fmt = lambda row: "  ".join(t.rjust(w) if j else t.ljust(w) for j, (t, w) in enumerate(zip(row, widths)))  # noqa: E731
    return "\n".join([f"{name}: {caption.strip()}", fmt(header), *(fmt(r) for r in rows)])


def interval_parts(point: float, low: float, high: float) -> tuple[str, str, str]:
    """``point``, ``low`` and ``high`` as three strings at one common decimal step.

    The step is the power of ten at which the interval spans at least three steps,
    so the two ends are told apart; the ends are rounded outwards (low down, high
    up) and the point to nearest, so ``low <= point <= high`` still holds for the
    printed numbers. A degenerate interval (``low == high``) prints at 4 significant
    figures. Refuses NaN, infinities and ``low <= point <= high`` violated.
    """
    import decimal

    vals = []
    for name, x in (("point", point), ("low", low), ("high", high)):
        try:
            v = float(x)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{name} must be a number, got {x!r}") from exc
        if not np.isfinite(v):
            raise ValueError(f"{name} must be finite, got {x!r}")
        vals.append(v)
    p, lo, hi = vals
    if not lo <= p <= hi:
        raise ValueError(f"an interval needs low <= point <= high, got {lo} <= {p} <= {hi}")
    width = hi - lo
    if width == 0.0:
        text = f"{round_sig(p):g}"
        return text, text, text
    exponent = int(np.floor(np.log10(width)))
    if width / 10.0 ** exponent < 3.0:
        exponent -= 1
    step = decimal.Decimal(1).scaleb(exponent)

    def rounded(v: float, mode) -> str:
        d = decimal.Decimal(repr(v)).quantize(step, rounding=mode)
        text = f"{d:f}"
        return "0" if re.fullmatch(r"-?0(\.0*)?", text) and exponent >= 0 else (
            text[1:] if re.fullmatch(r"-0(\.0*)?", text) else text)

    return (rounded(p, decimal.ROUND_HALF_EVEN), rounded(lo, decimal.ROUND_FLOOR),
            rounded(hi, decimal.ROUND_CEILING))


def interval_text(point: float, low: float, high: float, unit: str | None = None) -> str:
    """The book's one way of writing a number with its 95 % interval: ``point [low, high] unit``.

    All three are in the display unit already (convert with :func:`frictionlib.units.to_display`
    first); see :func:`interval_parts` for the digits. A narrow table cell may break it before the
    bracket, never inside it (a non-breaking space after the comma).
    """
    p, lo, hi = interval_parts(point, low, high)
    text = p if lo == hi else f"{p} [{lo},\u00a0{hi}]"
    return f"{text}\u00a0{unit}" if unit else text


def interval_cell(point: float, low: float = float("nan"), high: float = float("nan"),
                  unit: str | None = None, sig: int = SIG_FIGS) -> str:
    """A table cell (or a glued text) for an estimate that may be undefined: :func:`interval_text` when
    all three numbers are finite, otherwise what the reader should see instead.

    A NaN ``point`` (not measured) shows :data:`EMPTY_CELL`, an infinite one (a diverged run) ``∞``;
    a finite point with NaN ends (an exact or single-run value) shows the point alone at ``sig``
    significant figures (the interval's ends set the digits otherwise, :func:`interval_parts`). Values are in the display unit already; ``unit``, if given,
    is printed after the text.
    """
    try:
        p, lo, hi = float(point), float(low), float(high)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"point, low and high must be numbers, got {point!r}, {low!r}, {high!r}") from exc
    if np.isnan(p):
        return EMPTY_CELL
    if not np.isfinite(p):
        return "∞" if p > 0 else "-∞"
    if np.isnan(lo) and np.isnan(hi):
        text = f"{round_sig(p, sig):g}"
        return f"{text}\u00a0{unit}" if unit else text
    return interval_text(p, lo, hi, unit=unit)


def glue_interval(name: str, point: float, low: float, high: float, *, unit: str | None = None) -> None:
    """Glue ``name`` as the text of :func:`interval_text` (values in SI, converted by ``unit``),
    and print its check line. ``unit`` is a key of :data:`frictionlib.units.DISPLAY_UNITS` and is
    printed after the interval. Tag the cell ``remove-stdout``."""
    if unit is not None:
        point, low, high = (units.to_display(v, unit) for v in (point, low, high))
    glue(name, interval_text(point, low, high, unit=unit))


def glue_value(value, sig: int = SIG_FIGS):
    """The value :func:`glue` stores: a number rounded to ``sig`` significant figures
    (an int when it is a whole number), or a string unchanged."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"value must be a number or a string, got {type(value).__name__}")
    if isinstance(value, (int, np.integer)):
        return int(value)
    if not np.isfinite(value):
        raise ValueError(f"value must be finite, got {value!r}")
    v = round_sig(float(value), sig)
    return int(v) if v == int(v) and abs(v) < 1e15 else v


def glue(name: str, value, sig: int = SIG_FIGS, *, unit: str | None = None) -> None:
    """Glue ``value`` (rounded to ``sig`` significant figures) for ``{glue:text}`name``` and print
    its check line ``glue name = value``, which nbval compares. Tag the cell ``remove-stdout``.

    ``unit`` (a key of :data:`frictionlib.units.DISPLAY_UNITS`: ``"µm"``, ``"mm/s"``, ``"%"``, ...)
    converts ``value`` from SI units (a fraction for ``"%"``) before rounding, so the chapter's
    numbers stay in SI units and the cell names the unit its prose states:
    ``glue("rms_p", q.rms_p, unit="µm")``. An unknown unit raises ValueError.
    """
    if unit is not None:
        if isinstance(value, (str, bool, np.bool_)) or not isinstance(
                value, (int, float, np.integer, np.floating)):
            raise TypeError(f"value must be a number when unit={unit!r} is given, got {value!r}")
        value = units.to_display(value, unit)
    if not isinstance(name, str) or not _GLUE_NAME.match(name):
        raise ValueError(f"name must be letters, digits and '_' starting with a letter, got {name!r}")
    shown = glue_value(value, sig)
    from myst_nb import glue as myst_glue

    myst_glue(name, shown, display=False)
    # one write, flushed before the next output: a kernel's stdout timer must neither split the line
    # from its newline nor send it after a later display (the stored notebook would differ run to run)
    sys.stdout.write(f"glue {name} = {shown!r}\n")
    sys.stdout.flush()


def markdown(text: str) -> None:
    """Show MyST ``text`` (rendered in the book) with the same text as ``text/plain`` (compared by nbval)."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"text must be a non-empty string, got {text!r}")
    from IPython.display import display

    display({"text/markdown": text, "text/plain": text}, raw=True)

