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

Verdict rules (``rule``), decided on our 95 % interval by :mod:`frictionlib.verdicts` (three words:
``reproduces``, ``does not reproduce``, ``undecided``), with ``tolerance`` from the claims file (0.3):

- ``check``: a computed yes/no (value 1 or 0);
- ``equivalent``: an equivalence test against the paper's number: reproduces when our whole
  interval lies within ``paper * (1 +- tolerance)``, does not when it lies wholly outside,
  undecided otherwise (:func:`frictionlib.verdicts.equivalence`);
- ``above`` / ``below``: a qualitative claim read as a threshold (``threshold`` in the claim,
  with ``reads`` quoting the paper's sentence and the reading), decided by
  :func:`frictionlib.verdicts.threshold`.

Each claim has a ``kind`` for the counts: ``picture`` (a check of a figure), ``qualitative``,
``ratio`` (a dimensionless number of the paper) or ``absolute`` (an error in mm).

Readings: where the results hold ``reading.<reading id>.<quantity>`` (the readings of the paper of
``data/readings.json``, pipeline step ``readings``), each claim gets a verdict per reading and
their summary (:func:`frictionlib.verdicts.across_readings`); the book's own reading is ``book``.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from frictionlib import verdicts
from frictionlib.validation import fraction

__all__ = ["VERDICTS", "RULES", "KINDS", "BOOK_READING", "QUANTITY_TABLES", "QUANTITY_COLUMNS", "Quantity",
           "paper_value", "estimate", "verdict", "read_quantities", "quantity_table", "fill", "claim_verdict",
           "check_claims", "readings_of", "build", "summary", "summary_by_kind"]

VERDICTS = verdicts.VERDICTS
RULES = ("check", "equivalent", verdicts.ABOVE, verdicts.BELOW)
#: the kinds of claim, in the order the counts show them
KINDS = ("picture", "qualitative", "ratio", "absolute")
#: the reading of the book's own chapters (the readings file's first entry per point)
BOOK_READING = "book"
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


def estimate(q: "Quantity") -> verdicts.Estimate:
    """Our quantity as an :class:`frictionlib.verdicts.Estimate` (an exact value when it has no interval)."""
    if not q.has_interval:
        return verdicts.Estimate.exact(q.value)
    return verdicts.Estimate(q.value, min(q.low, q.value), max(q.high, q.value))


def verdict(rule: str, ours: Quantity | None, paper: float, tolerance: float, threshold: float | None = None) -> str:
    """The verdict word for one claim (see the module docstring); '' if ours is not available."""
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if ours is None or not math.isfinite(ours.value):
        return ""
    if rule == "check":
        return verdicts.check(ours.value)
    if rule in (verdicts.ABOVE, verdicts.BELOW):
        if threshold is None:
            raise ValueError(f"rule {rule!r} needs the claim's threshold")
        return verdicts.threshold(estimate(ours), threshold, rule)
    if not math.isfinite(paper) or paper <= 0:
        raise ValueError(f"rule {rule!r} needs the paper's number (> 0), got {paper}")
    return verdicts.equivalence(estimate(ours), paper, tolerance)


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
    return verdict(rule, scaled, paper_value(paper_numbers, claim["paper"]), tolerance, claim.get("threshold"))


def check_claims(claims) -> None:
    """Refuse a claims file whose entries the rules cannot decide (naming the claim and the field)."""
    seen = set()
    for c in claims:
        cid = c.get("id")
        if not cid or cid in seen:
            raise ValueError(f"every claim needs a unique id, got {cid!r}")
        seen.add(cid)
        if c.get("rule") not in RULES:
            raise ValueError(f"claim {cid!r}: rule must be one of {RULES}, got {c.get('rule')!r}")
        if c.get("kind") not in KINDS:
            raise ValueError(f"claim {cid!r}: kind must be one of {KINDS}, got {c.get('kind')!r}")
        if c["rule"] in (verdicts.ABOVE, verdicts.BELOW):
            t = c.get("threshold")
            if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t):
                raise ValueError(f"claim {cid!r}: rule {c['rule']!r} needs a finite 'threshold', got {t!r}")
            if not c.get("reads"):
                raise ValueError(f"claim {cid!r}: a qualitative claim needs 'reads' (the paper's sentence and "
                                 "how the threshold reads it)")
        if (c["kind"] == "picture") != (c["rule"] == "check"):
            raise ValueError(f"claim {cid!r}: a picture claim is a check and a check is a picture claim")


def readings_of(config) -> dict[str, str]:
    """``{reading id: label}`` of ``data/readings.json`` (the book's own reading first); ``{}`` without it."""
    try:
        spec = config.section("readings")
    except KeyError:
        return {}
    out = {BOOK_READING: "the book's reading"}
    for r in spec.get("readings", []):
        out.setdefault(r["id"], r.get("label", r["id"]))
    return out


