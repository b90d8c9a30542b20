"""Chapter 3b's numbers: each claim's verdict per reading, the across-readings summary, the forensics' numbers.

The claims are those of ``data/scorecard.json`` whose quantity belongs to a
family the readings run (Table 2, Table 3, the layer). A claim's verdict under
a reading is decided on the reading's quantity ``reading.<id>.<quantity>``
(``scorecard_readings.csv``) by the scorecard's one rule,
:func:`frictionlib.book.scorecard.claim_verdict` (three-valued, :mod:`frictionlib.verdicts`). A reading that does not run the claim's family has the book's
verdict there; a reading whose scheme diverged does not reproduce (a loop that
diverges has no finite error to match). :func:`across` summarises a claim
over the readings (:func:`frictionlib.verdicts.across_readings`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import verdicts
from frictionlib.book.display import interval_text
from frictionlib.book import scorecard
from frictionlib.book.scorecard import paper_value
from frictionlib.book.ch03b_readings.experiments import LAYER, RUNS, SCORECARD, TABLE2, TABLE3
from frictionlib.book.ch03b_readings.readings import FAMILIES, Readings
from frictionlib.units import UM
from frictionlib.validation import fraction

__all__ = ["FAMILY_NAMES", "ReadingsResult", "claims", "family_of", "estimate", "reading_verdict", "verdict_table",
           "across", "summary_table", "claim_summaries", "quantities_of"]

#: what the reader reads for each family
FAMILY_NAMES = {"table2": "the paper's Table 2", "table3": "the paper's Table 3", "bl": "the boundary layer"}


@dataclass(frozen=True, eq=False)
class ReadingsResult:
    """The products of the step ``readings`` as the chapter reads them."""

    table2: pd.DataFrame
    table3: pd.DataFrame
    layer: pd.DataFrame
    runs: pd.DataFrame
    quantities: dict

    @classmethod
    def read(cls, store) -> "ReadingsResult":
        quantities = {}
        frame = store.read_csv(SCORECARD)
        for row in frame.itertuples(index=False):
            quantities[row.quantity] = (float(row.value), float(row.low), float(row.high))
        return cls(store.read_csv(TABLE2), store.read_csv(TABLE3), store.read_csv(LAYER), store.read_csv(RUNS),
                   quantities)


def family_of(quantity: str) -> str | None:
    """The family (:data:`FAMILIES`) of a scorecard quantity name, None for another."""
    head = quantity.split(".", 1)[0]
    return head if head in FAMILIES else None


def claims(spec: dict) -> list[dict]:
    """The claims of ``data/scorecard.json`` (``spec``, the raw section) in the readings' families."""
    return [c for c in spec["claims"] if family_of(c["ours"]) is not None]


def estimate(quantities: dict, name: str, scale: float = 1.0) -> verdicts.Estimate | None:
    """The quantity ``name`` of ``quantities`` (name -> (value, low, high)) as an Estimate in the claim's unit."""
    if name not in quantities:
        return None
    value, low, high = (scale * float(v) for v in quantities[name])
    if not (math.isfinite(low) and math.isfinite(high)):
        return verdicts.Estimate.exact(value)
    return verdicts.Estimate(value, low, high)


def reading_verdict(claim: dict, quantities: dict, reading_id: str, book_id: str, runs_family: bool,
                    paper_numbers, tolerance: float) -> tuple[str, verdicts.Estimate | None]:
    """The verdict on ``claim`` under a reading, and the estimate it rests on (None: a diverged scheme).

    ``runs_family``: the reading runs the claim's family (else the book's reading's quantity counts).
    """
    rid = reading_id if runs_family else book_id
    scale = float(claim.get("scale", 1.0))
    est = estimate(quantities, f"reading.{rid}.{claim['ours']}", scale)
    if est is None:
        family = family_of(claim["ours"])
        if any(name.startswith(f"reading.{rid}.{family}.") and name.endswith(".diverged") for name in quantities):
            return verdicts.DOES_NOT, None
        raise KeyError(f"scorecard_readings.csv has no reading.{rid}.{claim['ours']}")
    value, low, high = (float(v) for v in quantities[f"reading.{rid}.{claim['ours']}"])
    return scorecard.claim_verdict(claim, scorecard.Quantity(value, low, high), paper_numbers, tolerance), est


