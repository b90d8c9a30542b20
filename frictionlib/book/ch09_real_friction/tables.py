"""The tables chapter 9 shows, built from the stored results: display units (mN m, µm, mm/s), typeset headers,
intervals written beside their value. Each takes the result table as read from the store."""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.book.display import interval_text
from frictionlib.book.schemes import label
from frictionlib.units import UM

__all__ = ["MILLI", "with_interval", "limits_display", "asymmetry_display", "band_display", "phenomena_display",
           "validation_display", "elements_display", "GMS_ROWS", "gms_display", "SMC_ROWS", "UNIT_LABELS",
           "smc_variable_display", "drive_band_display", "start_stop_display", "COMPARISON_CLAIMS",
           "TABLE3_CLAIMS", "LAYER_CLAIMS", "verdict_display", "verdict_changes", "table2_comparison",
           "table3_display", "layer_display"]

#: N m -> mN m
MILLI = 1e3


def with_interval(value: float, low: float, high: float, sig: int = 3) -> str:
    """``value [low, high]`` at ``sig`` significant figures; the value alone when there is no interval."""
    fmt = lambda x: f"{x:.{sig}g}"  # noqa: E731
    if not (np.isfinite(low) and np.isfinite(high)):
        return fmt(value)
    return f"{fmt(value)} [{fmt(low)}, {fmt(high)}]"


def _text(df: pd.DataFrame) -> pd.DataFrame:
    return df.astype({c: object for c in df.columns if df[c].dtype == object})


def asymmetry_display(asym: pd.DataFrame) -> pd.DataFrame:
    """:func:`~frictionlib.book.ch09_real_friction.asymmetry_table` in mN m: levels, difference, payload."""
    return _text(pd.DataFrame({
        "drive": asym["kind"],
        "$F_c^+$": asym["Fc+"] * MILLI,
        "$F_c^-$": asym["Fc-"] * MILLI,
        "$F_c^+ - F_c^-$": [with_interval(v * MILLI, lo * MILLI, hi * MILLI)
                            for v, lo, hi in zip(asym["dFc"], asym["dFc low"], asym["dFc high"])],
        "payload, $2mgp/2\\pi$": asym["payload torque"] * MILLI}))


def band_display(asym: pd.DataFrame) -> pd.DataFrame:
    """The sliding bands of :func:`~frictionlib.book.ch09_real_friction.asymmetry_table` in mN m."""
    return _text(pd.DataFrame({
        "drive": asym["kind"],
        "$F_s$": asym["F_s"] * MILLI,
        "$f_p$, one odd estimate": asym["f_p symmetric"] * MILLI,
        "$f_p$, per direction": asym["f_p per direction"] * MILLI,
        "ratio": asym["band ratio"]}))


def phenomena_display(phenomena: pd.DataFrame) -> pd.DataFrame:
    """The phenomena table with the evidence and its unit in one column."""
    return _text(pd.DataFrame({
        "phenomenon": phenomena["phenomenon"],
        "evidence": [e if u == "-" else f"{e} ({u})" for e, u in zip(phenomena["evidence"], phenomena["unit"])],
        "plant": phenomena["asperity plant"],
        "tribometer": phenomena["tribometer"],
        "plant shows it": phenomena["asperity plant shows it"],
        "tribometer shows it": phenomena["tribometer shows it"]}))


def validation_display(validation: pd.DataFrame) -> pd.DataFrame:
    """Normalised RMS error per fit: on the first half, on the second half (all samples), and in the
    transitions and sliding of the half the fit did not see."""
    rows = []
    v = validation.set_index(["model", "fitted on", "validated on", "samples"])["nrmse"]
    for kind in ("GMS", "LuGre"):
        for fitted, other in (("first half", "second half"), ("second half", "first half")):
            rows.append({"model": kind, "fitted on": fitted,
                         "first half": v[(kind, fitted, "first half", "all")],
                         "second half": v[(kind, fitted, "second half", "all")],
                         "other half, transitions": v[(kind, fitted, other, "transition")],
                         "other half, sliding": v[(kind, fitted, other, "sliding")]})
    return _text(pd.DataFrame(rows))


