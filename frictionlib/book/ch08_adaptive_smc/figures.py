"""Chapter 8's figures: the band following a step of the reference, the band schedules of the held-out families,
and the held-out comparison as paired ratios per family (from the products of the step ``adaptive_smc``)."""
from __future__ import annotations

import matplotlib.ticker
import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM
from frictionlib.book import style

__all__ = ["PAIRS", "v1_step", "band_schedules", "adaptation"]

#: the adaptation pairs of the comparison figure: (adaptive, fixed, label, marker, colour)
PAIRS = (("adaptive SMC", "fixed SMC", "the paper's design (steady $f_p$)", "o", "C0"),
         ("adaptive SMC, consistent", "fixed SMC, consistent", "consistent $f_p$ (chapter 7)", "s", "C3"),
         ("adaptive SMC, calibrated", "fixed SMC, calibrated", "calibrated $v_1$ (chapter 4)", "D", "C2"))


def v1_step(tracking) -> None:
    """Top: the step-change reference. Bottom: the adaptive band of both estimators and the design law at the
    current sinusoid; shaded, one window after the step."""
    fig, (ax1, ax2) = style.figure(2, 1, aspect=0.62, sharex=True)
    t = tracking.reference.t
    ax1.plot(t, tracking.reference.position[0] * MM, color="k", lw=0.8, label="reference")
    ax1.axvline(tracking.step.step_time, color="0.5", ls=":")
    ax1.set_ylabel("position (mm)")
    for (method, rec), ls in zip(tracking.records.items(), ("-", "--")):
        ax2.plot(rec.t, rec.presliding_velocity[0] * MM, ls, lw=1.6, label=f"adaptive $v_1$ ({method})")
    target = np.where(t < tracking.step.step_time, tracking.targets[0], tracking.targets[1])
    ax2.plot(t, target * MM, color="k", lw=0.9, label="law at the current sinusoid")
    ax2.axvspan(tracking.step.step_time, tracking.step.step_time + tracking.window, color="0.9",
                label="one window after the step")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("$v_1$ (mm/s)")
    ax2.legend(loc="upper left")
    show(fig)


def band_schedules(families, record, whole, fixed_v1: float, switching_step: float) -> None:
    """The adaptive band along the first run of each held-out family (solid), that run's whole-record design
    (dotted, same colour), the fixed band and the velocity step of one period of presliding switching force."""
    fig, ax = style.figure(aspect=0.62)
    for i, fam in enumerate(families):
        line, = ax.plot(record.t, record.presliding_velocity[i] * MM, lw=1.1, label=fam)
        ax.plot(record.t[[0, -1]], [whole[i] * MM] * 2, ls=":", lw=1.1, color=line.get_color())
    ax.axhline(fixed_v1 * MM, color="k", lw=1.4, label="fixed $v_1$")
    ax.axhline(switching_step * MM, color="k", ls="--", lw=1.0, label=r"$(f_s + m\eta)T/m$")
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_yticks([0.1, 0.2, 0.5, 1, 2, 5])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("$v_1$ (mm/s)")
    fig.legend(loc="outside lower center", ncols=3)
    show(fig)


def adaptation(held_out, families) -> None:
    """Per held-out family (and over every run), the RMS error of each adaptive SMC over the fixed SMC with the
    same variables: paired geometric-mean ratio with its 95 % interval; clean (left), disturbed (right)."""
    fig, axes = style.figure(1, 2, aspect=0.62, sharey=True, sharex=True)
    rows = list(families) + ["all"]
    y = np.arange(len(rows))[::-1].astype(float)
    offsets = np.linspace(-0.22, 0.22, len(PAIRS))
    r = held_out.ratios
    for ax, condition in zip(axes, ("clean", "disturbed")):
        sub = r[(r["condition"] == condition) & (r["family"].isin(rows))]
        for (adaptive, fixed, label, marker, colour), dy in zip(PAIRS, offsets):
            pick = sub[(sub["controller"] == adaptive) & (sub["versus"] == fixed)].set_index("family")
            if pick.empty:
                continue
            pick = pick.reindex(rows)
            ratio = pick["rms_ratio"].to_numpy()
            low = np.nan_to_num(ratio - pick["rms_low"].to_numpy())
            high = np.nan_to_num(pick["rms_high"].to_numpy() - ratio)
            ax.errorbar(ratio, y + dy, xerr=[low, high], fmt=marker, ms=4.5, color=colour, capsize=2, lw=1.0,
                        label=label)
        ax.axvline(1.0, color="0.3", lw=1.0)
        ax.axhline(0.5, color="0.6", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks([0.3, 0.5, 1, 2, 5])
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(condition)
        ax.set_xlabel("RMS error, adaptive / fixed")
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(["all runs" if f == "all" else f for f in rows])
    axes[0].set_ylim(-0.6, len(rows) - 0.4)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2)
    show(fig)
