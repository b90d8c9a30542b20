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

__all__ = ["AGREEMENT_FLAG", "BADGES", "KIND_LABELS", "PLANT_LABELS", "badge", "number_text", "ours_text", "counts_table",
           "better_controllers", "better_controllers_sentence", "better_controllers_tables",
           "verdict_table", "beyond_table", "bottom_line", "BOTTOM_HEADINGS", "bottom_line_markdown", "totals_badges"]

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
    """The verdict counts per kind of claim as badges (markup column ``Verdicts``), with a total row."""
    plural = {verdicts.REPRODUCES: "reproduce", verdicts.DOES_NOT: "do not", verdicts.UNDECIDED: "undecided"}
    rows = []
    for kind, label in list(KIND_LABELS.items()) + [("all", "all claims")]:
        part = table if kind == "all" else table[table["kind"] == kind]
        if len(part):
            cells = [f"{{{BADGES[w]}}}`{int((part['verdict'] == w).sum())} {plural[w]}`" for w in verdicts.VERDICTS]
            rows.append({"Kind of claim": label, "Verdicts": " ".join(cells)})
    return pd.DataFrame(rows)


def verdict_table(table: pd.DataFrame) -> pd.DataFrame:
    """One row per claim (markup columns: ``Verdict (book's reading)`` and ``Why``, for ``display.table(markup=...)``)."""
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
        "Verdict (book's reading)": [badge(v) for v in table["verdict"]],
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


#: the three lines of the bottom line: key -> the heading the scorecard and the landing page put before it
BOTTOM_HEADINGS = {"reproduces": "Reproduces:", "conclusions": "Does not reproduce:", "why": "Why:"}


def bottom_line(table: pd.DataFrame) -> dict[str, str]:
    """The three lines of the first screen, as plain text (no markup, so that the landing page can glue them
    from the scorecard): ``{key of BOTTOM_HEADINGS: text}``."""
    def count(kind):
        part = table[table["kind"] == kind]
        return int((part["verdict"] == verdicts.REPRODUCES).sum()), len(part)

    names = {"picture": "picture checks", "qualitative": "qualitative claims",
             "ratio": "of the paper's ratios and exponents", "absolute": "absolute errors"}
    ok = []
    for kind in ("picture", "qualitative", "ratio"):
        k, n = count(kind)
        if n:
            ok.append(f"all {n} {names[kind]}" if k == n else f"{k} of {n} {names[kind]}")
    first = _join(ok) + ", on the book's plant under the book's reading."
    conclusions = table[table["conclusion"]]
    failed = conclusions[conclusions["verdict"] != verdicts.REPRODUCES]
    held = conclusions[conclusions["verdict"] == verdicts.REPRODUCES]

    def named(rows):
        return _join([f"\u201c{r['short']}\u201d (paper {_paper_text(r)}, ours "
                      f"{ours_text(r['rule'], r['ours'], r['low'], r['high'], r['unit'])})" for _, r in rows.iterrows()])

    parts = []
    if len(failed):
        parts.append(f"the paper's comparative conclusions {named(failed)}")
        real = failed[failed["real_verdict"] != ""]
        if len(real):
            k = int((real["real_verdict"] == verdicts.REPRODUCES).sum())
            parts.append(f"on real friction {k} of {len(real)} of them reproduce")
        across = sorted({r["across"] for _, r in failed.iterrows() if r["across"]})
        if len(across) == 1:
            parts.append(f"across the readings of the paper each {across[0]}")
        elif across:
            parts.append("across the readings: " + "; ".join(f"{r['short']} {r['across']}"
                                                               for _, r in failed.iterrows() if r["across"]))
        shares = [100 * s for s in failed["share"] if math.isfinite(s)]
        if shares:
            parts.append(f"they reproduce in {number_text(min(shares), 2)} to {number_text(max(shares), 2)}\u00a0% "
                         "of the plausible setups")
    k, n = count("absolute")
    if n:
        parts.append(f"{n - k} of {n} absolute errors differ")
    second = "; ".join(parts) + "." if parts else "nothing."
    if len(held):
        second += f" Reproduced: {named(held)}."
    reasons = [r["why"] for _, r in failed.iterrows() if r["why"]]
    third = "; ".join(reasons)
    if n:
        third += ("; " if third else "") + "the paper states neither its plant nor its gains, so only its ratios " \
                                           "and orderings compare"
    return {"reproduces": first, "conclusions": second, "why": (third + ".") if third else ""}


