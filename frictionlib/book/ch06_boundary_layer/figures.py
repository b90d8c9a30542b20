"""Chapter 6's figures: the paper's Figure 9 redone, the width sweep, its Pareto front, the error bound and
the largest breach of the bound. Data from :mod:`frictionlib.book.ch06_boundary_layer.report`."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from frictionlib.book.ch06_boundary_layer.experiments import CONDITION_LABELS, CONDITIONS
from frictionlib.book.ch06_boundary_layer.report import pareto_mask
from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["ZOOM", "figure9", "sweep", "pareto", "error_bound", "bound_breach"]

ZOOM = (5.0, 5.1)   # s: the stretch of the control shown enlarged


def figure9(result) -> None:
    """Error and control of the switching law (top) and of the paper's layer (bottom), with a 0.1 s zoom of
    the control; the dotted lines are the bound ``+-Phi/lambda``."""
    lam = float(result.params.bandwidth)
    fig, axes = style.figure(2, 3, aspect=0.62, sharex="col", sharey="col",
                             gridspec_kw={"width_ratios": [2, 2, 1.2]})
    rows = (("sign(s)", result.switching, None), ("layer", result.layer, result.boundary_layer))
    for i, (name, r, phi) in enumerate(rows):
        t = r.t
        ax = axes[i, 0]
        ax.plot(t, UM * r.error[0], lw=0.6, color="C0", label="error")
        if phi is not None:
            for sign in (1, -1):
                ax.axhline(sign * UM * phi / lam, color="k", ls=":", lw=0.9,
                           label=r"$\pm\Phi/\lambda$" if sign > 0 else "_bound")
        ax.set_ylabel(f"{name}\nerror (µm)")
        axes[i, 1].plot(t, r.control[0], lw=0.4, color="C1")
        axes[i, 1].set_ylabel("control $u$ (N)")
        keep = (t >= ZOOM[0]) & (t <= ZOOM[1])
        axes[i, 2].plot(t[keep], r.control[0, keep], lw=0.8, color="C1", marker=".", ms=2)
    axes[0, 0].set_title("tracking error")
    axes[0, 1].set_title("control")
    axes[0, 2].set_title("enlarged")
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    show(fig)


def _mark_bands(ax, results) -> None:
    """Vertical lines at the sampling limits delta/2 and delta of both gains and at the paper's layer."""
    for regime, sub, color in (("sliding", "p", "0.55"), ("presliding", "s", "0.15")):
        step = results.steps[regime]
        ax.axvline(MM * step / 2, color=color, ls=":", lw=1.0, label=f"$\\delta_{sub}/2$")
        ax.axvline(MM * step, color=color, ls="--", lw=1.0, label=f"$\\delta_{sub}$")
    ax.axvline(MM * results.paper_width, color="C3", lw=0.9, alpha=0.7, label="paper's layer")


