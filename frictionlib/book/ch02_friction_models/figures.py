"""Chapter 2's figures of the friction phenomena of the asperity plant (drawing only).

Each function takes the result of the experiment of the same name in
:mod:`frictionlib.book.ch02_friction_models.phenomena`, draws it in the book's style
(:mod:`frictionlib.book.style`), ends with :func:`frictionlib.book.plotting.show`
and returns None.
"""
from __future__ import annotations

import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["MS", "presliding_memory", "steady_sliding", "frictional_lag", "break_away", "dwell_time",
           "STICK_SLIP_TRACES", "TRACE_WINDOW", "stick_slip", "presliding_band", "step_size"]

#: s -> ms
MS = 1e3


def presliding_memory(res) -> None:
    """Force against displacement along the path (left) and a zoom on the minor loop (right)."""
    fig, axes = style.figure(1, 2, aspect=0.5)
    i = res.corner_index
    lo, hi = res.corners[2], res.corners[3]
    for ax in axes:
        ax.plot(res.reference_x * UM, res.reference_force, color="C1", ls="--", lw=2.5, alpha=0.6,
                label="same surface, no minor loop")
        ax.plot(res.x[: i[1] + 1] * UM, res.force[: i[1] + 1], color="k", label="virgin curve")
        ax.plot(res.x[i[1]: i[2] + 1] * UM, res.force[i[1]: i[2] + 1], color="C0", label="first reversal")
        ax.plot(res.x[i[2]: i[4] + 1] * UM, res.force[i[2]: i[4] + 1], color="C3", label="minor loop")
        ax.plot(res.x[i[4]:] * UM, res.force[i[4]:], color="C0", ls="-.", label="after the minor loop")
        ax.set_xlabel("displacement (µm)")
    axes[0].set_ylabel("friction force (N)")
    axes[0].set_title("the whole path")
    sel = (res.x >= lo) & (res.x <= hi)
    pad = 0.1 * (hi - lo)
    axes[1].set_xlim((lo - pad) * UM, (hi + pad) * UM)
    axes[1].set_ylim(res.force[sel].min() - 0.05, res.force[sel].max() + 0.05)
    axes[1].set_title("zoom on the minor loop")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=3)
    show(fig)


def steady_sliding(res) -> None:
    """Steady-sliding force against speed: both signs on a log axis with the junction noise, and linear."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    pos, neg = res.speed > 0, res.speed < 0
    v, f, s = res.speed[pos] * MM, res.force[pos], res.fluctuation[pos]
    ax1.fill_between(v, f - s, f + s, color="C0", alpha=0.2, label="±1 standard deviation")
    ax1.semilogx(v, f, "o-", color="C0", ms=3, label="$v > 0$")
    ax1.semilogx(-res.speed[neg] * MM, -res.force[neg], "x", color="C1", ms=5, label="$v < 0$, sign flipped")
    ax1.semilogx(v, f - res.viscous[pos], "k:", lw=1.2, label="without $\\sigma_2 v$")
    ax1.set_xlabel("speed $|v|$ (mm/s)")
    ax1.set_ylabel("friction force (N)")
    ax2.plot(res.speed * MM, res.force, "o-", ms=3, color="C0")
    ax2.axhline(0.0, color="k", lw=0.5)
    ax2.set_xlabel("speed $v$ (mm/s)")
    ax2.set_title("both signs, linear axis")
    ax1.set_title("log axis, both signs folded")
    # below both panels: inside the left one the legend covered a point of the curve
    fig.legend(*ax1.get_legend_handles_labels(), loc="outside lower center", ncol=2)
    show(fig)


def frictional_lag(res) -> None:
    """Force-velocity loop with arrows for the direction, and the steady-sliding curve."""
    fig, ax = style.figure(aspect=0.55, width=0.8)
    sp = np.append(res.speed, res.speed[0]) * MM
    fo = np.append(res.force, res.force[0])
    ax.plot(sp, fo, "o-", ms=2.5, color="C0", label="oscillating speed (phase average)")
    for i in (len(res.speed) // 8, 5 * len(res.speed) // 8):
        ax.annotate("", xy=(sp[i + 1], fo[i + 1]), xytext=(sp[i], fo[i]),
                    arrowprops=dict(arrowstyle="->", color="C0", lw=1.5))
    ax.plot(res.steady.speed * MM, res.steady.force, "s--", ms=4, color="k", label="steady sliding")
    ax.set_xlabel("speed $v$ (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.legend(loc="upper right")
    show(fig)


def break_away(res) -> None:
    """Applied force against displacement per rate, and the break-away force against the rate."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    for b, rate in enumerate(res.rate):
        ax1.plot(res.x[b] * UM, res.u[b], lw=1.2, label=f"{rate:g}")
    ax1.axvline(res.break_away_displacement * UM, color="k", ls=":", lw=1.0)
    ax1.set_xlabel("displacement (µm)")
    ax1.set_ylabel("applied force (N)")
    ax1.legend(title="rate (N/s)", ncols=2, loc="lower right")
    ax2.semilogx(res.rate, res.break_away_force, "o-", color="C3", label="break-away force")
    ax2.axhline(res.static_force, color="k", ls="--", lw=1.0, label="quasi-static capacity")
    ax2.set_xlabel("rate of the applied force (N/s)")
    ax2.set_ylabel("break-away force (N)")
    ax2.legend(loc="upper left")
    show(fig)


