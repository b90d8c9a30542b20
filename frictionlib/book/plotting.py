"""Plot helpers. Every figure a chapter shows goes through :func:`show`.

:func:`show` prints one fingerprint line per plotted curve (lines, filled
areas, scatter points and images) so nbval, which ignores PNG data, still
fails when a curve changes; the chapter tags the figure cell ``remove-stdout``
so the reader sees the figure only. A figure made with
:func:`frictionlib.book.style.figure` is checked against the book's style
first. Chapter figure builders live in each chapter's package (e.g.
:mod:`frictionlib.book.ch03_smc_tuning.figures`), end with :func:`show` and return None: nbval executes cells
without IPython history, so a trailing ``;`` does not suppress a returned
figure there, and the figure would appear twice.
"""
from __future__ import annotations

import sys

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import Collection, PolyCollection
from matplotlib.image import AxesImage

from frictionlib.book.display import _fmt, fingerprint
from frictionlib.book import style

__all__ = ["figure_fingerprint", "show"]


def figure_fingerprint(fig) -> list[str]:
    """One text line per artist carrying data in ``fig``."""
    lines = []
    for i, ax in enumerate(fig.axes):
        title = ax.get_title() or ax.get_ylabel() or f"axes{i}"
        for line in ax.get_lines():
            label = line.get_label()
            if label.startswith("_child") or label.startswith("_line"):
                label = "line"
            x, y = (np.asarray(d, dtype=float) for d in line.get_data())
            lines.append(f"[{title}] {label}: x({fingerprint(x)}) y({fingerprint(y)})")
        for coll in ax.collections:
            if isinstance(coll, PolyCollection):
                verts = [p.vertices for p in coll.get_paths()]
                data = np.concatenate(verts) if verts else np.zeros((0, 2))
            elif isinstance(coll, Collection):
                data = np.asarray(coll.get_offsets(), dtype=float).reshape(-1, 2)
            else:
                continue
            label = coll.get_label()
            label = "area" if label.startswith("_") else label
            lines.append(f"[{title}] {label}: x({fingerprint(data[:, 0])}) y({fingerprint(data[:, 1])})")
        for patch in ax.patches:
            ext = patch.get_extents().transformed(ax.transData.inverted())
            label = patch.get_label()
            label = "patch" if label.startswith("_") else label
            lines.append(f"[{title}] {label}: x=[{_fmt(ext.x0)}, {_fmt(ext.x1)}] y=[{_fmt(ext.y0)}, {_fmt(ext.y1)}]")
        for im in ax.get_images():
            if isinstance(im, AxesImage):
                lines.append(f"[{title}] image: {fingerprint(im.get_array())}")
    return lines


def show(fig=None) -> None:
    """Print the figure's data fingerprint, then display it.

    The fingerprint is printed to stdout (compared by nbval); the image itself
    follows as the cell's display output.
    """

    fig = fig or plt.gcf()
    if style.is_styled(fig):
        style.check(fig)
    # one write, text and newline together, flushed before the figure (see frictionlib.book.display.glue)
    sys.stdout.write("\n".join(figure_fingerprint(fig)) + "\n")
    sys.stdout.flush()
    # Display explicitly and close, so the figure appears exactly once whatever
    # backend the kernel runs (nbval counts the outputs of each cell).
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:  # pragma: no cover - IPython comes with the book extras
        get_ipython = None
    if get_ipython is not None and get_ipython() is not None:
        display(fig)
        plt.close(fig)
    else:
        plt.show()
