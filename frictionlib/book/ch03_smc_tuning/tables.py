"""The chapter's tables as the reader reads them: display units (µm, mm/s), typeset headers, intervals as text.

Each function takes a result (or a product of the pipeline steps, read by the
chapter from ``config.results``) and returns a DataFrame for
:func:`frictionlib.book.display.table`. The computation is elsewhere in the package.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.book.display import interval_cell, round_sig
from frictionlib.units import MM, UM
from frictionlib.book.schemes import label

__all__ = ["interval_text", "pure_p", "tuned_gains", "smc_variables", "table2_errors", "table2_ratios",
           "step_size", "control", "smc_band", "offsets", "feedforward"]

#: the halvings of the plant step, as the reader reads them
_HALVING = {1: "first", 2: "second", 3: "third"}


def interval_text(mean: float, low: float, high: float, scale: float = 1.0) -> str:
    """``mean [low, high]`` after ``scale`` (a unit factor), in the book's one notation
    (:func:`frictionlib.book.display.interval_cell`)."""
    return interval_cell(scale * mean, scale * low, scale * high)


def pure_p(stability: pd.DataFrame) -> pd.DataFrame:
    """:func:`.checks.pure_p_linear_stability` with typeset headers."""
    return pd.DataFrame({"$K_p$ (N/m)": stability["proportional_gain"],
                         "spectral radius $\\rho$": [f"{r:.6f}" for r in stability["spectral_radius"]],
                         "growth rate $\\ln\\rho / T$ (1/s)": stability["growth_rate"],
                         "natural frequency (Hz)": stability["natural_frequency"]})


def tuned_gains(parameters: pd.DataFrame, trace: pd.DataFrame) -> pd.DataFrame:
    """The tuned P/PD gains with the linear loop's radius and $M_s$, and what the search took (``tuning_trace.csv``)."""
    rows = []
    by = parameters.set_index("scheme")
    for key in ("P", "PD", "P_feedforward", "PD_feedforward"):
        t = trace[trace["scheme"] == key]
        simulated = t["status"] != "outside the margin"
        rows.append({"scheme": label(key), "$K_p$ (N/m)": by.loc[key, "proportional_gain"],
                     "$K_d$ (N s/m)": by.loc[key, "derivative_gain"],
                     "spectral radius $\\rho$": by.loc[key, "spectral_radius"],
                     "$M_s$": by.loc[key, "sensitivity_peak"],
                     "evaluations (simulated)": f"{len(t)} ({int(simulated.sum())})",
                     "mean RMS error (µm)": t["mean_rms"].min() * UM})
    return pd.DataFrame(rows)


def smc_variables(variables) -> pd.DataFrame:
    """The four SMC variables (and the speed range) with how each was obtained."""
    lo, hi = variables.speed_range
    rows = [("$v_1$", f"{round_sig(variables.presliding_velocity * MM, 3):g}", "mm/s",
             "the $v_1$ law at each design reference's equivalent sinusoid, the largest"),
            ("sliding speeds", f"{round_sig(lo * MM, 3):g} to {round_sig(hi * MM, 3):g}", "mm/s",
             "$v_1$ to the largest reference speed"),
            ("$F_s$", f"{round_sig(variables.static_friction, 4):g}", "N",
             "centre of the steady-sliding envelope over those speeds"),
            ("$f_p$", f"{round_sig(variables.sliding_uncertainty, 4):g}", "N",
             f"half-width of that envelope (mean ± {variables.fluctuation_sigmas:g} std)"),
            ("$f_s$", f"{round_sig(variables.presliding_uncertainty, 4):g}", "N",
             "quasi-static break-away capacity plus the viscous force at $v_1$")]
    return pd.DataFrame(rows, columns=["variable", "value", "unit", "obtained from"])


def _precision_cell(precision) -> str:
    value, step = precision.rounded * UM, precision.step_uncertainty * UM
    return interval_text(value, value - step, value + step)


