"""Chapter 5's figures: the paper's Figure 8 redone, the disturbance sweeps, the gain margin, velocity estimates.

Each function takes a result of :mod:`frictionlib.book.ch05_noise_robustness`
(or a product read back from the store), draws it in the book's style and ends
with :func:`frictionlib.book.plotting.show`.
"""
from __future__ import annotations

import matplotlib.ticker
import numpy as np
import pandas as pd

from frictionlib.book.ch05_noise_robustness.common import SCHEMES
from frictionlib.book.plotting import show
from frictionlib.book.schemes import colour
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["COLORS", "figure8", "disturbance_sweep", "gain_margin", "velocity_estimates"]

#: the scheme table's colours, by the chapter's labels
COLORS = {label: colour(key) for key, label in SCHEMES.items()}


def _plain_log_ticks(axis, subs=(1.0, 2.0, 5.0)) -> None:
    """Plain numbers (1, 2, 5, 10 ...) instead of powers of ten on a log axis."""
    axis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=subs))
    axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _yerr(rows: pd.DataFrame, column: str) -> np.ndarray:
    """Asymmetric error bars from the ``_low``/``_high`` columns of a summary."""
    return np.vstack([rows[column] - rows[column + "_low"], rows[column + "_high"] - rows[column]])


def figure8(runs) -> None:
    """The example pair's tracking error per scheme, noise-free and disturbed, and what the disturbance adds.

    ``runs``: a :class:`~frictionlib.book.ch05_noise_robustness.Figure8Runs`.
    """
    fig, axes = style.figure(3, 1, aspect=1.0, sharex=True)
    keep = runs.t >= runs.transient
    t = runs.t[keep]
    rms = runs.rms().set_index("scheme")
    for ax, label in zip(axes[:2], runs.error_noise_free):
        ax.plot(t, runs.error_noise_free[label][keep] * UM, color="0.3", lw=0.7, label="noise-free")
        ax.plot(t, runs.error_disturbed[label][keep] * UM, color=COLORS[label], lw=0.7, alpha=0.8,
                label="with the disturbance")
        ax.set_title(f"{label}: RMS {rms.loc[label, 'noise_free_m'] * UM:.3g} µm noise-free, "
                     f"{rms.loc[label, 'disturbed_m'] * UM:.3g} µm disturbed")
        ax.set_ylabel("error (µm)")
    top = np.max(np.abs(axes[0].get_ylim()))
    axes[0].set_ylim(-top, 1.4 * top)          # room for the legend above the curves
    axes[0].legend(loc="upper right", ncol=2)
    for label in runs.error_noise_free:
        added = (runs.error_disturbed[label] - runs.error_noise_free[label])[keep]
        axes[2].plot(t, added * UM, color=COLORS[label], lw=0.7, label=label)
    axes[2].set_title("disturbed minus noise-free")
    axes[2].set_ylabel("error (µm)")
    axes[2].set_xlabel("time (s)")
    top = np.max(np.abs(axes[2].get_ylim()))
    axes[2].set_ylim(-top, 1.4 * top)
    axes[2].legend(loc="upper right", ncol=2)
    show(fig)


def disturbance_sweep(summary: pd.DataFrame, paper_ratios: dict, barely_changed: float,
                      bandwidth_levels, nyquist: float) -> None:
    """RMS ratio (disturbed over noise-free) against the level of a white disturbance and against the bandwidth.

    summary : ``disturbance_sweep.csv``; paper_ratios : the paper's ratio per scheme (its Table 3
    over its Table 2), drawn at level 1; bandwidth_levels : the levels of the bandwidth panel;
    nyquist : the frequency [Hz] at which the white disturbance is drawn in that panel.
    """
    fig, (ax_level, ax_band) = style.figure(2, 1, aspect=1.05)
    s = summary[summary.level > 0]
    for label, color in COLORS.items():
        white = s[(s.scheme == label) & np.isinf(s.bandwidth_Hz)].sort_values("level")
        ax_level.errorbar(white.level, white.rms_ratio, yerr=_yerr(white, "rms_ratio"), color=color, marker="o",
                          ms=4, capsize=2, label=f"{label} (ours)")
        ax_level.plot([1.0], [paper_ratios[label]], marker="*", ms=12, ls="none", color=color,
                      markeredgecolor="k", label=f"{label} (the paper's)")
        for i, level in enumerate(bandwidth_levels):
            band = s[(s.scheme == label) & (s.level == level)].copy()
            band["x"] = np.where(np.isinf(band.bandwidth_Hz), nyquist, band.bandwidth_Hz)
            band = band.sort_values("x")
            ax_band.errorbar(band.x, band.rms_ratio, yerr=_yerr(band, "rms_ratio"), color=color,
                             marker="os^v"[i % 4], ms=4, capsize=2, ls=["-", "--", ":", "-."][i % 4],
                             label=f"{label}, {level:g} × our level")
    for ax in (ax_level, ax_band):
        ax.axhline(1.0 + barely_changed, color="0.5", lw=0.8, ls="--")
        ax.set_yscale("log")
        ax.set_ylabel("RMS error ratio")
        _plain_log_ticks(ax.yaxis, subs=(1.0, 1.5, 2.0, 3.0, 5.0, 7.0))
    ax_level.set_xscale("log", base=2)
    ax_level.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax_level.set_xlabel("level of the white disturbance (× our reading of the paper's)")
    ax_level.legend(loc="upper left", ncol=2)
    ax_band.set_xscale("log")
    _plain_log_ticks(ax_band.xaxis)
    ax_band.set_xlabel(f"bandwidth of the disturbance (Hz); white drawn at {nyquist:g} Hz")
    ax_band.legend(loc="upper left", ncol=2)
    show(fig)


