"""Chapter 3's figures: the tuning, the SMC variables, the paper's Figure 7 and the initial-offset check.

Each function takes the result of an experiment of
:mod:`frictionlib.book.ch03_smc_tuning` (or a product of its pipeline steps,
read by the chapter from ``config.results``), draws it in the book's style
and shows it (:func:`frictionlib.book.plotting.show`). :func:`save_figure7` writes
the paper's Figure 7 redone for the README (the step ``table2`` calls it).
"""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

from frictionlib.book.schemes import PAPER_KEYS, colour, label, table2_keys
from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["gain_lines", "smc_sweeps", "smc_variables", "figure7", "figure7_pd", "save_figure7",
           "initial_offset"]



def _plain_log_ticks(axis, ticks) -> None:
    axis.set_major_locator(FixedLocator(ticks))
    axis.set_minor_locator(NullLocator())
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))


# ---------------------------------------------------------------------------------------------
# tuning

def gain_lines(lines) -> None:
    """Mean RMS error over the tuning seeds against gain / tuned gain, one panel per scheme
    (``tuning_gain_lines.csv``): admissible points filled, outside the margin hollow, diverged x at the top."""
    keys = [k for k in ("P", "PD", "P_feedforward") if k in set(lines["scheme"])]
    fig, axes = style.figure(1, len(keys), aspect=0.42, sharey=True)
    axes = np.atleast_1d(axes)
    points = (lines.groupby(["scheme", "varied", "factor"], sort=False)
              .agg(rms=("rms", "mean"), admissible=("admissible", "first"), diverged=("diverged", "any"))
              .reset_index())
    finite = points.loc[~points["diverged"], "rms"]
    top = finite.max() * UM * 1.6
    for ax, key in zip(axes, keys):
        for varied, color in (("Kp", "C0"), ("Kd", "C2")):
            p = points[(points["scheme"] == key) & (points["varied"] == varied)]
            if p.empty:
                continue
            ok, bad, div = p[p["admissible"] & ~p["diverged"]], p[~p["admissible"] & ~p["diverged"]], p[p["diverged"]]
            symbol = "$K_p$" if varied == "Kp" else "$K_d$"
            ax.plot(p.loc[~p["diverged"], "factor"], p.loc[~p["diverged"], "rms"] * UM, "-", color=color,
                    label=f"{symbol} varied")
            ax.plot(ok["factor"], ok["rms"] * UM, "o", color=color, ms=5, label=f"_{varied} admissible")
            ax.plot(bad["factor"], bad["rms"] * UM, "o", mfc="none", color=color, ms=6,
                    label=f"_{varied} outside the margin")
            if not div.empty:
                ax.plot(div["factor"], np.full(len(div), top), "x", color=color, ms=7, label=f"_{varied} diverged")
        ax.axvline(1.0, color="k", ls=":", lw=1.0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_log_ticks(ax.xaxis, [0.25, 0.5, 1.0, 2.0])
        ax.set_title(label(key))
        ax.set_xlabel("gain / tuned gain")
    axes[0].set_ylabel("mean RMS error (µm)")
    handles = [Line2D([], [], color="C0", label="$K_p$ varied"), Line2D([], [], color="C2", label="$K_d$ varied"),
               Line2D([], [], ls="none", marker="o", color="0.3", label="admissible"),
               Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", label="outside the margin"),
               Line2D([], [], ls="none", marker="x", color="0.3", label="diverged")]
    fig.legend(handles=handles, loc="outside lower center", ncol=5, handlelength=1.2, columnspacing=0.8)
    show(fig)


def smc_sweeps(sweeps, chosen_bandwidth: float, chosen_rate: float, bandwidth_range, period: float) -> None:
    """SMC mean RMS / max error against $\\lambda T$ and against $\\eta$ (``tuning_smc_sweeps.csv``)."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.42, sharey=True)
    mean = sweeps.groupby(["swept", "bandwidth", "reaching_rate"], sort=False)[["rms", "max"]].mean().reset_index()
    lam = mean[mean["swept"] == "bandwidth"]
    eta = mean[mean["swept"] == "reaching_rate"]
    ax1.axvspan(*bandwidth_range, color="0.9", label="admissible $\\lambda T$")
    ax1.loglog(lam["bandwidth"] * period, lam["rms"] * UM, "o-", color="C0", ms=4, label="RMS")
    ax1.loglog(lam["bandwidth"] * period, lam["max"] * UM, "s--", color="C3", ms=4, label="maximum")
    ax1.axvline(chosen_bandwidth * period, color="k", ls=":", lw=1.0)
    _plain_log_ticks(ax1.xaxis, [0.05, 0.1, 0.2, 0.5, 1.0])
    ax1.set_xlabel("$\\lambda T$")
    ax1.set_ylabel("error, mean over references (µm)")
    ax1.set_title(f"$\\eta$ = {chosen_rate:g} m/s²")
    ax1.legend(loc="lower left")
    ax2.loglog(eta["reaching_rate"], eta["rms"] * UM, "o-", color="C0", ms=4, label="RMS")
    ax2.loglog(eta["reaching_rate"], eta["max"] * UM, "s--", color="C3", ms=4, label="maximum")
    ax2.axvline(chosen_rate, color="k", ls=":", lw=1.0)
    _plain_log_ticks(ax2.xaxis, [0.02, 0.1, 0.5, 2.0, 10.0])
    ax2.set_xlabel("$\\eta$ (m/s²)")
    ax2.set_title(f"$\\lambda$ = {chosen_bandwidth:g} s⁻¹")
    _plain_log_ticks(ax1.yaxis, [1, 2, 5, 10, 20, 50])
    show(fig)


def smc_variables(variables) -> None:
    """Steady-sliding friction with its fluctuation envelope, the estimate $F_s \\pm f_p$, $f_s$ and $v_1$
    (an :class:`~frictionlib.book.ch03_smc_tuning.smc_design.SMCVariables`)."""
    fig, ax = style.figure(aspect=0.62)
    pos = variables.speed > 0
    v = variables.speed[pos] * MM
    order = np.argsort(v)
    ax.fill_between(v[order], variables.envelope_low[pos][order], variables.envelope_high[pos][order],
                    color="C0", alpha=0.25, label=f"±{variables.fluctuation_sigmas:g} std (junctions)")
    ax.semilogx(v[order], np.abs(variables.force[pos])[order], "o-", color="k", ms=4, label="steady sliding, $v > 0$")
    neg = variables.speed < 0
    ax.semilogx(-variables.speed[neg] * MM, np.abs(variables.force[neg]), "s", color="0.4", ms=5, mfc="none",
                label="steady sliding, $v < 0$")
    lo_v, hi_v = (s * MM for s in variables.speed_range)
    F, fp, fs = variables.static_friction, variables.sliding_uncertainty, variables.presliding_uncertainty
    ax.plot([lo_v, hi_v], [F, F], color="C3", lw=2.0, label="$F_s$")
    ax.plot([lo_v, hi_v], [F - fp, F - fp], color="C3", ls="--", label="$F_s \\pm f_p$")
    ax.plot([lo_v, hi_v], [F + fp, F + fp], color="C3", ls="--", label="_upper")
    ax.axvline(variables.presliding_velocity * MM, color="C2", ls=":", lw=1.5, label="$v_1$")
    ax.axhline(fs, color="C1", ls="-.", label="$f_s$")
    _plain_log_ticks(ax.xaxis, [2.0, 5.0, 10.0, 20.0, 30.0])
    ax.set_ylim(0.8, 1.6)
    ax.set_xlabel("sliding speed $|v|$ (mm/s)")
    ax.set_ylabel("friction force (N)")
    fig.legend(loc="outside lower center", ncol=4, handlelength=1.5, columnspacing=1.0)
    show(fig)


# ---------------------------------------------------------------------------------------------
# the paper's Figure 7

def _figure7(run, keys):
    fig, axes = style.figure(len(keys) + 1, 1, aspect=0.3 + 0.22 * len(keys), sharex=True)
    ax0 = axes[0]
    ax0.plot(run.t, run.reference * MM, color="k", lw=1.0, label="reference")
    ax0.set_ylabel("$x_d$ (mm)")
    ax0.set_title(f"reference, seed {run.seed}")
    for ax in axes[2:]:
        ax.sharey(axes[1])
    for ax, key in zip(axes[1:], keys):
        ax.plot(run.t, run.errors[key] * UM, color=colour(key), lw=0.8, label=label(key))
        ax.axvline(run.transient, color="k", ls=":", lw=1.0)
        ax.set_ylabel("error (µm)")
        ax.set_title(f"{label(key)}: RMS {run.rms[key] * UM:.3g} µm, maximum {run.max[key] * UM:.3g} µm")
    axes[-1].set_xlabel("time (s)")
    return fig


def figure7(run) -> None:
    """The paper's Figure 7 redone: the reference on top, then the errors of P, P+FF and SMC on one µm axis
    (a :class:`~frictionlib.book.ch03_smc_tuning.checks.FigureRun`)."""
    show(_figure7(run, PAPER_KEYS))


def figure7_pd(run) -> None:
    """The PD schemes of the same run (not in the paper), on their own µm axis."""
    show(_figure7(run, ("PD", "PD_feedforward")))


def save_figure7(run, path) -> None:
    """:func:`figure7` written to ``path`` as a PNG at twice its shown size (the README's picture)."""
    import matplotlib.pyplot as plt

    fig = _figure7(run, PAPER_KEYS)
    style.check(fig)
    fig.savefig(path, dpi=2 * style.DPI, bbox_inches="tight", pad_inches=0.02, metadata={"Software": None})
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# the initial-offset check

def initial_offset(sweep, limit: float) -> None:
    """The error envelope (largest ``|e|`` over the last part of the record) against the initial offset, per
    scheme, mean over the seeds (``initial_offset.csv``); a diverged run is drawn at the divergence limit."""
    fig, ax = style.figure(aspect=0.58)
    grouped = sweep.groupby(["scheme", "offset"], sort=False).agg(
        envelope=("envelope", lambda e: np.mean(np.minimum(e, limit))), diverged=("diverged", "sum"),
        runs=("diverged", "size")).reset_index()
    for key in [k for k in table2_keys() if k in set(grouped["scheme"])]:
        g = grouped[grouped["scheme"] == key]
        ax.loglog(g["offset"] * UM, g["envelope"] * UM, "o-", color=colour(key), ms=4, label=label(key))
        d = g[g["diverged"] > 0]
        if not d.empty:
            ax.loglog(d["offset"] * UM, d["envelope"] * UM, "x", color=colour(key), ms=9, mew=2,
                      label=f"_{key} diverged")
    ax.axhline(limit * UM, color="k", ls="--", lw=1.0, label="divergence limit")
    _plain_log_ticks(ax.xaxis, [50, 100, 200, 500, 1000, 2000])
    ax.set_xlabel("initial offset $x(0) - x_d(0)$ (µm)")
    ax.set_ylabel("late error envelope (µm)")
    fig.legend(loc="outside lower center", ncol=6, handlelength=1.5, columnspacing=1.0)
    show(fig)