def verdict_table(spec: dict, quantities: dict, readings: Readings, family: str, paper_numbers) -> pd.DataFrame:
    """One row per (claim of ``family``, reading that runs it): ours with its interval, the verdict.

    Columns ``claim_id, claim, reading, label, value, low, high, verdict`` (values in the claim's unit;
    NaN for a diverged scheme).
    """
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}, got {family!r}")
    tolerance = fraction("tolerance", spec.get("tolerance"))
    book = readings.readings[0].id
    rows = []
    for claim in claims(spec):
        if family_of(claim["ours"]) != family:
            continue
        for reading in readings:
            if family not in reading.families:
                continue
            word, est = reading_verdict(claim, quantities, reading.id, book, True, paper_numbers, tolerance)
            rows.append({"claim_id": claim["id"], "claim": claim["claim"], "unit": claim.get("unit", ""),
                         "paper": paper_value(paper_numbers, claim["paper"]), "reading": reading.id,
                         "label": reading.label, "value": est.value if est else np.nan,
                         "low": est.low if est else np.nan, "high": est.high if est else np.nan, "verdict": word})
    return pd.DataFrame(rows)


def across(table: pd.DataFrame, claim_id: str) -> verdicts.AcrossReadings:
    """The across-readings summary of one claim of :func:`verdict_table`."""
    part = table[table.claim_id == claim_id]
    if part.empty:
        raise KeyError(f"the verdict table has no claim {claim_id!r}")
    return verdicts.across_readings(dict(zip(part.reading, part.verdict)))


def _cell(row) -> str:
    if not np.isfinite(row["value"]):
        return "diverged"
    unit = row["unit"] or None
    if row["low"] == row["high"]:
        return f"{row['value']:.3g}"
    return interval_text(row["value"], row["low"], row["high"]) + (f"\u00a0{unit}" if unit else "")


def summary_table(table: pd.DataFrame, readings: Readings) -> pd.DataFrame:
    """The reader's table of one family: per claim, a row per reading (ours, verdict), then the summary row."""
    labels = readings.labels()
    rows = []
    for claim_id, part in table.groupby("claim_id", sort=False):
        first = part.iloc[0]
        claim = first["claim"]
        if np.isfinite(first["paper"]):
            claim += f" ({first['paper']:.3g}" + (f" {first['unit']})" if first["unit"] else ")")
        for _, r in part.iterrows():
            rows.append({"claim (paper's number)": claim, "reading": r["label"],
                         "ours [95 % interval]": _cell(r), "verdict": r["verdict"]})
        rows.append({"claim (paper's number)": claim, "reading": "across the readings",
                     "ours [95 % interval]": "", "verdict": across(table, claim_id).text(labels)})
    return pd.DataFrame(rows).astype(object)


def claim_summaries(spec: dict, quantities: dict, readings: Readings, paper_numbers) -> pd.DataFrame:
    """Per claim of the readings' families: the book's verdict, the summary kind and sentence, and the readings
    under which it holds, fails or is undecided (what the scorecard shows beside the book's verdict)."""
    labels = readings.labels()
    book = readings.readings[0].id
    rows = []
    for family in FAMILIES:
        table = verdict_table(spec, quantities, readings, family, paper_numbers)
        for claim_id, part in table.groupby("claim_id", sort=False):
            summary = across(table, claim_id)
            rows.append({"claim_id": claim_id, "family": family,
                         "book": part[part.reading == book].verdict.iloc[0], "kind": summary.kind,
                         "summary": summary.text(labels), "holds": ",".join(summary.holds),
                         "fails": ",".join(summary.fails), "undecided": ",".join(summary.undecided)})
    return pd.DataFrame(rows)


def quantities_of(store) -> dict:
    """``scorecard_readings.csv`` as ``{name: (value, low, high)}``."""
    return ReadingsResult.read(store).quantities



def readings_table(readings: Readings) -> pd.DataFrame:
    """The declared readings as the reader reads them: point, label, the paper's sentence, why."""
    return pd.DataFrame({"point": [", ".join(r.points) for r in readings], "reading": [r.label for r in readings],
                         "the paper's sentence": [r.sentence for r in readings],
                         "why it is plausible": [r.why for r in readings]}).astype(object)


