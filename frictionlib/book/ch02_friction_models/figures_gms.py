"""Chapter 2's figures of the GMS identified from the plant, and of what the GMS clamp changes (drawing only).

The report is :func:`frictionlib.book.ch02_friction_models.gms_identification.gms_fit_report`,
the comparison :func:`frictionlib.book.ch02_friction_models.gms_identification.clamp_comparison`.
"""
from __future__ import annotations

import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["MS", "presliding", "steady_sliding_fit", "speed_step", "READINGS", "clamp_comparison"]

#: s -> ms
MS = 1e3


def presliding(report) -> None:
    """Left: the virgin curve under the slow ramp from rest (fitted). Right: the presliding loops (not fitted)."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    ax1.plot(report.plant.virgin_x * UM, report.plant.virgin_force, color="k", label="asperity plant")
    ax1.plot(report.gms.virgin_x * UM, report.gms.virgin_force, color="C3", ls="--",
             label=f"GMS, {report.params.n_elements} elements")
    ax1.set_xlabel("displacement from rest (µm)")
    ax1.set_ylabel("friction force (N)")
    ax1.set_title(f"virgin curve at {report.settings.ramp_speed * MM:g} mm/s")
    ax1.legend(loc="lower right")
    ax2.plot(report.plant.loop_x * UM, report.plant.loop_force, color="k", lw=1.0)
    ax2.plot(report.gms.loop_x * UM, report.gms.loop_force, color="C3", ls="--", lw=1.0)
    ax2.set_xlabel("displacement (µm)")
    ax2.set_title("loops, not fitted")
    show(fig)


def steady_sliding_fit(report) -> None:
    """Steady-sliding force against speed: the plant's means (with the junction-noise band) and the GMS curve."""
    fig, ax = style.figure(aspect=0.5, width=0.85)
    plant = report.plant
    order = np.argsort(np.abs(plant.sliding_speed))
    v = np.abs(plant.sliding_speed[order])
    f = np.sign(plant.sliding_speed[order]) * plant.sliding_force[order]
    spread = plant.sliding_spread[order]
    ax.fill_between(v * MM, f - spread, f + spread, color="0.6", alpha=0.3, label="plant, ±1 standard deviation")
    ax.semilogx(v * MM, f, "ko", ms=4, label="asperity plant (mean)")
    dense = np.geomspace(v.min(), v.max(), 200)
    ax.semilogx(dense * MM, report.params.steady_sliding(dense), color="C3", label="GMS: $s(v) + \\sigma_2 v$")
    ax.set_xlabel("sliding speed $v$ (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.legend(loc="upper right")
    show(fig)


def speed_step(report) -> None:
    """Force after a step of the sliding speed, up and down (the plant averaged over the repeats)."""
    fig, axes = style.figure(1, 2, aspect=0.45, sharey=True)
    v_a, v_b = report.settings.step_speeds
    t = report.plant.step_time
    for row, ax, (a, b) in zip((0, 1), axes, ((v_a, v_b), (v_b, v_a))):
        ax.plot(t * MS, report.plant.step_force[row], color="k", lw=1.0, label="asperity plant")
        ax.plot(t * MS, report.gms.step_force[row], color="C3", ls="--", label="GMS")
        ax.set_xlabel("time from the step (ms)")
        ax.set_title(f"{a * MM:g} to {b * MM:g} mm/s")
    axes[0].set_ylabel("friction force (N)")
    axes[0].legend(loc="center right")
    show(fig)


#: how each reading is drawn: (label, colour, line style)
READINGS = {
    "clamp": ("clamp, stays stuck (the book's GMS)", "k", "-"),
    "slip": ("literal $|F_i|$ reading: slips", "C3", "--"),
    "unclamped": ("literal signed reading: no clamp", "C0", "-."),
}


def clamp_comparison(comparison) -> None:
    """Force after a fast reversal from slow sliding, for the clamp and the two literal readings."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    for r, force in zip(comparison.readings, comparison.force):
        label, color, ls = READINGS[r]
        ax1.plot(comparison.t * MS, force, color=color, ls=ls, lw=1.4, label=label)
        ax2.plot(comparison.displacement * UM, force, color=color, ls=ls, lw=1.4)
    ax1.set_xlabel("time from the reversal (ms)")
    ax1.set_ylabel("friction force (N)")
    ax2.set_xlim(-2.0, 40.0)
    ax2.set_xlabel("displacement from the reversal (µm)")
    ax1.set_title("against time")
    ax2.set_title("against displacement")
    fig.legend(*ax1.get_legend_handles_labels(), loc="outside lower center", ncols=2)
    show(fig)
