"""What the scorecard page shows, from :func:`frictionlib.book.scorecard.build`'s table.

- :func:`bottom_line`: three sentences (MyST) for the first screen: what reproduces, what does not
  and why, and where the paper's comparative conclusions stand across plants, readings and setups;
- :func:`counts_table`: the verdict counts split by kind of claim (picture checks, qualitative
  claims, the paper's ratios, absolute errors);
- :func:`verdict_table`: one row per claim: claim, the paper's number, ours with its interval,
  the verdict as a coloured badge with its word, the reason and the link to the evidence;
- :func:`beyond_table`: each claim's verdict labelled with its plant and reading, beside the
  verdicts under the other readings of the paper, on the plant with real measured friction and the
  share of plausible setups where it reproduces.

Every verdict word comes from the table (:mod:`frictionlib.verdicts`' words); every interval is
written by :func:`frictionlib.book.display.interval_text`.
"""
from __future__ import annotations

import math

import pandas as pd

from frictionlib import verdicts
from frictionlib.book.display import EMPTY_CELL, interval_text, round_sig

__all__ = ["AGREEMENT_FLAG", "BADGES", "KIND_LABELS", "PLANT_LABELS", "badge", "number_text", "ours_text", "counts_table", "better_controllers",
           "verdict_table", "beyond_table", "bottom_line"]

#: the sphinx-design badge role of each verdict word (green, red, amber)
BADGES = {verdicts.REPRODUCES: "bdg-success", verdicts.DOES_NOT: "bdg-danger", verdicts.UNDECIDED: "bdg-warning"}
#: what the counts call each kind of claim
KIND_LABELS = {"picture": "picture checks (a feature of a figure, yes or no)",
               "qualitative": "qualitative claims (an ordering or a threshold read from the text)",
               "ratio": "the paper's ratios and exponents (within the tolerance)",
               "absolute": "absolute errors in mm (on a plant the paper does not state)"}
#: the plants a verdict can be on
PLANT_LABELS = {"book": "the book's plant (asperity friction)", "real": "real measured friction (chapter 9)"}


def badge(word: str) -> str:
    """The verdict word as a coloured badge (MyST markup); empty for a claim not evaluated yet."""
    if not word:
        return EMPTY_CELL
    if word not in BADGES:
        raise ValueError(f"word must be one of {tuple(BADGES)}, got {word!r}")
    return f"{{{BADGES[word]}}}`{word}`"


def number_text(x: float, sig: int = 3) -> str:
    """A number without an interval at ``sig`` significant figures ('' for NaN)."""
    if not math.isfinite(x):
        return ""
    return f"{round_sig(x, sig):.{sig}g}"


def _with_unit(text: str, unit: str) -> str:
    return f"{text}\u00a0{unit}" if text and unit else text


def ours_text(rule: str, value: float, low: float, high: float, unit: str) -> str:
    """Our quantity as the reader reads it: a check as yes/no, a number with its interval and unit."""
    if not math.isfinite(value):
        return ""
    if rule == "check":
        return "yes" if value == 1.0 else "no"
    if math.isfinite(low) and math.isfinite(high):
        return interval_text(value, min(low, value), max(high, value), unit=unit or None)
    return _with_unit(number_text(value), unit)


def _paper_text(row) -> str:
    if not math.isfinite(row["paper"]):
        return ""
    return _with_unit(number_text(row["paper"], 4), row["unit"])


def _claim_text(row) -> str:
    return f"{row['artefact']}: {row['claim']}"


def counts_table(table: pd.DataFrame) -> pd.DataFrame:
    """The verdict counts per kind of claim, with a total row; the index is the kind's label."""
    rows = {}
    for kind, label in KIND_LABELS.items():
        part = table[table["kind"] == kind]
        if len(part):
            rows[label] = {w.capitalize(): int((part["verdict"] == w).sum()) for w in verdicts.VERDICTS}
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.loc["all claims"] = out.sum()
    out.index.name = "Kind of claim"
    return out


def verdict_table(table: pd.DataFrame) -> pd.DataFrame:
    """One row per claim (markup columns: ``Verdict`` and ``Why``, for ``display.table(markup=...)``)."""
    why = []
    for _, r in table.iterrows():
        text = r["mechanism"] or ""
        if r["rule"] in (verdicts.ABOVE, verdicts.BELOW):
            text = f"Read as: {r['reads']}. {text}".strip()
        why.append(f"{_escape(text)} ({{ref}}`evidence <{r['section']}>`)")
    return pd.DataFrame({
        "Claim": [_claim_text(r) for _, r in table.iterrows()],
        "Paper": [_paper_text(r) for _, r in table.iterrows()],
        "Ours [95 % interval]": [ours_text(r["rule"], r["ours"], r["low"], r["high"], r["unit"])
                                 for _, r in table.iterrows()],
        "Verdict": [badge(v) for v in table["verdict"]],
        "Why": why,
    }).replace("", EMPTY_CELL)


def _escape(text: str) -> str:
    """Plain text kept literal inside a markup cell (only the characters MyST would act on)."""
    for ch in ("*", "_", "`", "|"):
        text = text.replace(ch, "\\" + ch)
    return text.replace("\\_", "_") if "$" in text else text


#: a study share whose claim the study's validation confirms in fewer setups than this is flagged
AGREEMENT_FLAG = 0.9