@dataclass(frozen=True, eq=False)
class Forensics:
    """The forensics' numbers: the paper's errors and shapes, ours per reading, the reference's shapes, the loop
    each paper level implies, the nearest mechanism of each paper shape, the readings' distances to the paper
    and the most consistent reading (overall and per point)."""

    paper: pd.DataFrame
    ours: pd.DataFrame
    reference: pd.DataFrame
    implied: pd.DataFrame
    mechanisms: dict
    candidates: dict
    scores: pd.DataFrame
    best: str
    best_by_point: dict
    best_shape: str


def forensics_numbers(result: ReadingsResult, readings: Readings, paper_numbers, reference_params, seeds,
                      period: float, mass: float) -> Forensics:
    """The forensics of the chapter from the products of the step ``readings`` (see :mod:`.forensics`).

    The candidates of a shape: a lag proportional to ``v_d`` or ``a_d`` (the reference's own shapes), the
    friction-limited oscillation (the book's P+FF) and the spikes at the reversals (the book's switching SMC).
    """
    from frictionlib.book.ch03b_readings import forensics as fx
    paper = fx.paper_errors(paper_numbers)
    ours = fx.reading_errors(result.runs, readings.ids)
    reference = fx.reference_shapes(reference_params, seeds, period)
    implied = fx.implied_gains(paper, reference, mass)
    shapes = reference.set_index("signal")["shape"]
    book = ours[ours.reading == readings.ids[0]].set_index("artefact")["shape"]
    candidates = {"a lag proportional to v_d": float(shapes["v_d"]), "a lag proportional to a_d": float(shapes["a_d"]),
                  "a friction-limited oscillation": float(book["table2.P+FF"]),
                  "spikes at the reversals": float(book["table2.SMC"])}
    mechanisms = {r.artefact: fx.nearest_mechanism(r.shape, candidates) for r in paper.itertuples()}
    scores = fx.consistency(ours, paper)
    best_by_point = {}
    for point in ("loop", "noise", "feedforward"):
        ids = [r.id for r in readings.of_point(point)]
        best_by_point[point] = fx.most_consistent(scores[scores.reading.isin(ids)].reset_index(drop=True))
    return Forensics(paper, ours, reference, implied, mechanisms, candidates, scores, fx.most_consistent(scores),
                     best_by_point, fx.most_consistent(scores, by="shape_distance"))


def predictions(spec: dict, quantities: dict, readings: Readings, reading_id: str, paper_numbers) -> pd.DataFrame:
    """Every claim of the readings' families under one reading (the book's quantities where it leaves a family):
    columns ``claim_id, claim, family, verdict``."""
    tolerance = fraction("tolerance", spec.get("tolerance"))
    reading = readings.get(reading_id)
    book = readings.readings[0].id
    rows = []
    for claim in claims(spec):
        family = family_of(claim["ours"])
        word, _ = reading_verdict(claim, quantities, reading_id, book, family in reading.families, paper_numbers,
                                  tolerance)
        rows.append({"claim_id": claim["id"], "claim": claim["claim"], "family": family, "verdict": word})
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class LoopFacts:
    """The linear facts behind the loop readings: spectral radii of the sampled P loops with the tuned gains
    (at the book's period, at the fast reading's, on the damped presliding plant), the critical P gain at the
    book's period and the gain of the gain-margin reading [N/m]."""

    radius_book: float
    radius_fast: float
    radius_damped: float
    fast_period: float
    critical_gain: float
    margin_gain: float
    tuned_gain: float
    damping: float


