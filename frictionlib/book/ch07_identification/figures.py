"""Chapter 7's figures, drawn from the products of the pipeline step ``identification``
(:class:`frictionlib.book.ch07_identification.IdentificationResults`)."""
from __future__ import annotations

import matplotlib.ticker
import numpy as np

from frictionlib.book.plotting import show
from frictionlib.units import MM, UM
from frictionlib.book import style

__all__ = ["POSITIVE", "NEGATIVE", "BAND", "CONSISTENT", "sliding_and_break_away", "v1_law", "premise"]

#: colours of the two directions and of the identified band
POSITIVE, NEGATIVE, BAND, CONSISTENT = "C0", "C1", "C2", "C3"


def sliding_and_break_away(res) -> None:
    """Left: the 1-99 % range of |f| of every constant-velocity run (both directions), the noise-free means and
    the identified band F_s +- f_p from v1 up. Right: friction along the ramps up to break-away and f_s."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.48)
    runs = res.sliding_runs
    noisy, clean = runs[runs["condition"] == "identified"], runs[runs["condition"] == "noise-free"]
    directions = ((1.0, POSITIVE, "o", "$v > 0$", 0.94), (-1.0, NEGATIVE, "s", "$v < 0$", 1.06))
    for sign, colour, marker, label, shift in directions:
        sel = noisy[np.sign(noisy["speed_m_per_s"]) == sign].sort_values("speed_m_per_s", key=np.abs)
        speed = np.abs(sel["speed_m_per_s"].to_numpy()) * MM * shift
        mean = np.abs(sel["mean_N"].to_numpy())
        ax1.errorbar(speed, mean, yerr=[mean - sel["low_N"], sel["high_N"] - mean], fmt=marker, ms=4,
                     color=colour, capsize=2, lw=1.0, label=label)
    c = clean[clean["speed_m_per_s"] > 0].sort_values("speed_m_per_s")
    ax1.plot(c["speed_m_per_s"] * MM, np.abs(c["mean_N"]), "k+", ms=7, label="noise-free mean")
    F_s, f_p, v1 = res.value("F_s"), res.value("f_p"), res.value("v1")
    top = np.abs(runs["speed_m_per_s"]).max() * MM * 1.15
    ax1.fill_between([v1 * MM, top], F_s - f_p, F_s + f_p, color=BAND, alpha=0.18, lw=0)
    ax1.axvline(v1 * MM, color="0.3", ls=":", lw=1.0)
    ax1.text(top / 1.05, F_s + f_p + 0.008, r"$F_s \pm f_p$ from $v_1$ up", color="darkgreen", ha="right",
             va="bottom")
    ax1.text(v1 * MM * 0.95, F_s + f_p + 0.05, "$v_1$", ha="right", color="0.3")
    ax1.set_xscale("log")
    ax1.set_xticks([1, 2, 5, 10, 20])
    ax1.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax1.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax1.set_ylim(F_s - f_p - 0.12, None)
    ax1.set_xlabel("speed $|v|$ (mm/s)")
    ax1.set_ylabel("friction $|f|$ (N)")
    ax1.set_title("constant-velocity runs")
    ax1.legend(loc="lower left")
    ramps = res.ramps
    looks = (("identified", dict(color="C0", lw=1.0)), ("noise-free", dict(color="k", lw=0.8, ls="--")))
    for condition, style_kw in looks:
        sub = ramps[ramps["condition"] == condition]
        count = sub["ramp"].nunique()
        for i, (_, g) in enumerate(sub.groupby("ramp")):
            label = (f"{count} ramps" if condition == "identified" else "noise-free") if i == 0 else None
            ax2.plot(g["displacement_m"] * UM, g["friction_N"], label=label, **style_kw)
    f_s = res.value("f_s")
    ax2.axhline(f_s, color=CONSISTENT, ls=":", lw=1.4, label="$f_s$")
    ax2.set_xlabel("displacement from rest (µm)")
    ax2.set_ylabel("friction $|f|$ (N)")
    ax2.set_title("force ramps")
    ax2.legend(loc="lower right")
    show(fig)


def v1_law(res) -> None:
    """Left: one sinusoid's friction against velocity, the sliding curve with the tolerance of the v1
    definition and the measured band. Right: measured v1 of every sinusoid against f sqrt(A), the identified
    law with its interval, the noise-free values and chapter 4's law from the model."""
    fig, (ax1, ax2) = style.figure(1, 2, aspect=0.48)
    loop, curve, tol = res.loop, res.sliding_curve, res.tolerance
    exp = res.settings.experiments
    pts = res.v1_points
    here = pts[np.isclose(pts["amplitude_m"], exp.figure_amplitude)
               & np.isclose(pts["frequency_Hz"], exp.figure_frequency)]
    v1 = float(here["v1_m_per_s"].iloc[0])
    ax1.axvspan(-v1 * MM, v1 * MM, color="0.85", lw=0, label="measured $[-v_1, v_1]$")
    grid, level = curve["velocity_m_per_s"] * MM, curve["friction_N"]
    ax1.fill_between(grid, level - tol, level + tol, color="C1", alpha=0.25, lw=0,
                     label=rf"sliding curve $\pm\,\delta$")
    ax1.plot(loop["velocity_m_per_s"] * MM, loop["friction_N"], color="C0", lw=0.7, label="identified friction")
    ax1.set_xlabel("velocity (mm/s)")
    ax1.set_ylabel("friction (N)")
    ax1.set_title(f"A = {exp.figure_amplitude * MM:g} mm, f = {exp.figure_frequency:g} Hz")
    ax1.legend(loc="upper left")
    z = pts["frequency_Hz"].to_numpy() * np.sqrt(pts["amplitude_m"].to_numpy())
    zgrid = np.linspace(0.0, z.max() * 1.05, 100)
    law = res.stored["v1_law"]
    kappa = res.estimate("kappa")
    ax2.fill_between(zgrid, kappa["ci_low"] * zgrid * MM, kappa["ci_high"] * zgrid * MM, color="C0", alpha=0.2, lw=0)
    ax2.plot(zgrid, law["kappa"] * zgrid * MM, color="C0", label="identified law")
    ax2.plot(z, pts["v1_m_per_s"] * MM, "o", ms=4, color="C0", label="measured $v_1$")
    ax2.plot(z, pts["v1_noise_free_m_per_s"] * MM, "x", ms=5, color="k", label="noise-free")
    ax2.plot(zgrid, res.model_law.kappa * zgrid * MM, "--", color="C3", label="chapter 4 (model)")
    ax2.set_xlabel(r"$f\sqrt{A}$ (Hz m$^{1/2}$)")
    ax2.set_ylabel("$v_1$ (mm/s)")
    ax2.set_title(r"$v_1 = \kappa f \sqrt{A}$")
    ax2.legend(loc="upper left")
    show(fig)


