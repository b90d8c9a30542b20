"""What chapter 8 shows: its tables in display units (the numbers its prose quotes are :mod:`.numbers`).

The held-out numbers come from the stored products of the step ``adaptive_smc``
(:class:`~.held_out.HeldOutResults`); the setup, the step-change check and the
window table are cheap computations on references (:mod:`.setup`).
"""
from __future__ import annotations

import pandas as pd

from frictionlib.units import MM, UM, UM_LABEL
from frictionlib.book.display import interval_cell
from frictionlib.book.ch08_adaptive_smc.held_out import BASELINE
from frictionlib.book.ch08_adaptive_smc.settings import CONTROLLERS

__all__ = ["RMS_COLUMNS", "SHORT", "tracking_table", "window_table", "rms_table", "overall_table"]

#: the columns of the per-family error table (clean)
RMS_COLUMNS = ("fixed SMC", "adaptive SMC", "fixed SMC, consistent", "adaptive SMC, consistent", "P+FF")
#: short display names of the controllers
SHORT = {"fixed SMC": "fixed", "adaptive SMC": "adaptive", "fixed SMC, consistent": "fixed, consistent",
         "adaptive SMC, consistent": "adaptive, consistent", "fixed SMC, calibrated": "fixed, calibrated",
         "adaptive SMC, calibrated": "adaptive, calibrated", "P+FF": "P+FF", "whole-record SMC": "whole-record"}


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
            row[f"$W$ = {r['window_s']:g} s"] = interval_cell(r["median"], r["q10"], r["q90"])
        out.append(row)
    df = pd.DataFrame(out)
    return df.astype({c: object for c in df.columns if c == "family" or c.startswith("$W$")})


def rms_table(held, families, condition: str = "clean") -> pd.DataFrame:
    """Mean RMS error [95 % interval] per family, one column per controller of :data:`RMS_COLUMNS`."""
    f = held.families[held.families["condition"] == condition].set_index(["family", "controller"])
    rows = []
    for fam in families:
        row = {"family": fam, "runs": int(f.loc[(fam, BASELINE), "runs"])}
        for c in RMS_COLUMNS:
            r = f.loc[(fam, c)]
            values = (UM * r[f"rms_error_m{e}"] for e in ("", "_low", "_high"))
            row[f"{SHORT[c]} ({UM_LABEL})"] = interval_cell(*values, sig=3)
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
                row[f"{condition}: {'RMS' if measure == 'rms' else 'max'}"] = "" if x.empty else interval_cell(
                    *x.iloc[0][[f"{measure}_ratio", f"{measure}_low", f"{measure}_high"]].tolist())
        rows.append(row)
    return pd.DataFrame(rows).astype(object)