def loop_facts(config, readings: Readings) -> LoopFacts:
    """:class:`LoopFacts` of the book's P gain (the larger of P's and P+FF's tuned gains counts)."""
    from frictionlib import stability
    from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol
    from frictionlib.book.ch03b_readings.readings import gain_margin_gain, loop_variant
    tuned = config.results.tuned_controllers()
    margin = TuningProtocol.from_config(config).gain_margin
    kp = max(float(tuned[k].proportional_gain) for k in ("P", "P_feedforward"))

    def radius(variant, viscous):
        s = variant.config.setup
        return float(stability.spectral_radius(kp, 0.0, mass=s.plant_mass, viscous=viscous, period=s.control_period,
                                               substeps=s.substeps))

    book = loop_variant(config, tuned, readings.get(readings.ids[0]), margin)
    viscous = float(np.ravel(book.config.friction_model().viscous_coefficient())[0])
    fast = next(loop_variant(config, tuned, r, margin) for r in readings if "period" in r.parameters)
    damped = next(loop_variant(config, tuned, r, margin) for r in readings if "plant" in r.parameters)
    damping = float(damped.config.plant.sigma1 + damped.config.plant.sigma2)
    s = config.setup
    loop = {"mass": s.plant_mass, "viscous": viscous, "period": s.control_period, "substeps": s.substeps}
    return LoopFacts(radius(book, viscous), radius(fast, viscous), radius(damped, damping),
                     fast.config.setup.control_period, gain_margin_gain(1.0, **loop), gain_margin_gain(margin, **loop),
                     kp, damping)


#: what the reader reads for each of the paper's errors
ARTEFACT_NAMES = {"table2.P": "P", "table2.P+FF": "P+FF", "table2.SMC": "SMC", "table3.P+FF": "P+FF with the noise",
                  "table3.SMC": "SMC with the noise", "bl": "SMC with the layer"}


def shapes_table(fx: Forensics) -> pd.DataFrame:
    """The paper's errors as evidence (µm, shapes, 1/s, N/m), the book's shape beside."""
    implied = fx.implied.set_index("artefact")
    book = fx.ours[fx.ours.reading == fx.ours.reading.iloc[0]].set_index("artefact")
    rows = []
    for r in fx.paper.itertuples():
        rows.append({"the paper's error": ARTEFACT_NAMES[r.artefact], "RMS (µm)": r.rms * UM,
                     "max/RMS": r.shape, "nearest mechanism": fx.mechanisms[r.artefact],
                     "λ of e = v_d/λ (1/s)": implied.loc[r.artefact, "lambda_v"],
                     "K_p of e = m a_d/K_p (N/m)": implied.loc[r.artefact, "kp_a"],
                     "the book's max/RMS": book.loc[r.artefact, "shape"]})
    return pd.DataFrame(rows).astype({"the paper's error": object, "nearest mechanism": object})


def consistency_table(fx: Forensics, labels: dict) -> pd.DataFrame:
    """The readings' distances to the paper (:func:`~.forensics.consistency`) as the reader reads them."""
    s = fx.scores
    return pd.DataFrame({"reading": [labels[r] for r in s.reading], "shape distance": s.shape_distance.to_numpy(),
                         "level distance": s.level_distance.to_numpy(), "sum": s.distance.to_numpy()}).astype(
        {"reading": object})


def predictions_table(spec: dict, quantities: dict, readings: Readings, columns: dict, paper_numbers) -> pd.DataFrame:
    """Every claim's verdict under each reading of ``columns`` (header -> reading id), one column each."""
    out = None
    for header, rid in columns.items():
        p = predictions(spec, quantities, readings, rid, paper_numbers)
        if out is None:
            out = pd.DataFrame({"claim": p.claim.to_numpy()})
        out[header] = p.verdict.to_numpy()
    return out.astype(object)


def claim_summaries_table(spec: dict, quantities: dict, readings: Readings, paper_numbers) -> pd.DataFrame:
    """:func:`claim_summaries` as the reader reads it: the family, the claim, the book's verdict, the summary."""
    s = claim_summaries(spec, quantities, readings, paper_numbers)
    text = {c["id"]: c["claim"] for c in claims(spec)}
    return pd.DataFrame({"family": [FAMILY_NAMES[f] for f in s.family], "claim": [text[c] for c in s.claim_id],
                         "the book's reading": s.book.to_numpy(), "across the readings": s.summary.to_numpy()}
                        ).astype(object)


__all__ += ["readings_table", "Forensics", "forensics_numbers", "predictions", "LoopFacts", "loop_facts",
            "ARTEFACT_NAMES", "shapes_table", "consistency_table", "predictions_table", "claim_summaries_table"]