def sweep(results) -> None:
    """RMS and maximum error, control total variation and its power above the chattering frequency against
    ``Phi`` (mean over the seeds, band: least to largest), both conditions; dashed: the switching law."""
    fig, axes = style.figure(2, 2, aspect=0.85, sharex=True)
    panels = [("rms_error_m", UM, "RMS error (µm)"), ("max_error_m", UM, "max error (µm)"),
              ("control_tv_N_per_s", 1.0, "control TV (N/s)"),
              ("control_hf_power_N2", 1.0, f"power > {results.settings.chatter_frequency:g} Hz (N²)")]
    for ax, (col, scale, label) in zip(axes.ravel(), panels):
        for j, condition in enumerate(CONDITIONS):
            mean, low, high, switching = results.grouped(condition)
            phi = MM * mean.index.to_numpy()
            ax.plot(phi, scale * mean[col], marker="o", ms=3, color=f"C{j}",
                    label=f"layer, {CONDITION_LABELS[condition]}")
            ax.fill_between(phi, scale * low[col], scale * high[col], color=f"C{j}", alpha=0.2, lw=0)
            ax.axhline(scale * switching[col], color=f"C{j}", ls="--", lw=1.0,
                       label=f"switching, {CONDITION_LABELS[condition]}")
        _mark_bands(ax, results)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.tick_params(labelsize=10)
        style.plain_log_ticks(ax)
        ax.set_ylabel(label)
    for ax in axes[1]:
        ax.set_xlabel(r"layer $\Phi$ on $s$ (mm/s)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=10)
    show(fig)


def pareto(results) -> None:
    """RMS error against the control's total variation, one curve per condition parametrised by ``Phi``:
    the Pareto front (line), dominated widths (open), the switching law (star), the paper's layer (square),
    the recommended layer (ring)."""
    fig, ax = style.figure(aspect=0.62)
    for j, condition in enumerate(CONDITIONS):
        mean, _, _, switching = results.grouped(condition)
        tv, rms = mean["control_tv_N_per_s"].to_numpy(), UM * mean["rms_error_m"].to_numpy()
        phis = mean.index.to_numpy()
        front = pareto_mask(tv, rms)
        order = np.argsort(tv[front])
        color = f"C{j}"
        ax.plot(tv[front][order], rms[front][order], color=color, marker="o", ms=4,
                label=f"{CONDITION_LABELS[condition]}: front")
        ax.scatter(tv[~front], rms[~front], facecolors="none", edgecolors=color, s=22, label="_dominated")
        ax.scatter([switching["control_tv_N_per_s"]], [UM * switching["rms_error_m"]], marker="*", s=130,
                   color=color, edgecolors="k", label="_switching")
        for width, marker, size in ((results.paper_width, "s", 70), (results.recommended, "o", 150)):
            at = np.isclose(phis, width, rtol=1e-9, atol=0.0)
            ax.scatter(tv[at], rms[at], marker=marker, s=size, facecolors="none",
                       edgecolors="C3" if marker == "s" else "k", linewidths=1.4, label="_mark")
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="", marker="o", mfc="none", mec="0.3", label="dominated width"),
                Line2D([], [], ls="", marker="*", ms=11, mfc="0.6", mec="k", label="switching sign(s)"),
                Line2D([], [], ls="", marker="s", ms=8, mfc="none", mec="C3", label="paper's layer"),
                Line2D([], [], ls="", marker="o", ms=11, mfc="none", mec="k", label=r"$\Phi = \delta_s$")]
    ax.set_xscale("log")
    ax.set_yscale("log")
    style.plain_log_ticks(ax)
    ax.set_xlabel("chattering: control total variation (N/s)")
    ax.set_ylabel("RMS tracking error (µm)")
    ax.legend(handles=handles, loc="upper right")
    show(fig)


def error_bound(results) -> None:
    """Largest ``|e|`` after the transient over ``Phi/lambda`` against ``Phi``: the frictionless plant with a
    disturbance below and above ``K``, and the asperity plant (mean over the seeds)."""
    fig, ax = style.figure(aspect=0.6)
    mean = results.grouped("true_state")[0]
    for fraction, rows in results.bound.groupby("disturbance_fraction"):
        ax.plot(MM * rows["boundary_layer_m_per_s"], rows["max_error_over_bound"], marker="o", ms=3,
                label=f"no friction, $|d| \\leq {fraction:g}K$")
    ax.plot(MM * mean.index.to_numpy(), mean["max_error_over_bound"], marker="s", ms=3, color="k",
            label="asperity plant")
    ax.axhline(1.0, color="k", lw=0.8, ls="-.", label=r"bound $|e| = \Phi/\lambda$")
    _mark_bands(ax, results)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"layer $\Phi$ on $s$ (mm/s)")
    ax.set_ylabel(r"max $|e|$ / ($\Phi/\lambda$)")
    ax.legend(loc="upper right", ncol=2)
    show(fig)


def bound_breach(breach) -> None:
    """Around the largest excursion beyond the bound: ``|e|`` over ``Phi/lambda``, ``s/Phi``, the friction
    mismatch over the gain, and the regime velocity with ``+-v1``."""
    fig, axes = style.figure(4, 1, aspect=0.9, sharex=True)
    t = 1e3 * breach.t
    series = ((breach.error_ratio, r"$|e|\,\lambda/\Phi$", (1.0,)), (breach.s_ratio, r"$s/\Phi$", (1.0, -1.0)),
              (breach.mismatch, r"$|f - \hat f|/K$", (1.0,)),
              (MM * breach.velocity, "velocity (mm/s)", (MM * breach.v1, -MM * breach.v1)))
    for ax, (y, label, levels), color in zip(axes, series, ("C0", "C1", "C3", "C2")):
        ax.plot(t, y, color=color, label=label)
        for level in levels:
            ax.axhline(level, color="k", ls=":", lw=0.9)
        ax.set_ylabel(label)
    axes[-1].set_xlabel("time from the largest excursion (ms)")
    show(fig)