def bottom_line_markdown(lines: dict[str, str]) -> str:
    """The bottom line as the scorecard shows it: each line after its bold heading."""
    return "\n\n".join(f"**{BOTTOM_HEADINGS[k]}** {lines[k]}" for k in BOTTOM_HEADINGS)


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


def better_controllers_sentence(tables: dict, schemes=("PD", "PD_feedforward")) -> str:
    """How the conventional loops compare with the SMC, decided on the intervals of their RMS ratio to it.

    Per scheme and table (plant and reading) :func:`frictionlib.verdicts.threshold` at 1: less error
    than the SMC over the whole interval, more, or within the noise. Returns one plain sentence, a clause
    per scheme: on how many of the tables it has less error, and which tables are the exceptions.
    """
    from frictionlib.book.schemes import label

    clauses = []
    for scheme in schemes:
        groups = {verdicts.REPRODUCES: [], verdicts.DOES_NOT: [], verdicts.UNDECIDED: []}
        for plant, t in tables.items():
            r = t.set_index("scheme").loc[scheme]
            e = verdicts.Estimate(r["ratio_rms"], min(r["ratio_rms_low"], r["ratio_rms"]),
                                  max(r["ratio_rms_high"], r["ratio_rms"]))
            groups[verdicts.threshold(e, 1.0, verdicts.BELOW)].append(plant)
        less, more, noise = groups[verdicts.REPRODUCES], groups[verdicts.DOES_NOT], groups[verdicts.UNDECIDED]
        text = (f"{label(scheme)} has less RMS error than the SMC in all {len(tables)} cases" if not more and not noise
                else f"{label(scheme)} has less RMS error than the SMC in {len(less)} of {len(tables)} cases")
        if more:
            text += f", more with {_join(more)}"
        if noise:
            text += f", within the noise with {_join(noise)}"
        clauses.append(text)
    return "; ".join(clauses)


def better_controllers_tables(table2: pd.DataFrame, real_table2: pd.DataFrame | None = None,
                              readings_table2: pd.DataFrame | None = None,
                              reading_labels: dict | None = None) -> dict[str, pd.DataFrame]:
    """The Table 2s :func:`better_controllers` compares, labelled with their plant and reading: the book's
    (``table2.csv``), real friction's (``real_table2.csv``) and, from the step ``readings``
    (``readings_table2.csv``), the book's plant under each other reading that runs Table 2 with the PD
    references in it."""
    out = {"the book's plant, the book's reading": table2}
    if real_table2 is not None:
        out["real friction, the book's reading"] = real_table2
    if readings_table2 is not None:
        labels = reading_labels or {}
        for rid, part in readings_table2.groupby("reading", sort=False):
            if rid == "book":
                continue
            needed = part[part["scheme"].isin(("PD", "PD_feedforward", "SMC"))]
            if len(needed) == 3 and needed["rms"].notna().all():
                out[f"the book's plant, {labels.get(rid, rid)}"] = part.drop(columns="reading")
    return out


def totals_badges(table: pd.DataFrame) -> str:
    """The verdict counts of every claim as one line of badges (MyST), for the top of the scorecard."""
    plural = {verdicts.REPRODUCES: "reproduce", verdicts.DOES_NOT: "do not reproduce", verdicts.UNDECIDED: "undecided"}
    cells = [f"{{{BADGES[w]}}}`{int((table['verdict'] == w).sum())} {plural[w]}`" for w in verdicts.VERDICTS]
    return f"**{len(table)} claims:** " + " ".join(cells)
