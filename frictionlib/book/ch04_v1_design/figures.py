"""Chapter 4's figures: the band v1 of sinusoids (the paper's Figures 5 and 6), where the plant leaves
the laws, and the SMC around the designed v1. Data from :mod:`frictionlib.book.ch04_v1_design.design`."""
from __future__ import annotations

import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style
from frictionlib.stats import mean_interval

__all__ = ["BAND_COLOR", "CURVE_COLOR", "LOOP_COLOR", "friction_velocity_loops", "v1_laws", "law_deviations",
           "closed_loop_sweep"]

BAND_COLOR, CURVE_COLOR, LOOP_COLOR = "0.82", "C1", "C0"


def friction_velocity_loops(loops) -> None:
    """The paper's Figure 5: friction against velocity, frequency falling along the top row (at one
    amplitude), amplitude falling along the bottom row (at one frequency).

    Every panel of a row has the same axes (the row's largest band times four), so the band
    ``[-v1, v1]`` (grey) visibly shrinks from left to right; the sliding curve with its
    tolerance tube is orange, the loop (last periods) blue.
    """
    rows = loops.rows
    ncol = max(len(r) for r in rows)
    fig, axes = style.figure(len(rows), ncol, aspect=0.7, sharey=True, squeeze=False)
    for r, runs in enumerate(rows):
        span = 4.0 * float(np.max(loops.v1[list(runs)]))
        grid = np.linspace(-span, span, 401)
        curve = loops.sliding.curve(grid)
        for c, b in enumerate(runs):
            ax = axes[r, c]
            v1 = loops.v1[b]
            ax.axvspan(-v1 * MM, v1 * MM, color=BAND_COLOR, label="band $[-v_1, v_1]$")
            ax.fill_between(grid * MM, curve - loops.tolerance, curve + loops.tolerance, color=CURVE_COLOR,
                            alpha=0.25, lw=0, label="sliding curve ± tolerance")
            ax.plot(grid * MM, curve, color=CURVE_COLOR, lw=1.0, ls="--", label="steady sliding")
            keep = np.abs(loops.velocity[b]) <= span
            ax.plot(np.where(keep, loops.velocity[b], np.nan) * MM, loops.friction[b], color=LOOP_COLOR, lw=0.8,
                    label="asperity plant")
            ax.set_xlim(-span * MM, span * MM)
            head = f"f = {loops.frequency[b]:g} Hz" if r == 0 else f"A = {loops.amplitude[b] * MM:g} mm"
            ax.set_title(f"{head}\n$v_1$ = {v1 * MM:.3g} mm/s")
            ax.set_xlabel("velocity (mm/s)")
        first = runs[0]
        fixed = f"A = {loops.amplitude[first] * MM:g} mm" if r == 0 else f"f = {loops.frequency[first]:g} Hz"
        axes[r, 0].set_ylabel(f"{fixed}\nfriction (N)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2)
    show(fig)


def v1_laws(results) -> None:
    """The paper's Figure 6: ``v1`` against frequency with the line ``a f``, against amplitude with ``c sqrt(A)``."""
    fits = results.fits["plant"]
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.42)
    row = results.row("frequency")
    f = np.linspace(0.0, row["frequency_Hz"].max() * 1.05, 200)
    ax1.plot(row["frequency_Hz"], row["v1_m_per_s"] * MM, "o", color="C0", label="measured")
    ax1.plot(f, fits.frequency_fit(f) * MM, color="C0", lw=1.0, label="$v_1 = a f$")
    ax1.set_xlabel("frequency $f$ (Hz)")
    ax1.set_ylabel("$v_1$ (mm/s)")
    ax1.set_title(f"A = {results.design.row_amplitude * MM:g} mm")
    row = results.row("amplitude")
    a = np.linspace(0.0, row["amplitude_m"].max() * 1.05, 200)
    ax2.plot(row["amplitude_m"] * MM, row["v1_m_per_s"] * MM, "o", color="C3", label="measured")
    ax2.plot(a * MM, fits.amplitude_fit(a) * MM, color="C3", lw=1.0, label=r"$v_1 = c\sqrt{A}$")
    ax2.set_xlabel("amplitude $A$ (mm)")
    ax2.set_title(f"f = {results.design.row_frequency:g} Hz")
    for ax in (ax1, ax2):
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.legend(loc="upper left")
    show(fig)