def dwell_time(res) -> None:
    """Force after the restart for each dwell, and the peak (static) force against the dwell time."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.45)
    for i, tw in enumerate(res.dwell_time):
        ax1.plot(res.restart_travel * UM, res.restart_force[i], lw=1.0, label=f"{tw:g}")
    ax1.axhline(res.sliding_force, color="k", ls=":", lw=1.0)
    ax1.set_xlabel("travel after the restart (µm)")
    ax1.set_ylabel("friction force (N)")
    ax1.legend(title="dwell (s)", ncols=2, loc="upper right")
    ax2.semilogx(res.dwell_time, res.peak_force, "o-", color="C3", label="peak on restart")
    ax2.axhline(res.zero_dwell_peak, color="C3", ls="--", lw=1.0, label="peak, no dwell")
    ax2.axhline(res.sliding_force, color="k", ls=":", lw=1.0, label="sliding, before the hold")
    ax2.set_xlabel("dwell time (s)")
    ax2.set_ylabel("static friction (N)")
    ax2.legend(loc="lower right")
    show(fig)


#: the traces the stick-slip figure shows: (dashpot N s/m, drive speed m/s, matched within 1 %)
STICK_SLIP_TRACES = ((0.0, 3.162e-4), (0.0, 1e-2), (10.0, 1e-2))
#: the time the traces show after the settling time [s]
TRACE_WINDOW = 1.5


def stick_slip(res, traces=STICK_SLIP_TRACES, shown: float = TRACE_WINDOW) -> None:
    """Top: the size of the stick-slip oscillation against the drive speed, for each damping (filled:
    stick-slip, open: steady sliding). Bottom: the slider speed of a few runs over ``shown`` seconds."""
    fig, axes = style.figure(2, len(traces), aspect=0.75, height_ratios=(1.3, 1.0))
    grid = axes[0, 0].get_gridspec()
    for ax in axes[0]:
        ax.remove()
    top = fig.add_subplot(grid[0, :])
    for c, damping in enumerate(res.damping):
        color = f"C{c}"
        label = "bare spring" if damping == 0 else f"with a dashpot, $c$ = {damping:g} N s/m"
        top.loglog(res.drive_speed * MM, res.speed_swing[c], "-", color=color, lw=1.2, label=label)
        stuck = res.stick_slip[c]
        top.loglog(res.drive_speed[stuck] * MM, res.speed_swing[c, stuck], "o", color=color, ms=6)
        top.loglog(res.drive_speed[~stuck] * MM, res.speed_swing[c, ~stuck], "o", color=color, ms=6,
                   mfc="white")
    top.set_xlabel("drive speed $V$ (mm/s)")
    top.set_ylabel("speed swing $\\Delta\\bar v / V$")
    top.legend(loc="lower left")
    for ax, (damping, speed) in zip(axes[1], traces):
        c, b = res.index(damping, speed)
        window = (res.t > res.settle) & (res.t <= res.settle + shown)
        ax.plot(res.t[window] - res.settle, res.mean_speed[c, b, window] / res.drive_speed[b],
                color=f"C{c}", lw=1.0)
        ax.axhline(1.0, color="k", ls=":", lw=0.8)
        ax.set_title(f"$V$ = {res.drive_speed[b] * MM:.2g} mm/s, $c$ = {damping:g}")
        ax.set_xlabel("time (s)")
    axes[1, 0].set_ylabel("$\\bar v / V$")
    show(fig)


def presliding_band(res) -> None:
    """Friction against velocity, the steady-sliding curve with its tolerance tube, the band ``[-v1, v1]``."""
    fig, ax = style.figure(aspect=0.6)
    lim = 1.2 * np.max(np.abs(res.force))
    ax.axvspan(-res.v1 * MM, res.v1 * MM, color="0.85", label="presliding band $|v| < v_1$")
    order = np.argsort(res.steady.speed)
    vs, fs = res.steady.speed[order] * MM, res.steady.force[order]
    for sign in (-1, 1):
        side = np.sign(vs) == sign
        ax.fill_between(vs[side], fs[side] - res.tolerance, fs[side] + res.tolerance, color="C1", alpha=0.25,
                        label="sliding curve ± tolerance" if sign > 0 else None)
        ax.plot(vs[side], fs[side], "k--", lw=1.2, label="steady sliding" if sign > 0 else None)
    ax.plot(res.v * MM, res.force, color="C0", lw=0.9, label="asperity plant")
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("velocity $v$ (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.legend(loc="lower right")
    show(fig)


def step_size(res) -> None:
    """Friction force against displacement per plant step, one panel per force amplitude."""
    na = res.force_amplitudes.size
    fig, axes = style.figure(1, na, aspect=0.45, squeeze=False)
    for a in range(na):
        ax = axes[0, a]
        span = np.ptp(res.x[-1, a])
        scale, unit = (UM, "µm") if span < 1e-3 else (MM, "mm")
        for i, h in enumerate(res.steps):
            ax.plot(res.x[i, a] * scale, res.force[i, a], lw=1.2, ls="-" if i == 0 else "--",
                    label=f"{h * MS:g} ms")
        ax.set_xlabel(f"displacement ({unit})")
        ax.set_title(f"$U$ = {res.force_amplitudes[a]:g} N")
    axes[0, 0].set_ylabel("friction force (N)")
    axes[0, 0].legend(title="step $h$", loc="lower right")
    show(fig)
