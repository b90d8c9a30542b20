"""What chapter 7 shows: its tables in display units, from the stored products.

The numbers its prose quotes are :mod:`.numbers`.

Every function takes the :class:`~.products.IdentificationResults` of
:func:`~.products.load_results`; nothing here simulates.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.units import MM, UM
from frictionlib.book.display import interval_cell, interval_parts, round_sig
from frictionlib.book.ch07_identification import study as st

__all__ = ["LABELS", "identified_text", "protocol_table", "variables_table", "uncertainty_table", "speed_range_table",
           "break_away_table", "premise_table", "VARIANT_LABELS", "smc_table"]

#: display label and scale of each variable of the comparison table
LABELS = {"F_s": ("$F_s$ (N)", 1.0), "f_p": ("$f_p$, steady (N)", 1.0),
          "f_p consistent": ("$f_p$, consistent (N)", 1.0), "f_s": ("$f_s$ (N)", 1.0),
          "kappa": (r"$\gamma$ (mm$^{1/2}$)", MM / np.sqrt(MM)), "v1": ("$v_1$ (mm/s)", MM)}


def identified_text(value: float, low: float, high: float) -> str:
    """The identified value with its bootstrap interval, ``value [low, high]``; a value the bootstrap's
    interval does not hold (a maximum at its interval's end, rounding aside) is shown beside it, not inside."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return interval_cell(value)
    if low <= value <= high:
        return interval_cell(value, low, high)
    lo, hi = interval_parts(low, low, high)[1:]
    return f"{interval_cell(value)} (bootstrap [{lo},\u00a0{hi}])"


def _spread(mean: float, std: float) -> str:
    """The mean over the repeats and their standard deviation (a spread, not an interval)."""
    return f"{round_sig(mean, 3):g}, s\u00a0=\u00a0{round_sig(std, 2):g}"


def protocol_table(res) -> pd.DataFrame:
    return res.protocol.astype({"experiment": object, "commanded": object})


def variables_table(res) -> pd.DataFrame:
    """Identified (value [95 % bootstrap interval]), the repeats (mean and standard deviation ``s``), noise-free
    and model-derived, per variable (the bootstrap standard deviations are in :func:`uncertainty_table`)."""
    rows = []
    for _, r in res.comparison.iterrows():
        label, scale = LABELS[r["variable"]]
        repeats = "" if not np.isfinite(r["repeats_mean"]) else _spread(r["repeats_mean"] * scale,
                                                                          r["repeats_std"] * scale)
        rows.append({"variable": label,
                     "identified [95 %]": identified_text(r["identified"] * scale, r["ci_low"] * scale,
                                                      r["ci_high"] * scale),
                     "repeats": repeats, "noise-free": r["noise_free"] * scale,
                     "model-derived": r["model_derived"] * scale})
    return pd.DataFrame(rows).astype({"variable": object, "identified [95 %]": object, "repeats": object})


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


def smc_table(res) -> pd.DataFrame:
    """The closed loop per variant: f_p, v1, RMS and maximum error (mean [95 % interval]) and their
    paired ratios to the model-derived SMC with the interval."""
    t = res.smc_table()
    first = res.smc_runs.groupby("variant", sort=False).first()
    rows = []
    for _, r in t.iterrows():
        p = first.loc[r["variant"]]
        base = r["variant"] == st.MODEL
        rows.append({"variables": VARIANT_LABELS[r["variant"]], "$f_p$ (N)": p["f_p_N"],
                     "$v_1$ (mm/s)": p["v1_m_per_s"] * MM,
                     "RMS error (µm)": interval_cell(*(UM * r[f"rms_error_m{e}"] for e in ("", "_low", "_high"))),
                     "RMS / model-derived": "–" if base else interval_cell(
                         r["rms_error_m_ratio"], r["rms_error_m_ratio_low"], r["rms_error_m_ratio_high"]),
                     "max error (µm)": interval_cell(*(UM * r[f"max_error_m{e}"] for e in ("", "_low", "_high"))),
                     "max / model-derived": "–" if base else interval_cell(
                         r["max_error_m_ratio"], r["max_error_m_ratio_low"], r["max_error_m_ratio_high"])})
    return pd.DataFrame(rows).astype({k: object for k in ("variables", "RMS error (µm)", "RMS / model-derived",
                                                          "max error (µm)", "max / model-derived")})

