"""The one figure style of the book: size matched to the HTML column, readable fonts, sharp pixels.

Every chapter figure is created with :func:`figure` and shown with
:func:`frictionlib.book.plotting.show`, which checks it with :func:`check`.

Sizes are set in CSS pixels of the built book. The content column of the book
(sphinx-book-theme 1.3.0, window 1280 px wide) is :data:`COLUMN_WIDTH_PX` wide,
and a captioned figure loses its 8 px padding on each side, so a figure is at
most :data:`FIGURE_WIDTH_PX` wide (``tests/test_browser.py`` measures both in
Chromium and fails when the theme changes them). With :data:`DPI` = 96, one
figure inch is one CSS inch, so a font of ``n`` points in matplotlib is shown at
``n`` CSS points; no text is smaller than :data:`MIN_FONT_PT`.

The notebook stores each figure as a PNG at twice its shown size (IPython's
``retina`` format, cropped to its tight box without padding) with the shown
size in the output metadata, which myst-nb writes into the ``<img>`` width
and height: sharp on high-density screens and shown at exactly the size it
was drawn.

Writing: units in labels as ``(µm)``, ``(mm/s)``, ``(N)``; symbols with
mathtext (``$\\lambda$``, ``$\\Phi$``, ``$v_1$``), never spelled out.
"""
from __future__ import annotations

import math
import re

import matplotlib
import matplotlib.pyplot as plt
from matplotlib.text import Text

__all__ = ["COLUMN_WIDTH_PX", "FIGURE_PADDING_PX", "FIGURE_WIDTH_PX", "DPI", "MIN_FONT_PT", "RC", "apply",
           "figure", "plain_log_ticks", "overlapping_tick_labels", "is_styled", "problems", "check"]

#: width of the book's text column in CSS px at a 1280 px window (measured in Chromium)
COLUMN_WIDTH_PX = 676
#: padding of a captioned figure on each side (sphinx-book-theme)
FIGURE_PADDING_PX = 8
#: widest figure that is shown unscaled
FIGURE_WIDTH_PX = COLUMN_WIDTH_PX - 2 * FIGURE_PADDING_PX
#: CSS px per inch: a figure inch is a CSS inch, matplotlib points are CSS points
DPI = 96
#: the smallest font of any text in a figure, in points as shown
MIN_FONT_PT = 9.0

RC = {
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "figure.figsize": (FIGURE_WIDTH_PX / DPI, 0.55 * FIGURE_WIDTH_PX / DPI),
    "figure.constrained_layout.use": False,
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "legend.title_fontsize": 9,
    "figure.titlesize": 11,
    "mathtext.fontset": "dejavusans",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.5,
    "svg.hashsalt": "frictionlib",
}

#: the mark :func:`figure` leaves on a figure, so :func:`frictionlib.book.plotting.show` checks it
_STYLED = "_frictionlib_style"

#: spellings a figure must not use: (pattern, what to write instead)
_FORBIDDEN = [
    (re.compile(r"\bum\b"), "µm"),
    (re.compile(r"\b(lambda|Lambda|eta|Phi|phi|delta|Delta|sigma|mu|tau)\b"), "a mathtext symbol such as $\\lambda$"),
]


def apply() -> None:
    """Set the book's matplotlib style, and in a kernel store figures as 2x PNG (``retina``)."""
    matplotlib.rcParams.update(RC)
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the book extras
        return
    if get_ipython() is not None:
        from matplotlib_inline.backend_inline import set_matplotlib_formats

        # the tight box without padding: a constrained-layout figure keeps its size (never wider)
        set_matplotlib_formats("retina", bbox_inches="tight", pad_inches=0)


def figure(nrows: int = 1, ncols: int = 1, *, aspect: float = 0.55, width: float = 1.0, **subplots_kw):
    """A new figure as wide as the book's figure column (``width`` is a fraction of it).

    ``aspect`` is height over width. Uses constrained layout, so labels fit
    inside the figure. Returns ``(fig, axes)`` as :func:`matplotlib.pyplot.subplots`.
    """
    if not 0.2 <= width <= 1.0:
        raise ValueError(f"width must be a fraction of the column in [0.2, 1], got {width!r}")
    if not 0.1 <= aspect <= 3.0:
        raise ValueError(f"aspect must be height/width in [0.1, 3], got {aspect!r}")
    inches = width * FIGURE_WIDTH_PX / DPI
    fig, axes = plt.subplots(nrows, ncols, figsize=(inches, aspect * inches), layout="constrained",
                             **subplots_kw)
    setattr(fig, _STYLED, True)
    return fig, axes


#: the multiples of a decade a log axis may label besides the decades, densest first, with the
#: smallest gap (in decades) between neighbouring labels each leaves
_LOG_SUBS = (((2, 3, 5), math.log10(3 / 2)), ((2, 5), math.log10(2)), ((), 1.0))


