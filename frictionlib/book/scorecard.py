"""The reproduction scorecard: each claim of the paper, its number beside ours, and a verdict.

In the spirit of a replication article (ReScience C asks a replication to
state, result by result, whether and why it reproduced), the scorecard is
built, never typed, from three sources:

- the claims: ``data/scorecard.json`` (an input section of the configuration):
  which artefact of the paper, what it claims, where the paper's number is
  (a path into ``data/paper_results.json``, a ratio of two paths, or a value
  the paper states in words), which quantity of ours it is held against, the
  rule for the verdict and the label of the section with the evidence;
- the paper's numbers: ``data/paper_results.json`` (``config.paper``);
- our quantities: the ``scorecard_*.csv`` tables of the results folder, one
  per pipeline step with evidence, rows ``quantity, value, low, high``
  (``low``/``high`` the 95 % interval, empty for a check or an exact value).
  Optional extra columns come from ``scorecard_real.csv`` (the same claims on
  the plant whose friction was identified from real measurements, quantities
  prefixed ``real.``) and ``scorecard_study.csv`` (``share.<claim id>``: the
  share of the plausible setups in which the verdict holds). The study's table
  lives in the study store (``data/study/``, written by ``make study``), not in
  the results folder: ``data/scorecard.json`` names it explicitly with
  ``"study_table": "scorecard_study.csv"`` (a file of the study store, ``config.study``).

Verdict rules (``rule``), with ``tolerance`` from the claims file (0.3):

- ``check``: a computed yes/no (value 1 or 0): ``reproduces`` or ``does not``;
- ``value``: ``reproduces`` if the paper's value lies inside our interval or
  within the tolerance of ours (``|ours/paper - 1| <= tolerance``), ``partly``
  within a factor of 2, else ``does not``;
- ``ordering``: the claim is an ordering, ours must exceed 1. If our whole
  interval exceeds 1, ``reproduces`` when the ratio also meets the ``value``
  rule and ``partly`` when only the ordering holds. If our interval reaches 1
  (the ordering is not settled), ``partly`` when the paper's ratio still meets
  the ``value`` rule, else ``does not``; ``does not`` if our mean is at most 1;
- ``below_one``: the claim is a reduction, ours must be below 1: ``reproduces``
  if the whole interval is below 1, ``partly`` if only the mean is, else ``does not``.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from frictionlib.book.display import EMPTY_CELL
from frictionlib.validation import fraction
from frictionlib.book.display import round_sig

__all__ = ["VERDICTS", "RULES", "QUANTITY_TABLES", "QUANTITY_COLUMNS", "Quantity", "paper_value", "verdict",
           "read_quantities", "quantity_table", "fill", "claim_verdict", "build", "summary", "NOT_YET",
           "present", "reader_tables"]

VERDICTS = ("reproduces", "partly", "does not")
RULES = ("check", "value", "ordering", "below_one")
#: the results tables the scorecard reads (glob in the results folder)
QUANTITY_TABLES = "scorecard_*.csv"
QUANTITY_COLUMNS = ("quantity", "value", "low", "high")


@dataclass(frozen=True)
class Quantity:
    """One of our numbers: ``value`` with its 95 % interval ``[low, high]`` (NaN: none)."""

    value: float
    low: float = math.nan
    high: float = math.nan

    @property
    def has_interval(self) -> bool:
        return math.isfinite(self.low) and math.isfinite(self.high)


def paper_value(paper: dict, spec) -> float:
    """The paper's number for a claim's ``paper`` entry (NaN for a qualitative artefact)."""
    if spec is None:
        return math.nan
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return float(spec)
    if isinstance(spec, str):
        node = paper
        for part in spec.split("."):
            if not isinstance(node, Mapping) or part not in node:
                raise KeyError(f"paper_results.json has no {spec!r}")
            node = node[part]
        if not isinstance(node, (int, float)) or isinstance(node, bool):
            raise ValueError(f"paper_results.json: {spec!r} is not a number")
        return float(node)
    if isinstance(spec, dict):
        if "stated" in spec:
            return float(spec["stated"])
        if "ratio" in spec and len(spec["ratio"]) == 2:
            a, b = (paper_value(paper, s) for s in spec["ratio"])
            return a / b
        if "ratio_of_ratios" in spec and len(spec["ratio_of_ratios"]) == 4:
            a, b, c, d = (paper_value(paper, s) for s in spec["ratio_of_ratios"])
            return (a / b) / (c / d)
    raise ValueError(f"a claim's 'paper' entry must be a number, a path, a ratio or null, got {spec!r}")


def verdict(rule: str, ours: Quantity | None, paper: float, tolerance: float) -> str:
    """The verdict word for one claim (see the module docstring); '' if ours is not available."""
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if ours is None or not math.isfinite(ours.value):
        return ""

    def close() -> bool:
        if ours.has_interval and ours.low <= paper <= ours.high:
            return True
        return abs(ours.value / paper - 1.0) <= tolerance

    if rule == "check":
        if ours.value not in (0.0, 1.0):
            raise ValueError(f"a check must be 0 or 1, got {ours.value}")
        return VERDICTS[0] if ours.value == 1.0 else VERDICTS[2]
    if rule == "below_one":
        if ours.value >= 1.0:
            return VERDICTS[2]
        return VERDICTS[0] if (not ours.has_interval or ours.high < 1.0) else VERDICTS[1]
    if not math.isfinite(paper) or paper == 0:
        raise ValueError(f"rule {rule!r} needs the paper's number, got {paper}")
    if rule == "value":
        if close():
            return VERDICTS[0]
        return VERDICTS[1] if 0.5 <= ours.value / paper <= 2.0 else VERDICTS[2]
    # ordering
    if ours.has_interval and ours.low <= 1.0:
        # our interval does not settle the ordering: consistent with the paper's ratio at best
        return VERDICTS[1] if close() else VERDICTS[2]
    if ours.value <= 1.0:
        return VERDICTS[2]
    return VERDICTS[0] if close() else VERDICTS[1]


def read_quantities(store, extra_tables=()) -> dict[str, Quantity]:
    """Every ``scorecard_*.csv`` of a result store, as ``{quantity: Quantity}`` (a name twice is an error).

    ``extra_tables``: paths of further quantity tables read the same way (an explicit input, e.g. the
    study store's ``scorecard_study.csv`` named by ``study_table`` in ``data/scorecard.json``).
    """
    out: dict[str, Quantity] = {}
    paths = [(p, None) for p in sorted(store.folder.glob(QUANTITY_TABLES))] + [(Path(p), True) for p in extra_tables]
    for path, extra in paths:
        if extra and not path.is_file():
            raise FileNotFoundError(f"quantity table {path} does not exist (the study writes it: `make study`)")
        df = pd.read_csv(path) if extra else store.read_csv(path.name)
        missing = [c for c in QUANTITY_COLUMNS if c not in df.columns]
        if missing:
            raise ValueError(f"{path}: missing column(s) {missing}")
        for row in df.itertuples(index=False):
            name = str(row.quantity)
            if name in out:
                raise ValueError(f"{path}: quantity {name!r} is also in another scorecard table")
            value, low, high = (float(getattr(row, c)) for c in ("value", "low", "high"))
            if math.isnan(value):
                raise ValueError(f"{path}: quantity {name!r} has no value")
            out[name] = Quantity(value, low, high)
    return out


def quantity_table(rows) -> pd.DataFrame:
    """A ``scorecard_*.csv`` table from ``(quantity, value[, low, high])`` tuples (what a pipeline step writes)."""
    records = []
    for row in rows:
        name, value, *interval = row
        low, high = (interval + [math.nan, math.nan])[:2]
        if not isinstance(name, str) or not name:
            raise ValueError(f"quantity must be a non-empty name, got {name!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"quantity {name!r}: value must be finite, got {value}")
        records.append({"quantity": name, "value": value, "low": float(low), "high": float(high)})
    return pd.DataFrame(records, columns=list(QUANTITY_COLUMNS))


_PLACEHOLDER = re.compile(r"\{([^{}:]+)(?::([^{}]*))?\}")


def fill(template: str, quantities: dict[str, Quantity]) -> str:
    """``template`` with every ``{quantity}`` or ``{quantity:format}`` replaced by that quantity's value.

    A placeholder naming a quantity the results do not hold is an error (no silent gaps in the text).
    """
    def one(match):
        name, spec = match.group(1), match.group(2) or ".3g"
        if name not in quantities:
            raise KeyError(f"the scorecard text names {name!r}, which no scorecard_*.csv table holds")
        return format(quantities[name].value, spec)

    return _PLACEHOLDER.sub(one, template)


def _scaled(q: Quantity | None, scale: float, rule: str) -> Quantity | None:
    """Our quantity in the claim's display unit (a check stays 0/1)."""
    if q is None or rule == "check":
        return q
    return Quantity(q.value * scale, q.low * scale, q.high * scale)


def claim_verdict(claim: Mapping, ours: Quantity | None, paper_numbers: Mapping, tolerance: float) -> str:
    """The verdict on one claim of ``data/scorecard.json`` given our quantity (SI, unscaled) or None.

    The one place a claim's rule, the paper's number and the claim's display scale meet: the scorecard
    and the study of plausible setups (:mod:`frictionlib.book.ch10_study.claims`) both call it.
    """
    rule = claim["rule"]
    scaled = _scaled(ours, float(claim.get("scale", 1.0)), rule)
    return verdict(rule, scaled, paper_value(paper_numbers, claim["paper"]), tolerance)


def build(config) -> pd.DataFrame:
    """The scorecard as a table: one row per claim of ``data/scorecard.json`` (see the module docstring).

    Columns: ``id, artefact, claim, unit, paper, ours, low, high, ratio, verdict, mechanism, section`` and, where
    the results hold them, ``real, real_verdict`` and ``share, share_low, share_high``. Numbers are in
    the claim's display unit (``scale`` applied); ``ratio`` is ours over the paper's.
    """
    spec = config.section("scorecard")
    tolerance = fraction("tolerance", spec.get("tolerance"))
    extra = [config.study / spec["study_table"]] if spec.get("study_table") else []
    quantities = read_quantities(config.results, extra)
    rows = []
    for claim in spec["claims"]:
        rule = claim["rule"]
        paper = paper_value(config.paper, claim["paper"])
        scale = float(claim.get("scale", 1.0))
        ours = _scaled(quantities.get(claim["ours"]), scale, rule)
        real_quantity = quantities.get("real." + claim["ours"])
        real = _scaled(real_quantity, scale, rule)
        share = quantities.get("share." + claim["id"])
        row = {"id": claim["id"], "artefact": claim["artefact"], "claim": claim["claim"],
               "unit": claim.get("unit", ""), "paper": paper, "section": claim["section"], "rule": rule,
               "ours": math.nan if ours is None else ours.value,
               "low": math.nan if ours is None else ours.low,
               "high": math.nan if ours is None else ours.high}
        row["ratio"] = row["ours"] / paper if (math.isfinite(paper) and paper != 0) else math.nan
        row["verdict"] = claim_verdict(claim, quantities.get(claim["ours"]), config.paper, tolerance)
        row["mechanism"] = fill(claim.get("mechanism", ""), quantities) if ours is not None else ""
        if real is not None:
            row.update(real=real.value, real_verdict=claim_verdict(claim, real_quantity, config.paper, tolerance))
        if share is not None:
            row.update(share=share.value, share_low=share.low, share_high=share.high)
        rows.append(row)
    table = pd.DataFrame(rows)
    for col in ("real", "real_verdict", "share", "share_low", "share_high"):
        if col not in table:
            table[col] = np.nan if not col.endswith("verdict") else ""
    return table


def summary(table: pd.DataFrame) -> dict[str, int]:
    """How many claims got each verdict (``''`` = not evaluated yet)."""
    counts = {v: int((table["verdict"] == v).sum()) for v in VERDICTS}
    counts["not evaluated"] = int((table["verdict"] == "").sum())
    return counts


# ---------------------------------------------------------------------------------------------
# what the scorecard page shows

def _number(x: float, sig: int = 3) -> str:

    if not math.isfinite(x):
        return ""
    v = round_sig(x, sig)
    return f"{v:.{sig}g}"


def _with_unit(text: str, unit: str) -> str:
    return f"{text} {unit}" if text and unit else text


def _interval_text(low: float, high: float) -> str:
    """``[low, high]`` at the fewest significant figures (2 to 4) that tell the two bounds apart."""
    for sig in (2, 3, 4):
        a, b = _number(low, sig), _number(high, sig)
        if a != b:
            break
    return f"[{a}, {b}]"


def _value_text(rule: str, value: float, low: float, high: float, unit: str) -> str:
    """A quantity as the reader reads it: a check as yes/no, a number with its interval and unit."""
    if not math.isfinite(value):
        return ""
    if rule == "check":
        return "yes" if value == 1.0 else "no"
    text = _number(value)
    if math.isfinite(low) and math.isfinite(high):
        text += " " + _interval_text(low, high)
    return _with_unit(text, unit)


def _ours_text(row) -> str:
    return _value_text(row["rule"], row["ours"], row["low"], row["high"], row["unit"])


def _evidence(label: str) -> str:
    return f"{{ref}}`{label}`"


#: what a cell of the ``beyond`` table says while the results do not hold its column yet
NOT_YET = {"real": "not yet: chapter 9's closed-loop step provides it",
           "share": "not yet: chapter 10, the study, provides it"}


def present(table: pd.DataFrame) -> dict[str, bool]:
    """Which optional columns of :func:`build`'s table the results hold for at least one claim."""
    return {"real": bool(table["real"].notna().any()), "share": bool(table["share"].notna().any())}


def _share_text(s: float, lo: float, hi: float) -> str:
    if not math.isfinite(s):
        return ""
    text = f"{_number(100 * s, 2)} %"
    if math.isfinite(lo) and math.isfinite(hi):
        text += " " + _interval_text(100 * lo, 100 * hi)
    return text


def reader_tables(table: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """The three tables of the scorecard page, from :func:`build`'s table.

    ``verdicts``: one row per claim: the artefact, the claim, the paper's
    number, ours with its 95 % interval, ours over the paper's and the verdict;
    ``why``: the same rows with the mechanism behind each verdict and the link
    to the section with the evidence (the ``Evidence`` column is MyST markup,
    for ``display.table(..., markup=("Evidence",))``); the two are split so
    that each fits the text column. ``beyond``: the verdict on the plant whose
    friction was identified from real measurements and the share of the
    plausible setups of the study in which the verdict holds, in rows only
    where either exists; a column the results do not hold for any claim says
    which chapter provides it (:data:`NOT_YET`), and while neither exists the
    table is one row saying so.
    """
    verdicts = pd.DataFrame({
        "Paper's": table["artefact"],
        "Claim": table["claim"],
        "Paper": [_with_unit(_number(p), u) if math.isfinite(p) else "" for p, u in zip(table["paper"], table["unit"])],
        "Ours [95 % interval]": [_ours_text(r) for _, r in table.iterrows()],
        "Ours / paper": [_number(x) for x in table["ratio"]],
        "Verdict": table["verdict"],
    }).replace("", EMPTY_CELL)
    why = pd.DataFrame({"Paper's": table["artefact"], "Claim": table["claim"], "Why": table["mechanism"],
                        "Evidence": [_evidence(s) for s in table["section"]]})
    has = present(table)
    rows = table[table["real"].notna() | table["share"].notna()]
    if rows.empty:
        beyond = pd.DataFrame({"Claim": ["every claim"], "Real friction": [NOT_YET["real"]],
                               "Plausible setups where it holds": [NOT_YET["share"]]})
        return {"verdicts": verdicts, "why": why, "beyond": beyond}
    real = [_value_text(r["rule"], float(r["real"]), math.nan, math.nan, r["unit"]) if has["real"] else NOT_YET["real"]
            for _, r in rows.iterrows()]
    shares = [_share_text(*map(float, (r["share"], r["share_low"], r["share_high"]))) if has["share"]
              else NOT_YET["share"] for _, r in rows.iterrows()]
    beyond = pd.DataFrame({
        "Paper's": rows["artefact"].to_numpy(),
        "Claim": rows["claim"].to_numpy(),
        "Verdict here": rows["verdict"].to_numpy(),
        "Real friction": real,
        "Verdict there": rows["real_verdict"].to_numpy() if has["real"] else [""] * len(rows),
        "Plausible setups where it holds": shares,
    })
    return {"verdicts": verdicts, "why": why, "beyond": beyond}