def elements_display(elements: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame({"elements": elements["elements"], "carrying force": elements["carrying force"],
                         "first half (fitted)": elements["nrmse first half"],
                         "second half (held out)": elements["nrmse second half"]})


#: the GMS parameters shown, with their symbol and unit
GMS_ROWS = (("k_1", "$k_1$", "kN/m", 1e-3), ("k_2", "$k_2$", "kN/m", 1e-3), ("alpha_1", "$\\alpha_1$", "–", 1.0),
            ("alpha_2", "$\\alpha_2$", "–", 1.0), ("stiffness", "$k_1 + k_2$", "kN/m", 1e-3),
            ("Fc", "$F_c = F_{\\mathrm{st}}$", "N", 1.0), ("offset", "offset", "N", 1.0), ("C", "$C$", "N/s", 1.0),
            ("sigma2", "$\\sigma_2$", "N s/m", 1.0))


def gms_display(params: pd.DataFrame) -> pd.DataFrame:
    """The two-element GMS of each half: the first half's value with its interval, the second half's value."""
    p = params[params["model"] == "GMS"].set_index(["fitted on", "parameter"])
    rows = []
    for name, symbol, unit, scale in GMS_ROWS:
        a, b = p.loc[("first half", name)], p.loc[("second half", name)]
        rows.append({"parameter": symbol, "unit": unit,
                     "first half [interval]": with_interval(a["value"] * scale, a["low"] * scale,
                                                                 a["high"] * scale),
                     "second half": f"{b['value'] * scale:.3g}"})
    return _text(pd.DataFrame(rows))


#: the tribometer's SMC variables: (variable, symbol, unit label, scale)
SMC_ROWS = (("F_s", "$F_s$", "N", 1.0), ("f_p", "$f_p$", "N", 1.0), ("f_s", "$f_s$", "N", 1.0),
            ("d", "$d$", "µm", UM), ("kappa", "$\\gamma$", "m^0.5", 1.0))
UNIT_LABELS = {"m^0.5": "m$^{1/2}$"}


def smc_variable_display(smc: pd.DataFrame, sets=("tribometer", "tribometer first half",
                                                   "tribometer second half")) -> pd.DataFrame:
    """Variables as rows, the record's parts as columns, ``value [low, high]``."""
    s = smc.set_index(["set", "variable"])
    rows = []
    for name, symbol, unit, scale in SMC_ROWS:
        row = {"variable": symbol, "unit": UNIT_LABELS.get(unit, unit)}
        for part in sets:
            r = s.loc[(part, name)]
            label = "whole record" if part == "tribometer" else part.replace("tribometer ", "")
            row[label] = with_interval(r["value"] * scale, r["low"] * scale, r["high"] * scale)
        rows.append(row)
    return _text(pd.DataFrame(rows))


def drive_band_display(smc: pd.DataFrame, drives, kinds: dict) -> pd.DataFrame:
    """Per drive: ``F_s`` and ``f_p`` for both directions together and per direction, mN m."""
    s = smc.set_index(["set", "variable"])["value"]
    rows = []
    for d in drives:
        rows.append({"drive": kinds[d], "$F_s$": s[(d, "F_s")] * MILLI, "$f_p$": s[(d, "f_p")] * MILLI,
                     "$F_s^+$": s[(d, "F_s (+)")] * MILLI, "$f_p^+$": s[(d, "f_p (+)")] * MILLI,
                     "$F_s^-$": s[(d, "F_s (-)")] * MILLI, "$f_p^-$": s[(d, "f_p (-)")] * MILLI})
    return _text(pd.DataFrame(rows))


def start_stop_display(attempts: pd.DataFrame, kinds: dict) -> pd.DataFrame:
    """Each start-stop run: drive (``kinds``: name -> what it is), speed, outcome, transition in samples, the
    identification's reason."""
    return _text(pd.DataFrame({
        "drive": attempts["drive"].map(kinds), "speed (rpm)": attempts["speed_rpm"], "outcome": attempts["outcome"],
        "transition (samples)": attempts["transition_samples"],
        "reason": attempts["reason"]}))


#: the claims of the scorecard the chapter restates on the real plant (ids of data/scorecard.json)
COMPARISON_CLAIMS = ("t2_p_rms", "t2_p_max", "t2_ff_rms", "t2_ff_max", "t2_smc_rms", "t2_smc_max", "t2_p_worst",
                     "t2_ff_equal", "t3_ff", "t3_smc", "smc_robust", "bl_rms", "bl_max", "bl_costs", "bl_costs_max")
#: the claims behind the noise and layer ratios of the real plant's tables (scorecard ids)
TABLE3_CLAIMS = {"P_feedforward": "t3_ff", "SMC": "t3_smc"}
LAYER_CLAIMS = {"rms": "bl_costs", "max": "bl_costs_max"}


def _number(x, sig: int = 3) -> str:
    return f"{x:.{sig}g}" if np.isfinite(x) else ""


def _claims(card: pd.DataFrame, ids) -> pd.DataFrame:
    """The scorecard rows ``ids`` (in that order); a missing id is an error naming it."""
    t = card.set_index("id")
    missing = [i for i in ids if i not in t.index]
    if missing:
        raise KeyError(f"the scorecard has no claim(s) {missing}")
    return t.loc[list(ids)]


def verdict_display(card: pd.DataFrame, claims=COMPARISON_CLAIMS) -> pd.DataFrame:
    """The scorecard's rows of ``claims``: the paper's number, the book's with its verdict, the real plant's with
    its verdict (from :func:`frictionlib.book.scorecard.build`; numbers in each claim's unit)."""
    t = _claims(card, claims)
    if t["real"].isna().any():
        raise ValueError(f"claim(s) {list(t.index[t['real'].isna()])} have no real-friction value: "
                         "the results lack scorecard_real.csv (pipeline step real_friction)")
    unit = lambda u: f" {u}" if u else ""  # noqa: E731
    return _text(pd.DataFrame({
        "the paper's claim": [f"{a}: {c}" for a, c in zip(t["artefact"], t["claim"])],
        "paper": [_number(p) + unit(u) if np.isfinite(p) else "" for p, u in zip(t["paper"], t["unit"])],
        "book's plant": [_number(v) for v in t["ours"].astype(float)],
        "verdict": list(t["verdict"].fillna("")),
        "real friction": [_number(v) for v in t["real"].astype(float)],
        "verdict there": list(t["real_verdict"].fillna(""))}))


def verdict_changes(card: pd.DataFrame, claims=COMPARISON_CLAIMS) -> pd.DataFrame:
    """The claims of ``claims`` whose verdict on the real plant differs from the book plant's: id, claim, both
    verdicts (empty when the two plants agree on every claim)."""
    t = _claims(card, claims)
    changed = t[t["verdict"].fillna("") != t["real_verdict"].fillna("")]
    return pd.DataFrame({"id": list(changed.index), "claim": list(changed["claim"]),
                         "book": list(changed["verdict"]), "real": list(changed["real_verdict"])})


def table2_comparison(real: pd.DataFrame, book: pd.DataFrame, measure: str) -> pd.DataFrame:
    """The paper's Table 2 for one ``measure`` (``"rms"`` or ``"max"``) on the real plant beside the book plant's
    and the paper's: per scheme the mean error (µm) and the ratio to the SMC, the real plant's with their
    intervals. ``real`` and ``book`` are two Table 2 summaries (``real_table2.csv``, ``table2.csv``), whose
    ``paper_*`` columns carry the paper's numbers (NaN for the schemes the paper does not have)."""
    if measure not in ("rms", "max"):
        raise ValueError(f"measure must be 'rms' or 'max', got {measure!r}")
    r, b = real.set_index("scheme"), book.set_index("scheme")
    missing = [k for k in r.index if k not in b.index]
    if missing:
        raise ValueError(f"the book's Table 2 lacks the scheme(s) {missing} of the real plant's")
    ratio = f"ratio_{measure}"
    return _text(pd.DataFrame({
        "scheme": [label(k) for k in r.index],
        "real friction (µm)": [with_interval(r.loc[k, measure] * UM, r.loc[k, f"{measure}_low"] * UM,
                                             r.loc[k, f"{measure}_high"] * UM) for k in r.index],
        "book's plant (µm)": [b.loc[k, measure] * UM for k in r.index],
        "paper (µm)": [r.loc[k, f"paper_{measure}"] * UM for k in r.index],
        "real / SMC": [with_interval(r.loc[k, ratio], r.loc[k, f"{ratio}_low"], r.loc[k, f"{ratio}_high"])
                       if k != "SMC" else "1" for k in r.index],
        "book / SMC": [b.loc[k, ratio] for k in r.index],
        "paper / SMC": [r.loc[k, f"paper_{ratio}"] for k in r.index]}))


def table3_display(table3: pd.DataFrame, card: pd.DataFrame) -> pd.DataFrame:
    """The real plant's Table 3 (RMS) in µm: noise-free, disturbed, their ratio with its interval, beside the
    book plant's and the paper's ratios (the scorecard's ``t3_ff``/``t3_smc``, from
    :func:`frictionlib.book.scorecard.build`)."""
    claims = _claims(card, TABLE3_CLAIMS.values())
    rows = []
    t = table3.set_index(["scheme", "measure"])
    for key, claim in TABLE3_CLAIMS.items():
        r = t.loc[(key, "rms")]
        rows.append({"scheme": label(key),
                     "noise-free (µm)": r["noise_free"] * UM,
                     "disturbed (µm)": with_interval(r["disturbed"] * UM, r["disturbed_low"] * UM,
                                                     r["disturbed_high"] * UM),
                     "real: disturbed / noise-free": with_interval(r["ratio"], r["ratio_low"], r["ratio_high"]),
                     "book's plant": claims.loc[claim, "ours"], "paper": claims.loc[claim, "paper"]})
    return _text(pd.DataFrame(rows))


def layer_display(layer: pd.DataFrame, card: pd.DataFrame) -> pd.DataFrame:
    """The SMC with the paper's layer on the real plant against the switching SMC (``real_boundary_layer.csv``):
    per measure the two errors (µm), the layer's with its interval, and the paired ratio with its interval,
    beside the book plant's and the paper's ratios (the scorecard's ``bl_costs``/``bl_costs_max``)."""
    claims = _claims(card, LAYER_CLAIMS.values())
    t = layer.set_index("measure")
    rows = []
    for measure, claim in LAYER_CLAIMS.items():
        r = t.loc[measure]
        rows.append({"error": "RMS" if measure == "rms" else "maximum",
                     "switching (µm)": r["switching"] * UM,
                     "layer (µm)": with_interval(r["layer"] * UM, r["layer_low"] * UM, r["layer_high"] * UM),
                     "real: layer / switching": with_interval(r["ratio"], r["ratio_low"], r["ratio_high"]),
                     "book's plant": claims.loc[claim, "ours"], "paper": claims.loc[claim, "paper"]})
    return _text(pd.DataFrame(rows))


def limits_display(limits: pd.DataFrame) -> pd.DataFrame:
    """The plant limits (``real_plant_limits.csv``): per variant the SMC's RMS error [µm], the two ratios with
    their intervals and verdicts, a mark where a verdict differs from the identified plant's."""
    out = {"limit": limits["limit"], "variant": limits["variant"], "SMC RMS (µm)": limits["SMC rms"] * UM}
    for name in ("P/SMC", "P+FF/SMC"):
        out[name] = [interval_text(v, lo, hi) for v, lo, hi in
                     zip(limits[name], limits[f"{name} low"], limits[f"{name} high"])]
        out[f"{name} verdict"] = [f"{v} (changed)" if c else v for v, c in
                                  zip(limits[f"{name} verdict"], limits[f"{name} verdict changed"])]
    return _text(pd.DataFrame(out))
