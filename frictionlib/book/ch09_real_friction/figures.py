"""Chapter 9's figures: friction identified from real measurements, and the closed loop on it.

Every function takes data the chapter read from the results (or computed live from them), draws one
figure in the book's style (:mod:`frictionlib.book.style`) and ends with
:func:`frictionlib.book.plotting.show`.
"""
from __future__ import annotations

import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["DIRECTION_COLOURS", "RECORD_COLOURS", "MODEL_COLOURS", "MILLI", "drive_maps",
           "tribometer_window", "transitions_and_dwells", "model_overlay", "error_traces"]

#: colours of the two directions, the records and the models (one meaning per colour in the chapter)
DIRECTION_COLOURS = {1: "C0", -1: "C3"}
RECORD_COLOURS = {"tribometer": "k", "asperity plant": "C1"}
MODEL_COLOURS = {"measured": "k", "GMS": "C2", "LuGre": "C4"}
#: N m -> mN m
MILLI = 1e3


def drive_maps(points, curves, kinds: dict) -> None:
    """The screw drives' friction torque against motor speed in both directions (top), the fitted static map
    of each direction (lines) and the residuals about it (bottom). ``points``/``curves`` are the tables of
    :func:`~frictionlib.book.ch09_real_friction.drive_points` / ``drive_curves``; ``kinds`` drive -> title."""
    drives = list(dict.fromkeys(points["drive"]))
    fig, axes = style.figure(2, len(drives), aspect=0.62, sharex="col",
                             gridspec_kw={"height_ratios": [2.2, 1.0]})
    axes = np.atleast_2d(axes)
    for j, drive in enumerate(drives):
        top, bottom = axes[0, j], axes[1, j]
        for sign, name in ((1, "positive"), (-1, "negative")):
            colour = DIRECTION_COLOURS[sign]
            p = points[(points["drive"] == drive) & (points["direction"] == sign)]
            c = curves[(curves["drive"] == drive) & (curves["direction"] == sign)]
            top.errorbar(p["speed"], p["level"] * MILLI, yerr=p["spread"] * MILLI, fmt="o", ms=3, lw=0.8,
                         color=colour, label=f"{name} speed")
            top.plot(c["speed"], c["level"] * MILLI, color=colour, lw=1.3)
            bottom.plot(p["speed"], p["residual"] * MILLI, "o", ms=3, color=colour)
        bottom.axhline(0.0, color="0.4", lw=0.8)
        top.set_xscale("log")
        top.set_title(kinds[drive])
        bottom.set_xlabel("|motor speed| (rad/s)")
    axes[0, 0].set_ylabel("|torque| (mN m)")
    axes[1, 0].set_ylabel("residual (mN m)")
    axes[0, 0].legend(loc="upper left", fontsize=9)
    show(fig)


def tribometer_window(time, position, friction, regimes, start: float, stop: float) -> None:
    """A stretch of the tribometer record: position (top) and friction (bottom) against time, with the
    regimes the identification finds shaded (sliding, transition, dwell)."""
    keep = (time >= start) & (time <= stop)
    t, x, f, r = time[keep], position[keep], friction[keep], regimes[keep]
    fig, (ax_x, ax_f) = style.figure(2, 1, aspect=0.62, sharex=True)
    ax_x.plot(t, (x - position.min()) * UM, color="k", lw=1.2)
    ax_f.plot(t, f, color="k", lw=1.2)
    shades = {"transition": ("C1", "transition"), "sliding": ("C0", "sliding"), "dwell": ("0.75", "dwell")}
    for regime, (colour, label) in shades.items():
        inside = np.concatenate([[False], r == regime, [False]]).astype(int)
        edges = np.flatnonzero(np.diff(inside))
        for i, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
            for ax in (ax_x, ax_f):
                ax.axvspan(t[a], t[b - 1], color=colour, alpha=0.25, lw=0, label=label if (i == 0 and ax is ax_f)
                           else "_nolegend_")
    ax_x.set_ylabel("position (µm)")
    ax_f.set_ylabel("friction (N)")
    ax_f.set_xlabel("time (s)")
    fig.legend(loc="outside lower center", ncols=3, fontsize=9)
    show(fig)