def gain_margin(summary: pd.DataFrame, barely_changed: float, bandwidth: float) -> None:
    """The SMC's RMS ratio against the disturbance std, in N (left) and over $K$ in sliding (right), per gain."""
    fig, (ax_abs, ax_rel) = style.figure(1, 2, aspect=0.55, sharey=True)
    s = summary[summary.level > 0]
    for i, (scale, group) in enumerate(s.groupby("gain_scale", sort=True)):
        group = group.sort_values("level")
        k = group.K_sliding_N.iloc[0]
        label = f"$K$ × {scale:g} ({k:.2g} N)"
        for ax, x in ((ax_abs, group.std_N), (ax_rel, group.std_over_K)):
            ax.errorbar(x, group.rms_ratio, yerr=_yerr(group, "rms_ratio"), color=f"C{i}", marker="o", ms=4,
                        capsize=2, label=label)
        ax_abs.axvline(k, color=f"C{i}", ls=":", lw=1.0)
    for ax in (ax_abs, ax_rel):
        ax.axhline(1.0 + barely_changed, color="0.5", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_log_ticks(ax.xaxis)
        _plain_log_ticks(ax.yaxis)
    ax_abs.set_xlabel(f"$\\sigma$ (N), {bandwidth:g} Hz low-pass")
    ax_abs.set_ylabel("SMC RMS error ratio")
    ax_abs.legend(loc="upper left")
    ax_rel.set_xlabel("$\\sigma$ / $K$ in sliding")
    show(fig)


def velocity_estimates(traces, window: float = 0.12) -> None:
    """The SMC's velocity estimates around the first reference reversal after the transient, one panel per source.

    Each panel shows the run's true velocity, its estimate and (crosses) the samples
    whose regime the estimate misjudges; dotted: $\\pm v_1$.
    """
    t, ref = traces.t, traces.reference_velocity
    start = int(np.searchsorted(t, traces.transient))
    crossings = np.flatnonzero(np.sign(ref[start:-1]) * np.sign(ref[start + 1:]) < 0) + start
    centre = t[crossings[0]] if crossings.size else t[start] + window
    keep = (t >= centre - window / 2) & (t <= centre + window / 2)
    v1 = traces.presliding_velocity
    sources = list(traces.estimate)
    fig, axes = style.figure(len(sources), 1, aspect=0.35 * len(sources), sharex=True, sharey=True)
    for i, (ax, source) in enumerate(zip(axes, sources)):
        truth, estimate = traces.true_velocity[source][keep], traces.estimate[source][keep]
        misjudged = (np.abs(estimate) >= v1) != (np.abs(truth) >= v1)
        ax.plot(t[keep], ref[keep] * MM, color="0.6", lw=1.0, ls="--", label="reference")
        ax.plot(t[keep], truth * MM, color="k", lw=1.2, label="true velocity")
        ax.plot(t[keep], estimate * MM, color=f"C{i}", lw=0.9, label="estimate")
        ax.plot(t[keep][misjudged], estimate[misjudged] * MM, "x", color="C3", ms=5, label="regime misjudged")
        for sign in (-1, 1):
            ax.axhline(sign * v1 * MM, color="0.4", ls=":", lw=1.0)
        ax.set_title(source)
        ax.set_ylabel("velocity (mm/s)")
    axes[0].legend(loc="upper left", ncol=2)
    axes[-1].set_xlabel("time (s)")
    show(fig)
