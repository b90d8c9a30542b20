"""Chapter 10's figures: the share of plausible setups in which each claim holds, the total-order Sobol
indices, and each claim's region in its two most decisive variables (from the products of ``make study``)."""
from __future__ import annotations

import numpy as np

from frictionlib.book.plotting import show
from frictionlib.book.ch10_study.analysis import VARIABLE_LABELS, claim_label
from frictionlib.book import style

__all__ = ["shares", "sensitivity", "regions"]


def shares(share, book) -> None:
    """Per claim, the share of setups where it holds with its 95 % interval; a star where it holds at the
    book's own setup."""
    fig, ax = style.figure(aspect=0.75)
    y = np.arange(len(share))[::-1]
    value = 100 * share["share"].to_numpy()
    err = np.vstack([value - 100 * share["low"].to_numpy(), 100 * share["high"].to_numpy() - value])
    ax.barh(y, value, color="C0", alpha=0.75, label="share of the sampled setups")
    ax.errorbar(value, y, xerr=err, fmt="none", ecolor="k", elinewidth=1.0, capsize=2, label="95 % interval")
    at_book = np.array([bool(book[f"holds.{c}"].iloc[0]) for c in share["claim"]])
    ax.plot(np.full(at_book.sum(), 103.0), y[at_book], "*", color="C3", ms=8, ls="none",
            label="holds at the book's setup")
    ax.set_yticks(y)
    ax.set_yticklabels([claim_label(c) for c in share["claim"]])
    ax.set_xlim(0, 106)
    ax.set_xlabel("setups where the claim holds (%)")
    ax.legend(loc="lower right")
    show(fig)


def sensitivity(sens, names) -> None:
    """Total-order Sobol indices as a map: one row per claim (whose outcome varies), one column per setup
    variable; a cell of at least 0.1 shows its total-order index (one decimal)."""
    varying = sens.dropna(subset=["total"])
    claims = list(dict.fromkeys(varying["claim"]))
    total = varying.pivot(index="claim", columns="variable", values="total").loc[claims, list(names)]
    data = total.to_numpy(dtype=float)
    fig, ax = style.figure(aspect=0.95)
    image = ax.imshow(np.clip(data, 0.0, None), cmap="Blues", vmin=0.0, vmax=max(0.5, float(np.nanmax(data))),
                      aspect="auto")
    ax.set_xticks(np.arange(len(names)))
    ax.set_xticklabels([VARIABLE_LABELS[n][0] for n in names], rotation=60, ha="right")
    ax.set_yticks(np.arange(len(claims)))
    ax.set_yticklabels([claim_label(c) for c in claims])
    ax.grid(False)
    for (i, j), v in np.ndenumerate(data):
        if np.isfinite(v) and v >= 0.1:
            ax.text(j, i, f"{min(v, 9.9):.1f}", ha="center", va="center", fontsize=9,
                    color="w" if v > 0.35 else "k")
    fig.colorbar(image, ax=ax, label="total-order index $S_{T,i}$", shrink=0.8)
    show(fig)


def _cells(space, table, name, bins: int = 6):
    """Each setup's cell along one variable (its category, grid value or one of ``bins`` log bins) and the
    cells' tick labels in display units."""
    v = space.variable(name)
    label, factor = VARIABLE_LABELS[name]
    if v.kind != "log":
        index = np.array([v.values.index(x) for x in table[name]])
        ticks = [f"{x * factor:.3g}" if factor else str(x) for x in v.values]
        return index, ticks, label
    u = np.array([v.position(x) for x in table[name]])
    index = np.minimum((u * bins).astype(int), bins - 1)
    centres = [v.value((k + 0.5) / bins) * factor for k in range(bins)]
    return index, [f"{c:.2g}" for c in centres], label


def regions(space, table, panels) -> None:
    """Each panel ``(claim id, x variable, y variable)``: the share of the sampled setups in which the claim
    holds, per cell of those two variables (log bins of a continuous variable, else its values)."""
    rows = (len(panels) + 1) // 2
    fig, axes = style.figure(rows, 2, aspect=0.5 * rows)
    axes = np.atleast_1d(axes).ravel()
    for ax, (claim, xname, yname) in zip(axes, panels):
        holds = table[f"holds.{claim}"].to_numpy(dtype=float)
        xi, xticks, xlabel = _cells(space, table, xname)
        yi, yticks, ylabel = _cells(space, table, yname)
        share = np.full((len(yticks), len(xticks)), np.nan)
        for j in range(len(yticks)):
            for i in range(len(xticks)):
                inside = (xi == i) & (yi == j)
                if inside.any():
                    share[j, i] = 100 * holds[inside].mean()
        image = ax.imshow(share, origin="lower", cmap="Reds", vmin=0, vmax=100, aspect="auto")
        ax.set_xticks(range(len(xticks)), xticks, rotation=45 if len(xticks) > 3 else 0)
        ax.set_yticks(range(len(yticks)), yticks)
        ax.grid(False)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(claim_label(claim))
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.colorbar(image, ax=axes.tolist(), label="setups where it holds (%)", shrink=0.6)
    show(fig)