def _reading_verdicts(claim, quantities, paper_numbers, tolerance, readings) -> dict[str, str]:
    """``{reading: verdict}`` for one claim under every reading that runs its quantity.

    Each reading's quantity is ``reading.<id>.<quantity>`` (the step ``readings`` runs every reading,
    the book's own included, on the same references); the book's own Table 2 quantity stands in for
    ``book`` when the step has not run it. A reading whose scheme diverged (``reading.<id>.<family>.
    <scheme>.diverged``) does not reproduce: a diverged loop has no finite error to match.
    """
    family = claim["ours"].split(".", 1)[0]
    out = {}
    for rid in readings:
        name = f"reading.{rid}.{claim['ours']}"
        if name not in quantities and rid == BOOK_READING:
            name = claim["ours"]
        if name in quantities:
            out[rid] = claim_verdict(claim, quantities[name], paper_numbers, tolerance)
        elif any(q.startswith(f"reading.{rid}.{family}.") and q.endswith(".diverged") for q in quantities):
            out[rid] = verdicts.DOES_NOT
    return out if len(out) > 1 else {}


def build(config) -> pd.DataFrame:
    """The scorecard as a table: one row per claim of ``data/scorecard.json`` (see the module docstring).

    Columns: ``id, artefact, claim, kind, rule, threshold, reads, unit, paper, ours, low, high, ratio,
    verdict, mechanism, why, section, conclusion, short`` and, where the results hold them, ``real, real_low,
    real_high, real_verdict`` (the plant with real measured friction), ``share, share_low, share_high,
    undecided, agreement`` (the study's share of setups where the claim reproduces, where it is undecided,
    and the share of its validation setups whose verdict the full protocol confirms) and
    ``readings`` (``{reading: verdict}``) with ``across`` (their summary sentence). Numbers are in the
    claim's display unit (``scale`` applied); ``ratio`` is ours over the paper's.
    """
    spec = config.section("scorecard")
    tolerance = fraction("tolerance", spec.get("tolerance"))
    check_claims(spec["claims"])
    extra = [config.study / spec["study_table"]] if spec.get("study_table") else []
    quantities = read_quantities(config.results, extra)
    readings = readings_of(config)
    rows = []
    for claim in spec["claims"]:
        rule = claim["rule"]
        paper = paper_value(config.paper, claim["paper"])
        scale = float(claim.get("scale", 1.0))
        ours = _scaled(quantities.get(claim["ours"]), scale, rule)
        real_quantity = quantities.get("real." + claim["ours"])
        real = _scaled(real_quantity, scale, rule)
        share = quantities.get("share." + claim["id"])
        undecided = quantities.get("undecided." + claim["id"])
        agreement = quantities.get("agreement." + claim["id"])
        row = {"id": claim["id"], "artefact": claim["artefact"], "claim": claim["claim"], "kind": claim["kind"],
               "unit": claim.get("unit", ""), "paper": paper, "section": claim["section"], "rule": rule,
               "threshold": float(claim.get("threshold", math.nan)), "reads": claim.get("reads", ""),
               "conclusion": bool(claim.get("conclusion", False)), "short": claim.get("short", claim["claim"]),
               "ours": math.nan if ours is None else ours.value,
               "low": math.nan if ours is None else ours.low,
               "high": math.nan if ours is None else ours.high}
        row["ratio"] = row["ours"] / paper if (math.isfinite(paper) and paper != 0) else math.nan
        row["verdict"] = claim_verdict(claim, quantities.get(claim["ours"]), config.paper, tolerance)
        row["mechanism"] = fill(claim.get("mechanism", ""), quantities) if ours is not None else ""
        row["why"] = fill(claim.get("why", ""), quantities) if ours is not None else ""
        if real is not None:
            row.update(real=real.value, real_low=real.low, real_high=real.high,
                       real_verdict=claim_verdict(claim, real_quantity, config.paper, tolerance))
        if share is not None:
            row.update(share=share.value, share_low=share.low, share_high=share.high)
        if undecided is not None:
            row.update(undecided=undecided.value)
        if agreement is not None:
            row.update(agreement=agreement.value)
        per_reading = _reading_verdicts(claim, quantities, config.paper, tolerance, readings)
        row["readings"] = per_reading
        row["across"] = verdicts.across_readings(per_reading).text(readings) if per_reading else ""
        rows.append(row)
    table = pd.DataFrame(rows)
    for col in ("real", "real_low", "real_high", "real_verdict", "share", "share_low", "share_high", "undecided",
                "agreement"):
        if col not in table:
            table[col] = np.nan if not col.endswith("verdict") else ""
    table["real_verdict"] = table["real_verdict"].fillna("")
    return table


def summary(table: pd.DataFrame) -> dict[str, int]:
    """How many claims got each verdict (``''`` = not evaluated yet)."""
    counts = {v: int((table["verdict"] == v).sum()) for v in VERDICTS}
    counts["not evaluated"] = int((table["verdict"] == "").sum())
    return counts


def summary_by_kind(table: pd.DataFrame) -> pd.DataFrame:
    """The verdict counts per kind of claim: rows :data:`KINDS` (those present), columns :data:`VERDICTS`."""
    rows = {}
    for kind in KINDS:
        part = table[table["kind"] == kind]
        if len(part):
            rows[kind] = {v: int((part["verdict"] == v).sum()) for v in VERDICTS}
    return pd.DataFrame.from_dict(rows, orient="index", columns=list(VERDICTS))