def law_deviations(results) -> None:
    """Where the plant leaves the paper's laws.

    Left: ``v1 / (kappa f sqrt(A)) - 1`` against frequency, one line per amplitude for the plant
    (solid, coloured) and for the plant without ageing (grey, dotted). Right: each run's presliding
    distance against the time the motion takes from the turning point to it, with the law's ``d``,
    the plant's presliding range (chapter 2) and the virgin curve's full-yield distance.
    """
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.5)
    amplitudes = sorted(results.design.amplitudes)
    for name, styling in (("no_ageing", dict(color="0.55", ls=":", lw=1.2)), ("plant", {})):
        runs, law = results.runs(name), results.fits[name].law
        for i, a in enumerate(amplitudes):
            one = runs[np.isclose(runs["amplitude_m"], a, rtol=1e-12, atol=0)].sort_values("frequency_Hz")
            resid = one["v1_m_per_s"] / law(one["amplitude_m"], one["frequency_Hz"]) - 1.0
            if name == "plant":
                ax1.plot(one["frequency_Hz"], 100 * resid, marker="o", ms=3, lw=1.2, color=f"C{i}",
                         label=f"{a * MM:g} mm")
            else:
                ax1.plot(one["frequency_Hz"], 100 * resid, label="no ageing" if i == 0 else "_none", **styling)
    ax1.axhline(0.0, color="k", lw=0.6)
    ax1.set_xlabel("frequency $f$ (Hz)")
    ax1.set_ylabel(r"$v_1/(\kappa f\sqrt{A}) - 1$ (%)")
    ax1.set_title("residual of the kinematic law")
    ax1.legend(ncol=2, title="amplitude A", loc="upper right")
    for name, marker, color, label in (("plant", "o", "C0", "plant"), ("no_ageing", "s", "0.45", "no ageing")):
        runs = results.runs(name)
        ax2.semilogx(runs["dwell_s"] * 1e3, runs["presliding_distance_m"] * UM, marker, ms=3.5, color=color,
                     mfc="none" if name == "no_ageing" else color, label=label)
    p = results.presliding["plant"]
    ax2.axhline(p["law_distance_m"] * UM, color="C0", ls="--", lw=1.0, label="law's $d$")
    ax2.axhline(results.presliding_range["distance"] * UM, color="C3", ls="-.", lw=1.0, label="presliding range")
    ax2.axhline(p["full_yield_m"] * UM, color="k", ls=":", lw=1.0, label="virgin curve, all yielded")
    ax2.set_xlabel("time from the turning point (ms)")
    ax2.set_ylabel("presliding distance $d$ (µm)")
    ax2.set_title("distance against dwell")
    ax2.legend(loc="upper left")
    show(fig)


def closed_loop_sweep(sweep) -> None:
    """The SMC's RMS error against the switching speed relative to the design (each seed grey, the mean
    with its 95 % interval), and the control's total variation."""

    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    for i in range(sweep.seeds.size):
        ax1.plot(sweep.factors, sweep.rms_error[i] * UM, color="0.75", lw=0.6, label="each seed" if i == 0 else "_s")
    mean, half = mean_interval(sweep.rms_error * UM, axis=0)
    ax1.fill_between(sweep.factors, mean - half, mean + half, color="C0", alpha=0.25, lw=0, label="95 % interval")
    ax1.plot(sweep.factors, mean, "o-", color="C0", ms=3.5, label="mean")
    tv, tv_half = mean_interval(sweep.control_tv / 1e3, axis=0)
    ax2.fill_between(sweep.factors, tv - tv_half, tv + tv_half, color="C1", alpha=0.25, lw=0)
    ax2.plot(sweep.factors, tv, "s-", color="C1", ms=3.5, label="mean")
    for ax in (ax1, ax2):
        ax.axvline(1.0, color="C3", ls="--", lw=1.0, label="design")
        ax.axvline(sweep.optimum_factor, color="C2", ls=":", lw=1.4, label="least mean error")
        ax.set_xlabel("$v_1$ / designed $v_1$")
    ax1.set_ylabel("RMS tracking error (µm)")
    ax1.set_title("tracking error")
    ax1.legend(loc="upper right")
    ax2.set_ylabel("control total variation (kN/s)")
    ax2.set_title("control activity")
    show(fig)
