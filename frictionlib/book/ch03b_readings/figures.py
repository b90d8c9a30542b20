"""Chapter 3b's figure: the error shapes (max/RMS) of the paper against every reading.

Takes the tables of :mod:`frictionlib.book.ch03b_readings.forensics`, draws them in the book's style and
ends with :func:`frictionlib.book.plotting.show`.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import pandas as pd

from frictionlib.book import style
from frictionlib.book.plotting import show
from frictionlib.book.ch03b_readings.forensics import ARTEFACTS

__all__ = ["ARTEFACT_LABELS", "error_shapes"]

#: what the reader reads for each artefact
ARTEFACT_LABELS = {"table2.P": "P", "table2.P+FF": "P+FF", "table2.SMC": "SMC", "table3.P+FF": "P+FF, noise",
                   "table3.SMC": "SMC, noise", "bl": "SMC, layer"}


def error_shapes(paper: pd.DataFrame, ours: pd.DataFrame, reference: pd.DataFrame, labels: dict) -> None:
    """Max/RMS per artefact: the paper's (black), each reading's own runs (coloured, 95 % intervals), and the
    shapes of the reference and its derivatives (horizontal lines).

    paper : :func:`~.forensics.paper_errors`; ours : :func:`~.forensics.reading_errors` (only the rows a reading
    runs itself are drawn); reference : :func:`~.forensics.reference_shapes`; labels : reading id -> label.
    """
    fig, ax = style.figure(aspect=1.0)
    artefacts = list(ARTEFACTS)
    x = np.arange(len(artefacts))
    ids = [r for r in labels if r in set(ours.reading)]
    colours = plt.get_cmap("tab20")(np.linspace(0, 1, max(len(ids), 2)))
    width = 0.7 / max(len(ids), 1)
    for i, rid in enumerate(ids):
        part = ours[(ours.reading == rid) & ours.own & np.isfinite(ours["shape"])].set_index("artefact")
        keep = [a for a in artefacts if a in part.index]
        if not keep:
            continue
        xs = np.array([artefacts.index(a) for a in keep]) - 0.35 + (i + 0.5) * width
        rows = part.loc[keep]
        err = np.vstack([rows["shape"] - rows["shape_low"], rows["shape_high"] - rows["shape"]])
        ax.errorbar(xs, rows["shape"], yerr=err, fmt="o", ms=3, lw=0.8, color=colours[i], label=labels[rid])
    theirs = paper.set_index("artefact").loc[artefacts]
    ax.plot(x, theirs["shape"], "k*", ms=9, label="the paper")
    for _, r in reference.iterrows():
        ax.axhline(r["shape"], color="0.6", lw=0.7, ls="--")
    ax.annotate("x_d, v_d, a_d", (-0.45, reference["shape"].max()), fontsize=9, color="0.4", va="bottom")
    ax.set_xticks(x, [ARTEFACT_LABELS[a] for a in artefacts])
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(matplotlib.ticker.FixedLocator([2, 3, 4, 6, 10, 20]))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlim(-0.5, len(artefacts) - 0.5)
    ax.set_ylabel("maximum / RMS error")
    ax.set_title("error shapes: the paper against each reading")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=9)
    show(fig)