def table2_errors(table: pd.DataFrame, precision=None, sig: int = 3) -> pd.DataFrame:
    """The paper's Table 2, errors in µm: ours (mean [95 % interval] over the seeds) beside the paper's.

    ``precision`` (:class:`.table2.StepPrecision`) replaces its entry by the
    value to the precision the plant step supports (``value [value - step change, value + step change]``).
    """
    rows = []
    for _, r in table.iterrows():
        row = {"scheme": label(r["scheme"])}
        for measure, name in (("rms", "RMS"), ("max", "maximum")):
            ours = interval_text(r[measure], r[f"{measure}_low"], r[f"{measure}_high"], UM)
            if precision is not None and (precision.scheme, precision.measure) == (r["scheme"], measure):
                ours = _precision_cell(precision)
            row[f"{name}, ours (µm)"] = ours
            row[f"{name}, paper (µm)"] = r[f"paper_{measure}"] * UM
        rows.append(row)
    return pd.DataFrame(rows)


def table2_ratios(table: pd.DataFrame, sig: int = 3) -> pd.DataFrame:
    """The errors of each scheme over the SMC's: ours (paired per-seed ratios, mean [95 % interval]) and the paper's."""
    rows = []
    for _, r in table.iterrows():
        if r["scheme"] == "SMC":
            continue
        row = {"scheme": label(r["scheme"])}
        for measure, name in (("rms", "RMS"), ("max", "max.")):
            row[f"{name}, ours"] = interval_text(r[f"ratio_{measure}"], r[f"ratio_{measure}_low"],
                                                 r[f"ratio_{measure}_high"])
            row[f"{name}, paper"] = r[f"paper_ratio_{measure}"]
        rows.append(row)
    return pd.DataFrame(rows)


def step_size(check: pd.DataFrame, base: int) -> pd.DataFrame:
    """:func:`.table2.step_size_check` in % of the coarser value, one row per scheme, measure and halving."""
    rows = []
    for _, r in check.iterrows():
        halving = int(round(np.log2(r["fine"] / base)))
        rows.append({"scheme": label(r["scheme"]), "measure": "RMS" if r["measure"] == "rms" else "maximum",
                     "halving of $h$": _HALVING.get(halving, str(halving)),
                     "change of the mean (%)": 100 * r["mean_change"],
                     "per-reference change (%)": interval_text(r["seed_change"], r["seed_change_low"],
                                                          r["seed_change_high"], 100),
                     "largest per-reference change (%)": 100 * r["largest_seed_change"]})
    return pd.DataFrame(rows)


def control(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`.table2.control_table` with display units."""
    return pd.DataFrame({"scheme": [label(k) for k in table["scheme"]], "RMS force (N)": table["control_rms"],
                         "total variation of the force (N/s)": table["control_tv"]})


def smc_band(band: pd.DataFrame) -> pd.DataFrame:
    """``smc_band.csv`` with display names."""
    regime = {"presliding": "presliding, $|v| < v_1$", "sliding": "sliding, $|v| \\geq v_1$"}
    return pd.DataFrame({"regime": [regime[r] for r in band["regime"]],
                         "share of the samples (%)": 100 * band["share of time"],
                         "outside the band (%)": 100 * band["outside the band"],
                         "largest excess (N)": band["largest excess"]})


def offsets(largest: pd.DataFrame) -> pd.DataFrame:
    """:func:`.checks.largest_settling_offset` in µm."""
    return pd.DataFrame({"scheme": [label(k) for k in largest["scheme"]],
                         "largest offset that settled (µm)": largest["largest_settled"] * UM,
                         "smallest offset that diverged (µm)": largest["smallest_diverged"] * UM})


def feedforward(check) -> pd.DataFrame:
    """:class:`.checks.FeedforwardCheck` in µm."""
    t = check.table()
    return pd.DataFrame({"friction estimate": t["friction estimate"], "RMS error (µm)": t["rms"] * UM,
                         "maximum error (µm)": t["max"] * UM, "RMS / with the identified GMS": t["rms_ratio"]})