def plain_log_ticks(ax, which: str = "both") -> None:
    """Label the log axes of ``ax`` with plain numbers (0.1, 1, 10, 200), not ``2×10²``.

    Matplotlib's default labels the minor ticks of a log axis spanning few decades with
    scientific mathtext (``3×10¹``, ``4×10¹``), which collide and whose exponents are too small
    to read. Here the decades are labelled as numbers, and also 2, 3 and 5 (or 2 and 5) times
    each decade where the axis, as drawn, has room for them without two labels touching.
    ``which``: ``"x"``, ``"y"`` or ``"both"``. Set the tick labels' size (``tick_params``) first.
    """
    from matplotlib.ticker import FuncFormatter, LogLocator

    if which not in ("x", "y", "both"):
        raise ValueError(f"which must be 'x', 'y' or 'both', got {which!r}")
    for axis in {"x": [ax.xaxis], "y": [ax.yaxis], "both": [ax.xaxis, ax.yaxis]}[which]:
        if axis.get_scale() != "log":
            continue

        ticks = axis.get_major_ticks()
        size = ticks[0].label1.get_fontsize() if ticks else matplotlib.rcParams["font.size"]

        def minor(value, _pos, axis=axis, size=size):
            return f"{value:g}" if f"{value:.0e}"[0] in _log_subs(axis, size) else ""

        axis.set_major_locator(LogLocator(base=10.0))
        axis.set_major_formatter(FuncFormatter(lambda value, _pos: f"{value:g}"))
        axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(range(2, 10))))
        axis.set_minor_formatter(FuncFormatter(minor))


def _log_subs(axis, size: float) -> str:
    """The multiples (as digits) a log axis has room to label, from its drawn length and the labels'
    font ``size`` (points)."""
    low, high = sorted(axis.get_view_interval())
    if low <= 0:
        return ""
    box, dpi = axis.axes.bbox, axis.figure.dpi
    vertical = axis.axis_name == "y"
    length_pt = (box.height if vertical else box.width) / dpi * 72.0
    per_decade = length_pt / max(math.log10(high / low), 1e-9)
    widest = max(len(f"{v:g}") for v in (low, high))
    needed = 1.5 * size if vertical else (0.65 * widest + 1.0) * size
    for subs, gap in _LOG_SUBS:
        if gap * per_decade >= needed:
            return "".join(str(d) for d in subs)
    return ""


def overlapping_tick_labels(fig) -> list[str]:
    """Pairs of tick labels of one axis that overlap once ``fig`` is drawn (each as ``'a' and 'b'``)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    found = []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            low, high = sorted(axis.get_view_interval())
            ticks = list(zip(axis.get_majorticklocs(), axis.get_major_ticks())) + \
                list(zip(axis.get_minorticklocs(), axis.get_minor_ticks()))
            labels = [tick.label1 for loc, tick in ticks if low <= loc <= high and tick.label1.get_visible()
                      and tick.label1.get_text()]
            boxes = [t.get_window_extent(renderer) for t in labels]
            for i in range(len(labels)):
                for j in range(i + 1, len(labels)):
                    if boxes[i].overlaps(boxes[j]):
                        found.append(f"{labels[i].get_text()!r} and {labels[j].get_text()!r}")
    return found


def is_styled(fig) -> bool:
    """Whether ``fig`` was made by :func:`figure` (and so is checked when shown)."""
    return bool(getattr(fig, _STYLED, False))


def _texts(fig):
    for text in fig.findobj(Text):
        if text.get_visible() and text.get_text().strip():
            yield text


def problems(fig) -> list[str]:
    """What in ``fig`` breaks the style: too wide, text under :data:`MIN_FONT_PT`, ``um``, spelled-out symbols."""
    found = []
    width_px = fig.get_figwidth() * DPI
    if width_px > FIGURE_WIDTH_PX + 0.5:
        found.append(f"figure is {width_px:.0f} px wide, the column takes {FIGURE_WIDTH_PX} px")
    for text in _texts(fig):
        label = text.get_text()
        if text.get_fontsize() < MIN_FONT_PT:
            found.append(f"text {label!r} is {text.get_fontsize():g} pt, at least {MIN_FONT_PT:g} pt")
        plain = re.sub(r"\$[^$]*\$", "", label)  # mathtext is typeset already
        for pattern, instead in _FORBIDDEN:
            if pattern.search(plain):
                found.append(f"text {label!r}: write {instead}")
    return found


def check(fig) -> None:
    """Raise ValueError listing every way ``fig`` breaks the style."""
    found = problems(fig)
    if found:
        raise ValueError("figure breaks the book's style (frictionlib.book.style):\n  " + "\n  ".join(found))