def transitions_and_dwells(transitions, dwells) -> None:
    """Left: the friction after each reversal against the travel since its onset, over the stroke's plateau,
    for the tribometer and for the asperity plant driven along the same path (median and the 10-90 % band
    over the reversals). Right: the friction during the dwells, its change since the dwell began."""
    fig, (left, right) = style.figure(1, 2, aspect=0.45)
    for record, colour in RECORD_COLOURS.items():
        c = transitions[transitions["record"] == record]
        left.fill_between(c["travel_m"] * UM, c["q10"], c["q90"], color=colour, alpha=0.2, lw=0)
        left.plot(c["travel_m"] * UM, c["median"], color=colour, label=record)
        d = dwells[dwells["record"] == record]
        right.fill_between(d["time_s"], 100 * d["q10"], 100 * d["q90"], color=colour, alpha=0.2, lw=0)
        right.plot(d["time_s"], 100 * d["median"], color=colour, label=record)
    left.axhline(1.0, color="0.4", lw=0.8, ls=":")
    left.set_xlabel("travel since the reversal (µm)")
    left.set_ylabel("friction / sliding level")
    left.set_title("after a reversal")
    left.legend(loc="lower right", fontsize=9)
    right.axhline(0.0, color="0.4", lw=0.8, ls=":")
    right.set_xlabel("time in the dwell (s)")
    right.set_ylabel("change (% of the sliding level)")
    right.set_title("during a dwell")
    show(fig)


def model_overlay(windows) -> None:
    """Measured friction and the GMS and LuGre fitted on the first half, around a reversal of each half
    (top: against time) and over one full cycle (bottom: against position). ``windows`` is a list of two
    dicts (first half, second half) with ``title``, ``time``, ``position``, ``measured``, ``GMS``, ``LuGre``."""
    fig, axes = style.figure(2, 2, aspect=0.78)
    for j, w in enumerate(windows):
        top, bottom = axes[0, j], axes[1, j]
        for name, colour in MODEL_COLOURS.items():
            style_kw = {"lw": 2.0} if name == "measured" else {"lw": 1.3, "ls": "--"}
            label = "measured" if name == "measured" else f"{name} (first half)"
            top.plot(w["time"] - w["time"][0], w[name], color=colour, label=label, **style_kw)
            bottom.plot((w["position"] - w["position"].min()) * UM, w[name], color=colour, **style_kw)
        top.set_title(w["title"])
        top.set_xlabel("time (s)")
        bottom.set_xlabel("position (µm)")
    axes[0, 0].set_ylabel("friction (N)")
    axes[1, 0].set_ylabel("friction (N)")
    axes[0, 0].legend(loc="lower right", fontsize=9)
    show(fig)


def error_traces(t, errors: dict, reference) -> None:
    """The reference (top) and each scheme's tracking error (bottom, µm) on the real plant, one seed."""
    fig, (ax_r, ax_e) = style.figure(2, 1, aspect=0.62, sharex=True, gridspec_kw={"height_ratios": [1.0, 2.0]})
    ax_r.plot(t, reference * MM, color="k", lw=1.2)
    ax_r.set_ylabel("$x_d$ (mm)")
    for (name, e), colour in zip(errors.items(), ("C0", "C1", "C2", "C4")):
        ax_e.plot(t, e * UM, color=colour, lw=1.0, label=name)
    ax_e.set_ylabel("error $x - x_d$ (µm)")
    ax_e.set_xlabel("time (s)")
    fig.legend(*ax_e.get_legend_handles_labels(), loc="outside lower center", ncols=len(errors),
               fontsize=9)
    show(fig)