def premise(res) -> None:
    """The estimate error |f - f_hat| on every sinusoid against |v|/v1 (median, 99 % quantile and largest per
    bin), with the band the SMC assumes: f_s below v1, f_p above it (steady and consistent)."""
    fig, ax = style.figure(aspect=0.5)
    prof = res.premise_profile
    mid = 0.5 * (prof["ratio_low"] + prof["ratio_high"])
    for column, label, colour in (("error_max_N", "largest", "k"), ("error_q99_N", "99 % quantile", "0.45"),
                                  ("error_median_N", "median", "C0")):
        ax.plot(mid, prof[column], drawstyle="steps-mid", color=colour, lw=1.3, label=label)
    top = float(prof["ratio_high"].max())
    f_s, f_p, f_c = res.value("f_s"), res.value("f_p"), res.value("f_p consistent")
    ax.plot([0.0, 1.0], [f_s, f_s], color="C4", lw=2.0, label=r"$\Delta f$: $f_s$ below $v_1$")
    ax.plot([1.0, top], [f_p, f_p], color=BAND, lw=2.0, ls="--", label=r"$f_p$ of steady sliding")
    ax.plot([1.0, top], [f_c, f_c], color=CONSISTENT, lw=2.0, ls="-.", label=r"$f_p$ consistent with $v_1$")
    ax.axvline(1.0, color="0.3", ls=":", lw=1.0)
    ax.set_xlim(0.0, top)
    ax.set_ylim(0.0, None)
    ax.set_xlabel(r"speed over the designed band, $|v|/v_1$")
    ax.set_ylabel(r"estimate error $|f - \hat f|$ (N)")
    ax.legend(loc="upper right")
    show(fig)
