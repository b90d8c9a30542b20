"""What chapter 7 shows: its tables in display units and the numbers its prose quotes, from the stored products.

Every function takes the :class:`~.products.IdentificationResults` of
:func:`~.products.load_results`; nothing here simulates.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.identification.smc_variables import SPEED_CONSTANCY, acceleration_noise_std
from frictionlib.units import MM, UM
from frictionlib.book.ch07_identification import study as st

__all__ = ["LABELS", "protocol_table", "variables_table", "uncertainty_table", "speed_range_table",
           "break_away_table", "premise_table", "VARIANT_LABELS", "smc_table", "numbers",
           "significant_figures"]

#: display label and scale of each variable of the comparison table
LABELS = {"F_s": ("$F_s$ (N)", 1.0), "f_p": ("$f_p$, steady (N)", 1.0),
          "f_p consistent": ("$f_p$, consistent (N)", 1.0), "f_s": ("$f_s$ (N)", 1.0),
          "kappa": (r"$\kappa$ (mm$^{1/2}$)", MM / np.sqrt(MM)), "v1": ("$v_1$ (mm/s)", MM)}


def _range(low: float, high: float, sig: int = 4) -> str:
    if not (np.isfinite(low) and np.isfinite(high)):
        return ""
    return f"{low:.{sig}g}–{high:.{sig}g}"


def protocol_table(res) -> pd.DataFrame:
    return res.protocol.astype({"experiment": object, "commanded": object})


def variables_table(res) -> pd.DataFrame:
    """Identified (value and 95 % interval), the repeats (mean ± std), noise-free and model-derived, per variable
    (three significant figures; the bootstrap standard deviations are in :func:`uncertainty_table`)."""
    rows = []
    for _, r in res.comparison.iterrows():
        label, scale = LABELS[r["variable"]]
        repeats = "" if not np.isfinite(r["repeats_mean"]) else \
            f"{r['repeats_mean'] * scale:.3g} ± {r['repeats_std'] * scale:.2g}"
        rows.append({"variable": label, "identified": r["identified"] * scale,
                     "95 % interval": _range(r["ci_low"] * scale, r["ci_high"] * scale, 3),
                     "repeats": repeats, "noise-free": r["noise_free"] * scale,
                     "model-derived": r["model_derived"] * scale})
    return pd.DataFrame(rows).astype({"variable": object, "95 % interval": object, "repeats": object})


def uncertainty_table(res) -> pd.DataFrame:
    rows = []
    for _, r in res.uncertainty.iterrows():
        name = r["variable"]
        label, scale = LABELS["kappa"] if name.startswith("kappa") else LABELS[name]
        if name != "kappa" and name.startswith("kappa"):
            label = label.replace(" (", ", branches only (")
        rows.append({"variable": label, "bootstrap std, repeat 0": r["bootstrap_std_repeat0"] * scale,
                     "bootstrap std, mean of repeats": r["mean_bootstrap_std"] * scale,
                     "std over the repeats": r["std_over_repeats"] * scale})
    return pd.DataFrame(rows).astype({"variable": object})


def speed_range_table(res) -> pd.DataFrame:
    t = res.speed_range
    return pd.DataFrame({"range from (mm/s)": t["speed_min_m_per_s"] * MM, "$F_s$ (N)": t["F_s_N"],
                         "$F_s$ std (N)": t["F_s_std_N"], "$f_p$ (N)": t["f_p_N"], "$f_p$ std (N)": t["f_p_std_N"]})


def break_away_table(res) -> pd.DataFrame:
    t = res.break_away
    direction = np.where(t["direction"] > 0, "positive", "negative").astype(object)
    return pd.DataFrame({"ramp": t["ramp"], "direction": direction,
                         "peak (N)": t["peak_N"], "noise-free peak (N)": t["noise_free_peak_N"],
                         "at (µm)": t["peak_displacement_m"] * UM, "applied at break-away (N)": t["applied_force_N"],
                         "capacity of its surface (N)": t["surface_capacity_N"]})


def premise_table(res) -> pd.DataFrame:
    """Per sinusoid frequency, over the amplitudes: the largest |f| below v1, the largest estimate error above
    v1, and the mean share of the samples above v1 outside the steady band."""
    g = res.premise.groupby("frequency_Hz")
    return pd.DataFrame({
        "f (Hz)": g.size().index.to_numpy(),
        "largest $|f|$ below $v_1$ (N)": g["presliding_max_N"].max().to_numpy(),
        r"largest $|f - F_s\,\mathrm{sign}\,v|$ above $v_1$ (N)": g["sliding_max_error_N"].max().to_numpy(),
        "above $v_1$ outside steady $f_p$ (%)": 100 * g["sliding_outside_fraction"].mean().to_numpy()})


#: display names of the closed-loop variants
VARIANT_LABELS = {st.MODEL: "model-derived (chapter 3)", st.STEADY: "identified, steady $f_p$",
                  st.CONSISTENT: "identified, consistent $f_p$"}


def _cell(mean: float, low: float, high: float, scale: float = 1.0) -> str:
    half = 0.5 * (high - low) * scale
    return f"{mean * scale:.3g} ± {half:.2g}"


def _ratio(r: float, low: float, high: float) -> str:
    return f"{r:.3g} ({low:.3g}–{high:.3g})"


def smc_table(res) -> pd.DataFrame:
    """The closed loop per variant: f_p, v1, RMS and maximum error (mean ± half the 95 % interval) and their
    paired ratios to the model-derived SMC with the interval."""
    t = res.smc_table()
    first = res.smc_runs.groupby("variant", sort=False).first()
    rows = []
    for _, r in t.iterrows():
        p = first.loc[r["variant"]]
        base = r["variant"] == st.MODEL
        rows.append({"variables": VARIANT_LABELS[r["variant"]], "$f_p$ (N)": p["f_p_N"],
                     "$v_1$ (mm/s)": p["v1_m_per_s"] * MM,
                     "RMS error (µm)": _cell(r["rms_error_m"], r["rms_error_m_low"], r["rms_error_m_high"], UM),
                     "RMS / model-derived": "–" if base else _ratio(
                         r["rms_error_m_ratio"], r["rms_error_m_ratio_low"], r["rms_error_m_ratio_high"]),
                     "max error (µm)": _cell(r["max_error_m"], r["max_error_m_low"], r["max_error_m_high"], UM),
                     "max / model-derived": "–" if base else _ratio(
                         r["max_error_m_ratio"], r["max_error_m_ratio_low"], r["max_error_m_ratio_high"])})
    return pd.DataFrame(rows).astype({k: object for k in ("variables", "RMS error (µm)", "RMS / model-derived",
                                                          "max error (µm)", "max / model-derived")})


def numbers(res, noise, period: float) -> dict:
    """Every number chapter 7's prose quotes: glue name -> (value in the unit the prose states,
    significant figures)."""
    exp, an = res.settings.experiments, res.settings.analysis
    v = lambda name, col="identified": res.value(name, col)  # noqa: E731
    window = an.window_samples(period)
    runs = res.sliding_runs[res.sliding_runs["condition"] == "identified"]
    speeds = np.abs(runs["speed_m_per_s"])
    level = np.abs(runs["mean_N"])
    spread = 0.5 * (runs["high_N"] - runs["low_N"])
    sr = res.speed_range.sort_values("speed_min_m_per_s")
    ba = res.break_away
    pts = res.v1_points
    law = res.stored["v1_law"]["kappa"]
    fit = law * pts["frequency_Hz"] * np.sqrt(pts["amplitude_m"])
    un = res.uncertainty.set_index("variable")
    by_f = res.premise.groupby("frequency_Hz")
    smc = res.smc_table().set_index("variant")
    out = {
        # the recording and the smoother
        "sample_rate_khz": 1e-3 / period, "window_samples": window, "window_ms": window * period * 1e3,
        "smoothing_order": an.smoothing_order, "position_noise_um": noise.position_noise_std * UM,
        "resolution_um": noise.encoder_resolution * UM, "force_noise_mn": exp.force_noise_std * 1e3,
        "period_ms": period * 1e3,
        "accel_noise_mn": acceleration_noise_std(noise.position_noise_std, period, window) * an.mass * 1e3,
        # the protocol and the definitions
        "settle_mm": an.settle_travel * MM, "blocks": an.sliding_blocks, "ramp_rate": exp.ramp_rate,
        "ramps_per_direction": exp.ramps_per_direction, "sine_periods": exp.sinusoid_periods,
        "repeats": exp.repeats, "band_low_pct": 100 * an.band_quantile, "band_high_pct": 100 * (1 - an.band_quantile),
        "band_share_pct": 100 * (1 - 2 * an.band_quantile), "breakaway_um": an.breakaway_displacement * UM,
        "tolerance": res.tolerance, "n_bootstrap": an.n_bootstrap, "n_sines": len(pts),
        "n_speeds": len(exp.sliding_speeds),
        "speed_constancy_pct": 100 * SPEED_CONSTANCY,
        # sliding
        "slow_speed": speeds.min() * MM, "slow_level": level[speeds == speeds.min()].mean(),
        "fast_speed": speeds.max() * MM, "fast_level": level[speeds == speeds.max()].mean(),
        "junction_spread": spread.mean(), "confidence_pct": 100 * an.confidence,
        "range_lo": sr["speed_min_m_per_s"].iloc[0] * MM, "range_hi": sr["speed_min_m_per_s"].iloc[-1] * MM,
        "fp_range_lo": sr["f_p_N"].iloc[0], "fp_range_hi": sr["f_p_N"].iloc[-1],
        "Fs_range_lo": sr["F_s_N"].iloc[0], "Fs_range_hi": sr["F_s_N"].iloc[-1],
        # break-away
        "peak_at_min_um": ba["peak_displacement_m"].min() * UM,
        "peak_at_max_um": ba["peak_displacement_m"].max() * UM,
        "own_capacity": v("f_s", "model_derived"), "peak_min": ba["peak_N"].min(), "peak_max": ba["peak_N"].max(),
        "clean_over_capacity_min_mn": 1e3 * (ba["noise_free_peak_N"] - ba["surface_capacity_N"]).min(),
        "clean_over_capacity_max_mn": 1e3 * (ba["noise_free_peak_N"] - ba["surface_capacity_N"]).max(),
        "ramp_spread": 0.5 * (ba["peak_N"].max() - ba["peak_N"].min()),
        "noise_on_peak_mn": 1e3 * (ba["peak_N"] - ba["noise_free_peak_N"]).mean(),
        "applied_over_peak": (ba["applied_force_N"] - ba["peak_N"]).mean(),
        "capacity_min": ba["surface_capacity_N"].min(), "capacity_max": ba["surface_capacity_N"].max(),
        # the law
        "v1_noise_pct": 100 * np.max(np.abs(pts["v1_m_per_s"] / pts["v1_noise_free_m_per_s"] - 1)),
        "law_vs_model_pct": 100 * abs(law / res.model_law.kappa - 1), "model_points": res.model_law.n_points,
        "law_misfit_pct": 100 * np.max(np.abs(pts["v1_m_per_s"] / fit - 1)),
        "kappa_repeat_pct": 100 * v("kappa", "repeats_std") / v("kappa", "repeats_mean"),
        # identified against model-derived
        "Fs": v("F_s"), "Fs_model": v("F_s", "model_derived"), "fp": v("f_p"), "fp_model": v("f_p", "model_derived"),
        "fp_clean": v("f_p", "noise_free"), "fs": v("f_s"), "fs_model": v("f_s", "model_derived"),
        "fs_repeats": v("f_s", "repeats_mean"), "fs_repeat_std": v("f_s", "repeats_std"),
        "fp_change_pct": 100 * (1 - v("f_p") / v("f_p", "model_derived")),
        "fs_change_pct": 100 * (v("f_s") / v("f_s", "model_derived") - 1),
        # the bootstrap against the repeats
        "std_of_std_pct": 100 / np.sqrt(2 * (exp.repeats - 1)),
        "Fs_boot_low_pct": 100 * (1 - un.loc["F_s", "bootstrap_std_repeat0"] / un.loc["F_s", "std_over_repeats"]),
        "fs_boot_factor_lo": un.loc["f_s", "std_over_repeats"] / un.loc["f_s", "mean_bootstrap_std"],
        "fs_boot_factor_hi": un.loc["f_s", "std_over_repeats"] / un.loc["f_s", "bootstrap_std_repeat0"],
        "kappa_boot_factor_lo": un.loc["kappa", "mean_bootstrap_std"] / un.loc["kappa", "std_over_repeats"],
        "kappa_boot_factor_hi": un.loc["kappa", "bootstrap_std_repeat0"] / un.loc["kappa", "std_over_repeats"],
        # the premise and the consistent band
        "presliding_max": res.premise["presliding_max_N"].max(),
        "outside_min_pct": 100 * by_f["sliding_outside_fraction"].mean().min(),
        "outside_max_pct": 100 * by_f["sliding_outside_fraction"].mean().max(),
        "error_above_max": res.premise["sliding_max_error_N"].max(),
        "error_above_min": res.premise["sliding_max_error_N"].min(),
        "fp_consistent": v("f_p consistent"),
        "fp_consistent_low": v("f_p consistent", "ci_low"), "fp_consistent_high": v("f_p consistent", "ci_high"),
        "tolerance_plus_fp": res.tolerance + v("f_p"),
        # the closed loop
        "closed_loop_seeds": len(exp.closed_loop_seeds),
        "steady_rms_ratio": smc.loc[st.STEADY, "rms_error_m_ratio"],
        "steady_rms_low": smc.loc[st.STEADY, "rms_error_m_ratio_low"],
        "steady_rms_high": smc.loc[st.STEADY, "rms_error_m_ratio_high"],
        "steady_max_ratio": smc.loc[st.STEADY, "max_error_m_ratio"],
        "consistent_rms_ratio": smc.loc[st.CONSISTENT, "rms_error_m_ratio"],
        "consistent_rms_low": smc.loc[st.CONSISTENT, "rms_error_m_ratio_low"],
        "consistent_rms_high": smc.loc[st.CONSISTENT, "rms_error_m_ratio_high"],
        "consistent_max_ratio": smc.loc[st.CONSISTENT, "max_error_m_ratio"],
        "model_rms_um": smc.loc[st.MODEL, "rms_error_m"] * UM,
        "consistent_rms_um": smc.loc[st.CONSISTENT, "rms_error_m"] * UM,
    }
    return {k: (float(x), significant_figures(k)) for k, x in out.items()}


#: quotes read as factors (two significant figures, like every percentage)
_TWO_FIGURES = {"fs_boot_factor_lo", "fs_boot_factor_hi", "kappa_boot_factor_lo", "kappa_boot_factor_hi"}


#: quotes compared in the third decimal (four significant figures)
_FOUR_FIGURES = {"Fs", "Fs_model"}


def significant_figures(name: str) -> int:
    """How many significant figures the prose quotes a number with: 2 for percentages and factors, 4 where
    the comparison is in the third decimal, else 3."""
    if name in _FOUR_FIGURES:
        return 4
    return 2 if name.endswith("_pct") or name in _TWO_FIGURES else 3
