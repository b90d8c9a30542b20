"""What the paper's own numbers say about its setup: error shapes and levels against the readings.

The *shape* of an error is its maximum over its RMS. A smooth, reference-like
error (a lag proportional to the reference's velocity or acceleration) has the
shape of that derivative; a friction-limited oscillation bursts and a
switching law spikes at the reversals, both with larger shapes. The paper
prints RMS and maximum of every scheme, so it gives one shape per scheme
(:func:`paper_errors`). :func:`reference_shapes` measures the shapes (and
RMS) of the book's references and their derivatives; :func:`implied_gains`
turns the paper's RMS levels into the loop bandwidth (or gain) at which an
error proportional to a reference derivative would have that RMS;
:func:`nearest_mechanism` names the candidate a shape is closest to; and
:func:`consistency` scores each reading's shapes and levels against the
paper's, :func:`most_consistent` naming the best. Shapes and levels are
compared on a log scale (a factor 2 too large counts as much as a factor 2
too small).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib import stats
from frictionlib.references import FilteredRandomParams, filtered_random
from frictionlib.validation import positive

__all__ = ["ARTEFACTS", "DERIVATIVES", "paper_errors", "reading_errors", "reference_shapes", "implied_gains",
           "nearest_mechanism", "consistency", "most_consistent"]

#: the paper's printed errors: artefact -> path into paper_results.json (the disturbed ones are Table 3's)
ARTEFACTS = {"table2.P": ("table2", "P"), "table2.P+FF": ("table2", "P+FF"), "table2.SMC": ("table2", "SMC"),
             "table3.P+FF": ("table3", "P+FF"), "table3.SMC": ("table3", "SMC"),
             "bl": ("figure9", "boundary_layer")}
#: the reference's derivatives whose shapes are candidates
DERIVATIVES = {"x_d": "position", "v_d": "velocity", "a_d": "acceleration"}


def paper_errors(paper) -> pd.DataFrame:
    """The paper's RMS and maximum error of every artefact of :data:`ARTEFACTS` [m] and their shape."""
    rows = []
    for artefact, (table, scheme) in ARTEFACTS.items():
        entry = paper[table][scheme]
        rms, mx = entry["rms_error_mm"] * 1e-3, entry["max_error_mm"] * 1e-3
        rows.append({"artefact": artefact, "rms": rms, "max": mx, "shape": mx / rms})
    return pd.DataFrame(rows)


def reading_errors(runs: pd.DataFrame, readings) -> pd.DataFrame:
    """Per reading and artefact: mean RMS, mean maximum and the shape with its interval, from ``readings_runs.csv``.

    A reading that does not run a family takes the book's runs there (it leaves that family as the book has
    it); ``readings`` gives the order and the book's id (the first). Diverged runs make the artefact's values
    infinite (shape NaN).
    """
    ids = list(readings)
    book = ids[0]
    pick = {"table2.P": ("table2", "P", "noise-free"), "table2.P+FF": ("table2", "P+FF", "noise-free"),
            "table2.SMC": ("table2", "SMC", "noise-free"), "table3.P+FF": ("table3", "P+FF", "disturbed"),
            "table3.SMC": ("table3", "SMC", "disturbed"), "bl": ("bl", "SMC, boundary layer", "noise-free")}
    rows = []
    for rid in ids:
        for artefact, (family, scheme, condition) in pick.items():
            own = runs[(runs.reading == rid) & (runs.family == family)]
            source = own if not own.empty else runs[(runs.reading == book) & (runs.family == family)]
            part = source[(source.scheme == scheme) & (source.condition == condition)]
            if part.empty:
                continue
            row = {"reading": rid, "artefact": artefact, "own": not own.empty, "runs": len(part)}
            if part["diverged"].any():
                row.update(rms=np.inf, max=np.inf, shape=np.nan, shape_low=np.nan, shape_high=np.nan)
            else:
                row.update(rms=part["rms"].mean(), max=part["max"].mean())
                row["shape"], row["shape_low"], row["shape_high"] = stats.interval(part["max"] / part["rms"])
            rows.append(row)
    return pd.DataFrame(rows)