def _share_text(r) -> str:
    s = r.get("share", math.nan)
    if not math.isfinite(s):
        return ""
    text = interval_text(100 * s, 100 * min(r["share_low"], s), 100 * max(r["share_high"], s), unit="%")
    u = r.get("undecided", math.nan)
    if math.isfinite(u):
        text += f"; undecided in {number_text(100 * u, 2)}\u00a0%"
    a = r.get("agreement", math.nan)
    if a is not None and math.isfinite(a) and a < AGREEMENT_FLAG:
        text += f" (validation agrees in only {number_text(100 * a, 2)}\u00a0%)"
    return text


def beyond_table(table: pd.DataFrame, reading_labels: dict | None = None) -> pd.DataFrame:
    """Each claim's verdict on the book's plant and reading, across the readings, on real friction, in the study.

    Only the claims that have at least one of these columns; markup columns ``Here`` and ``Real friction``.
    """
    has = table["readings"].map(bool) | table["real"].notna() | table["share"].notna()
    rows = table[has]
    out = pd.DataFrame({
        "Claim": [_claim_text(r) for _, r in rows.iterrows()],
        "Here (book's plant and reading)": [badge(v) for v in rows["verdict"]],
        "Across the readings of the paper": [r["across"] or "" for _, r in rows.iterrows()],
        "Real friction": [badge(r["real_verdict"]) if r["real_verdict"] else "" for _, r in rows.iterrows()],
        "Plausible setups where it reproduces": [_share_text(r) for _, r in rows.iterrows()],
    })
    return out.replace("", EMPTY_CELL)


def _join(words: list[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def bottom_line(table: pd.DataFrame) -> list[str]:
    """Three sentences for the first screen (MyST; they cite no section by number)."""
    picture = table[table["kind"] == "picture"]
    kinds_ok = [f"{int((table[table['kind'] == k]['verdict'] == verdicts.REPRODUCES).sum())} of "
                f"{int((table['kind'] == k).sum())} {name}"
                for k, name in (("picture", "picture checks"), ("qualitative", "qualitative claims"),
                                ("ratio", "ratios and exponents"), ("absolute", "absolute errors"))
                if (table["kind"] == k).any()]
    first = (f"**Reproduces:** {_join(kinds_ok)}"
             + (" — every figure's feature" if (picture["verdict"] == verdicts.REPRODUCES).all() else "")
             + " reproduces on the book's plant.")
    conclusions = table[table["conclusion"]]
    parts = []
    for _, r in conclusions.iterrows():
        where = [f"real friction: {r['real_verdict']}"] if r["real_verdict"] else []
        if r["across"]:
            where.append(f"readings: {r['across']}")
        if math.isfinite(r.get("share", math.nan)):
            where.append(f"plausible setups: {number_text(100 * r['share'], 2)}\u00a0%")
        ours = ours_text(r["rule"], r["ours"], r["low"], r["high"], r["unit"])
        parts.append(f"*{r['short']}* ({r['verdict']}: paper {_paper_text(r)}, ours {ours}"
                     + (f"; {'; '.join(where)})" if where else ")"))
    failed = conclusions[conclusions["verdict"] != verdicts.REPRODUCES]
    second = ("**The paper's comparative conclusions:** " + "; ".join(parts) + ".")
    absolute = table[table["kind"] == "absolute"]
    n_abs_fail = int((absolute["verdict"] != verdicts.REPRODUCES).sum())
    reasons = [f"{r['short']}: {r['mechanism']}" for _, r in failed.iterrows() if r["mechanism"]]
    third = "**Why:** " + "; ".join(reasons) + ("." if reasons else "")
    if len(absolute):
        third += (f" Absolute errors: {n_abs_fail} of {len(absolute)} differ from the paper's, which states "
                  "neither its plant nor its gains; only its ratios and orderings compare.")
    return [first, second, third]


def better_controllers(tables: dict, schemes=("PD", "PD_feedforward", "SMC")) -> pd.DataFrame:
    """A well-tuned conventional loop beside the SMC, on each plant: RMS error [µm] and its ratio to the SMC's.

    ``tables``: ``{plant label: Table 2 DataFrame}`` as the pipeline stores them (``table2.csv``,
    ``real_table2.csv``: SI columns ``scheme, rms, rms_low, rms_high, ratio_rms, ratio_rms_low,
    ratio_rms_high``); ``schemes``: keys of :mod:`frictionlib.book.schemes` (shown by their labels).
    A scheme a table lacks is an error naming it.
    """
    from frictionlib.book.schemes import label
    from frictionlib.units import UM, UM_LABEL

    rows = []
    for plant, t in tables.items():
        by = t.set_index("scheme")
        for scheme in schemes:
            if scheme not in by.index:
                raise KeyError(f"the Table 2 of {plant} has no scheme {scheme!r}")
            r = by.loc[scheme]
            rows.append({"Plant": plant, "Scheme": label(scheme),
                         f"RMS error [{UM_LABEL}]": interval_text(r["rms"] * UM, r["rms_low"] * UM, r["rms_high"] * UM),
                         "Over the SMC's": ("1 (reference)" if scheme == schemes[-1] else
                                            interval_text(r["ratio_rms"], r["ratio_rms_low"], r["ratio_rms_high"]))})
    return pd.DataFrame(rows)
