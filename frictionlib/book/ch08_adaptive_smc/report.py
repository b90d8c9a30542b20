"""What chapter 8 shows: its tables in display units and the numbers its prose quotes.

The held-out numbers come from the stored products of the step ``adaptive_smc``
(:class:`~.held_out.HeldOutResults`); the setup, the step-change check and the
window table are cheap computations on references (:mod:`.setup`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.units import MM, UM, UM_LABEL
from frictionlib.book.ch08_adaptive_smc.held_out import BASELINE
from frictionlib.book.ch08_adaptive_smc.settings import CONTROLLERS

__all__ = ["RMS_COLUMNS", "SHORT", "tracking_table", "window_table", "rms_table", "overall_table", "numbers"]

#: the columns of the per-family error table (clean)
RMS_COLUMNS = ("fixed SMC", "adaptive SMC", "fixed SMC, consistent", "adaptive SMC, consistent", "P+FF")
#: short display names of the controllers
SHORT = {"fixed SMC": "fixed", "adaptive SMC": "adaptive", "fixed SMC, consistent": "fixed, consistent",
         "adaptive SMC, consistent": "adaptive, consistent", "fixed SMC, calibrated": "fixed, calibrated",
         "adaptive SMC, calibrated": "adaptive, calibrated", "P+FF": "P+FF", "whole-record SMC": "whole-record"}


def _pm(mean: float, low: float, high: float, scale: float) -> str:
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"{mean * scale:.3g}"
    return f"{mean * scale:.3g} ± {0.5 * (high - low) * scale:.2g}"


def _ratio(r: float, low: float, high: float) -> str:
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"{r:.2f}"
    return f"{r:.2f} ({low:.2f}–{high:.2f})"


def tracking_table(tracking) -> pd.DataFrame:
    return tracking.table()


def window_table(window: pd.DataFrame) -> pd.DataFrame:
    """Per family: the whole-record band, the fixed band over it, and per window the median of the adapted band
    over the whole-record one with its 10-90 % range."""
    out = []
    for fam, g in window.groupby("family", sort=False):
        row = {"family": fam, "whole-record $v_1$ (mm/s)": g["whole_record_v1_m_per_s"].iloc[0] * MM,
               "fixed / whole-record": g["fixed_over_whole"].iloc[0]}
        for _, r in g.iterrows():
            row[f"$W$ = {r['window_s']:g} s"] = f"{r['median']:.2f} ({r['q10']:.2f}–{r['q90']:.2f})"
        out.append(row)
    df = pd.DataFrame(out)
    return df.astype({c: object for c in df.columns if c == "family" or c.startswith("$W$")})


def rms_table(held, families, condition: str = "clean") -> pd.DataFrame:
    """Mean RMS error (± half the 95 % interval) per family, one column per controller of :data:`RMS_COLUMNS`."""
    f = held.families[held.families["condition"] == condition].set_index(["family", "controller"])
    rows = []
    for fam in families:
        row = {"family": fam, "runs": int(f.loc[(fam, BASELINE), "runs"])}
        for c in RMS_COLUMNS:
            r = f.loc[(fam, c)]
            row[f"{SHORT[c]} ({UM_LABEL})"] = _pm(r["rms_error_m"], r["rms_error_m_low"], r["rms_error_m_high"], UM)
        rows.append(row)
    df = pd.DataFrame(rows)
    return df.astype({c: object for c in df.columns if c != "runs"})


def overall_table(held) -> pd.DataFrame:
    """Over every run of a condition: each controller's RMS and maximum error over the fixed SMC's
    (paired geometric mean, 95 % interval in brackets)."""
    r = held.ratios[(held.ratios["family"] == "all") & (held.ratios["versus"] == BASELINE)]
    rows = []
    for c in CONTROLLERS:
        if c == BASELINE or c not in set(r["controller"]):
            continue
        row = {"controller": SHORT[c]}
        for condition in ("clean", "disturbed"):
            x = r[(r["controller"] == c) & (r["condition"] == condition)]
            for measure in ("rms", "max"):
                row[f"{condition}: {'RMS' if measure == 'rms' else 'max'}"] = "" if x.empty else _ratio(
                    *x.iloc[0][[f"{measure}_ratio", f"{measure}_low", f"{measure}_high"]].tolist())
        rows.append(row)
    return pd.DataFrame(rows).astype(object)


def numbers(held, settings, setup, tracking, window: pd.DataFrame, noise, reference) -> dict:
    """Every number chapter 8's prose quotes: glue name -> (value in the unit the prose states, significant figures),
    and the family names the prose pastes (strings; ``reference`` is the paper's, whose type one family repeats)."""
    fam = [f.name for f in settings.families]
    kinds = {f.name: f for f in settings.families}
    rnd = [f for f in settings.families if f.random]
    design = next(f.name for f in rnd if np.isclose(f.parameters["cutoff_frequency"], reference.cutoff_frequency)
                  and np.isclose(f.parameters["rms_amplitude"], reference.rms_amplitude))
    small = min(rnd, key=lambda f: f.parameters["rms_amplitude"]).name
    large = max(rnd, key=lambda f: f.parameters["rms_amplitude"]).name
    slow = min(rnd, key=lambda f: f.parameters["cutoff_frequency"]).name
    fast = max(rnd, key=lambda f: f.parameters["cutoff_frequency"]).name
    sine = next(f.name for f in settings.families if f.kind == "sinusoid")
    p2p = next(f.name for f in settings.families if f.kind == "point_to_point")
    fr = held.families.set_index(["condition", "family", "controller"])

    def ratio(c, family="all", versus=BASELINE, condition="clean", measure="rms"):
        return held.ratio(c, versus, family, condition, measure)

    def val(family, c, column, condition="clean"):
        return float(fr.loc[(condition, family, c), column])

    out, text = {}, {"fam_design": design, "fam_small": small, "fam_large": large, "fam_slow": slow,
                     "fam_fast": fast, "fam_sine": sine, "fam_p2p": p2p}

    def put_ratio(name, *args, **kw):
        out[name], out[name + "_low"], out[name + "_high"] = ratio(*args, **kw)

    step = settings.step_change
    rms_rec, rev_rec = tracking.records["rms"], tracking.records["reversal"]
    before = (rms_rec.t >= tracking.window) & (rms_rec.t < step.step_time)
    out.update({
        "window_s": settings.window, "rest_um": settings.rest_amplitude * UM,
        "fixed_v1": setup.fixed_v1 * MM, "stored_v1": setup.stored_v1 * MM,
        "fp_steady": setup.fixed.sliding_uncertainty, "fp_consistent": setup.consistent.sliding_uncertainty,
        "calibration": setup.inputs.calibration, "switching_step": setup.switching_velocity_step * MM,
        "step_a1_mm": step.amplitudes[0] * MM, "step_f1": step.frequencies[0], "step_a2_mm": step.amplitudes[1] * MM,
        "step_f2": step.frequencies[1], "step_time": step.step_time, "step_tol_pct": 100 * step.tolerance,
        "settle_rms": tracking.settling["rms"], "settle_reversal": tracking.settling["reversal"],
        "wander_rms_pct": 100 * np.max(np.abs(rms_rec.presliding_velocity[0][before] / tracking.targets[0] - 1)),
        "wander_reversal_pct": 100 * np.max(np.abs(rev_rec.presliding_velocity[0][before] / tracking.targets[0] - 1)),
        "periods_in_window": settings.window * step.frequencies[0],
        "duration": settings.duration, "evaluation_start": settings.evaluation_start,
        "runs_per_family": settings.runs_per_family, "disturbance_pct": 100 * noise.disturbance_fraction,
        "design_rms_mm": kinds[design].parameters["rms_amplitude"] * MM,
        "small_rms_mm": kinds[small].parameters["rms_amplitude"] * MM,
        "large_rms_mm": kinds[large].parameters["rms_amplitude"] * MM,
        "slow_cutoff": kinds[slow].parameters["cutoff_frequency"],
        "fast_cutoff": kinds[fast].parameters["cutoff_frequency"],
        "n_families": len(fam), "n_clean_runs": int((held.runs["condition"] == "clean").sum() / len(CONTROLLERS)),
    })
    w = window.set_index(["family", "window_s"])
    longest = max(settings.window_study)
    sine_f = kinds[sine].parameters["frequency"]
    out.update({"sine_window_periods": settings.window * sine_f,
                "sine_q10": w.loc[(sine, settings.window), "q10"], "sine_q90": w.loc[(sine, settings.window), "q90"],
                "sine_long_q10": w.loc[(sine, longest), "q10"], "sine_long_q90": w.loc[(sine, longest), "q90"],
                "longest_window": longest,
                "fixed_over_whole_min": window["fixed_over_whole"].min(),
                "fixed_over_whole_max": window["fixed_over_whole"].max()})
    # the paper's design
    for key, family in (("large", large), ("fast", fast), ("design", design), ("small", small), ("slow", slow),
                        ("sine", sine), ("p2p", p2p)):
        put_ratio(f"ad_{key}", "adaptive SMC", family, "fixed SMC")
        out[f"ad_{key}_max"] = ratio("adaptive SMC", family, "fixed SMC", measure="max")[0]
        put_ratio(f"con_{key}", "adaptive SMC, consistent", family, "fixed SMC, consistent")
        out[f"con_{key}_dist"] = ratio("adaptive SMC, consistent", family, "fixed SMC, consistent", "disturbed")[0]
        out[f"v1_adaptive_{key}"] = val(family, "adaptive SMC", "v1_mean_m_per_s") * MM
        out[f"viol_fixed_{key}_pct"] = 100 * val(family, "fixed SMC", "band_violation_fraction")
        out[f"viol_adaptive_{key}_pct"] = 100 * val(family, "adaptive SMC", "band_violation_fraction")
        out[f"ff_{key}"] = ratio("P+FF", family)[0]
    put_ratio("ad_all", "adaptive SMC", "all", "fixed SMC")
    put_ratio("ad_all_dist", "adaptive SMC", "all", "fixed SMC", "disturbed")
    put_ratio("con_all", "adaptive SMC, consistent", "all", "fixed SMC, consistent")
    put_ratio("con_all_dist", "adaptive SMC, consistent", "all", "fixed SMC, consistent", "disturbed")
    put_ratio("cons_fixed_all", "fixed SMC, consistent")
    put_ratio("cons_adaptive_all", "adaptive SMC, consistent")
    put_ratio("cal_fixed_all", "fixed SMC, calibrated")
    put_ratio("cal_adaptive_all", "adaptive SMC, calibrated")
    put_ratio("cal_design", "adaptive SMC, calibrated", design, "fixed SMC, calibrated")
    for key, family in (("large", large), ("fast", fast)):
        out[f"cal_{key}"] = ratio("adaptive SMC, calibrated", family, "fixed SMC, calibrated")[0]
        out[f"cal_{key}_max"] = ratio("adaptive SMC, calibrated", family, "fixed SMC, calibrated", measure="max")[0]
        out[f"cal_{key}_tv"] = ratio("adaptive SMC, calibrated", family, "fixed SMC, calibrated", measure="tv")[0]
    cal = [ratio("fixed SMC, calibrated", f)[0] for f in fam]
    cons = [ratio("fixed SMC, consistent", f)[0] for f in fam]
    out.update({"cal_families_better": int(np.sum(np.array(cal) < 1)),
                "cons_families_better": int(np.sum(np.array(cons) < 1)),
                "cons_tv_factor": ratio("fixed SMC, consistent", measure="tv")[0],
                "sine_adaptive_um": val(sine, "adaptive SMC", "rms_error_m") * UM,
                "sine_whole_um": val(sine, "whole-record SMC", "rms_error_m") * UM,
                "sine_fixed_um": val(sine, "fixed SMC", "rms_error_m") * UM,
                "sine_ff_um": val(sine, "P+FF", "rms_error_m") * UM,
                "whole_all": ratio("whole-record SMC")[0]})
    ffr = [ratio("P+FF", f.name)[0] for f in rnd]
    out.update({"ff_random_min": min(ffr), "ff_random_max": max(ffr)})
    numbers_ = {k: (float(v), 2 if k.endswith("_pct") else 3) for k, v in out.items() if np.isfinite(v)}
    numbers_.update({k: (v, None) for k, v in text.items()})
    return numbers_