def reference_shapes(params: FilteredRandomParams, seeds, period: float) -> pd.DataFrame:
    """RMS and shape (max/RMS) of the reference and its derivatives after the transient, per seed averaged.

    Columns ``signal`` (a key of :data:`DERIVATIVES`), ``rms`` (SI), ``shape``, ``shape_low``, ``shape_high``.
    """
    ref = filtered_random(params, seeds=list(seeds), period=positive("period", period))
    start = int(np.ceil(params.transient / period - 1e-9))
    rows = []
    for name, attribute in DERIVATIVES.items():
        x = getattr(ref, attribute)[:, start:]
        rms = np.sqrt(np.mean(x ** 2, axis=1))
        shape = np.max(np.abs(x), axis=1) / rms
        low_high = stats.interval(shape)
        rows.append({"signal": name, "rms": float(np.mean(rms)), "shape": low_high[0], "shape_low": low_high[1],
                     "shape_high": low_high[2]})
    return pd.DataFrame(rows)


def implied_gains(paper: pd.DataFrame, reference: pd.DataFrame, mass: float) -> pd.DataFrame:
    """The loop that gives each paper RMS error as a lag proportional to a reference derivative.

    ``e = v_d / lambda``: ``lambda = RMS(v_d) / RMS(e)`` [1/s] (a first-order error dynamics, the SMC's
    ``s = edot + lambda*e``); ``e = a_d / omega^2``: ``omega = sqrt(RMS(a_d) / RMS(e))`` [rad/s], the P gain
    ``Kp = m*omega^2`` [N/m] of a loop whose error is the inertia's ``m*a_d/Kp``.
    """
    mass = positive("mass", mass)
    rms = reference.set_index("signal")["rms"]
    out = paper[["artefact", "rms"]].copy()
    out["lambda_v"] = rms["v_d"] / out["rms"]
    out["omega_a"] = np.sqrt(rms["a_d"] / out["rms"])
    out["kp_a"] = mass * out["omega_a"] ** 2
    return out


def nearest_mechanism(shape: float, candidates: dict) -> str:
    """The candidate (name -> its shape) whose shape is nearest to ``shape`` on a log scale."""
    shape = positive("shape", shape)
    if not candidates:
        raise ValueError("candidates must name at least one mechanism")
    bad = {k: v for k, v in candidates.items() if not (np.isfinite(v) and v > 0)}
    if bad:
        raise ValueError(f"candidate shapes must be positive and finite, got {bad}")
    return min(candidates, key=lambda k: abs(np.log(candidates[k] / shape)))


def consistency(ours: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """How far each reading's shapes and levels are from the paper's (mean |log ratio| over the artefacts).

    ``ours``: columns ``reading, artefact, rms, shape`` (:func:`reading_errors`); ``paper``: columns
    ``artefact, rms, shape`` (:func:`paper_errors`). Only artefacts both hold count. A reading with a diverged
    artefact is infinitely far. Columns: ``reading``, ``shape_distance``, ``level_distance``,
    ``distance`` (their sum), ``artefacts``; in the readings' order.
    """
    for name, frame, cols in (("ours", ours, ("reading", "artefact", "rms", "shape")),
                              ("paper", paper, ("artefact", "rms", "shape"))):
        missing = [c for c in cols if c not in frame.columns]
        if missing:
            raise ValueError(f"{name} lacks the column(s) {missing}")
    theirs = paper.set_index("artefact")
    rows = []
    for rid, part in ours.groupby("reading", sort=False):
        part = part[part.artefact.isin(theirs.index)]
        if part.empty:
            raise ValueError(f"reading {rid!r} shares no artefact with the paper")
        p = theirs.loc[part.artefact]
        with np.errstate(divide="ignore", invalid="ignore"):
            shape = np.abs(np.log(part["shape"].to_numpy() / p["shape"].to_numpy()))
            level = np.abs(np.log(part["rms"].to_numpy() / p["rms"].to_numpy()))
        shape = np.where(np.isfinite(shape), shape, np.inf)
        level = np.where(np.isfinite(level), level, np.inf)
        rows.append({"reading": rid, "shape_distance": float(np.mean(shape)), "level_distance": float(np.mean(level)),
                     "artefacts": len(part)})
    out = pd.DataFrame(rows)
    out["distance"] = out["shape_distance"] + out["level_distance"]
    return out


def most_consistent(scores: pd.DataFrame, by: str = "distance") -> str:
    """The reading with the smallest ``by`` of :func:`consistency` (the first in order on a tie)."""
    if by not in ("distance", "shape_distance", "level_distance"):
        raise ValueError(f"by must be 'distance', 'shape_distance' or 'level_distance', got {by!r}")
    if scores.empty or not np.isfinite(scores[by]).any():
        raise ValueError("no reading has a finite distance")
    return str(scores.loc[scores[by].idxmin(), "reading"])
