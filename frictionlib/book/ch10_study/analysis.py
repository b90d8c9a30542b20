"""What the stored study says: shares with intervals, variance-based sensitivity, the inverse search.

- :func:`setup_table`: one row per setup (its variables, its verdicts, whether each claim holds,
  the inverse search's objective);
- :func:`shares`: per claim, the share of the sampled setups where it holds, with the 95 %
  Wilson interval of a binomial share (``scipy.stats.binomtest``);
- :func:`sensitivity`: first-order Sobol indices ``S_i = Var(E[Y | X_i]) / Var(Y)`` of each claim's
  0/1 outcome, estimated from the sampled points themselves (the given-data estimator: the
  conditional means over 8 equal-width bins of the variable's Sobol coordinate, or over its
  categories), with the bias of that estimator under independence, ``(bins - 1)/(n - 1)``,
  removed. No second, Saltelli-type design is run, so total-effect indices are not estimated;
- :func:`inverse_objective` and :func:`inverse_search`: the setup that brings the paper's
  Table 2 and Table 3 numbers (ten of them) closest, by ``scipy.optimize.differential_evolution``
  over the unit cube of the space, every generation evaluated as a batch through the engine.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import scipy.optimize
import scipy.stats

from frictionlib.stats import CONFIDENCE
from frictionlib.book.ch10_study.claims import Claims, holds, verdicts
from frictionlib.book.ch10_study.evaluate import quantities
from frictionlib.book.paper import as_printed
from frictionlib.book.scorecard import paper_value
from frictionlib.verdicts import UNDECIDED
from frictionlib.book.display import interval_text

__all__ = ["BINS", "TARGETS", "paper_targets", "inverse_objective", "setup_table", "shares", "wilson",
           "first_order", "sensitivity", "decisive", "inverse_search", "VARIABLE_LABELS", "VARIABLE_WORDS",
           "CLAIM_LABELS", "claim_label", "share_table", "inverse_table", "setup_values_table"]

BINS = 8
#: the paper's numbers the inverse search matches: (our quantity, path in paper_results.json), in mm there
TARGETS = (("table2.P.rms", "table2.P.rms_error_mm"), ("table2.P.max", "table2.P.max_error_mm"),
           ("table2.P+FF.rms", "table2.P+FF.rms_error_mm"), ("table2.P+FF.max", "table2.P+FF.max_error_mm"),
           ("table2.SMC.rms", "table2.SMC.rms_error_mm"), ("table2.SMC.max", "table2.SMC.max_error_mm"),
           ("table3.P+FF.rms", "table3.P+FF.rms_error_mm"), ("table3.P+FF.max", "table3.P+FF.max_error_mm"),
           ("table3.SMC.rms", "table3.SMC.rms_error_mm"), ("table3.SMC.max", "table3.SMC.max_error_mm"))


def paper_targets(paper: dict) -> dict:
    """The paper's ten numbers of :data:`TARGETS` in metres, by our quantity's name."""
    return {q: paper_value(paper, path) * 1e-3 for q, path in TARGETS}


def inverse_objective(record: dict, targets: dict) -> float:
    """The largest relative miss ``max |ours/paper - 1|`` over the ten numbers (inf if a loop diverged)."""
    q = quantities(record)
    misses = [abs(q[name][0] / value - 1.0) for name, value in targets.items()]
    return float(max(misses)) if all(math.isfinite(m) for m in misses) else math.inf


def setup_table(setups, records, claims: Claims, space, targets: dict) -> pd.DataFrame:
    """One row per setup: the variables, ``verdict.<id>`` and ``holds.<id>`` per claim, ``objective``."""
    rows = []
    for s, r in zip(setups, records):
        row = dict(s)
        row.update({f"verdict.{k}": v for k, v in verdicts(r, claims).items()})
        row.update({f"holds.{k}": v for k, v in holds(r, claims).items()})
        row["objective"] = inverse_objective(r, targets)
        row["tuned_P"], row["tuned_P+FF"] = r["tuned"]["P"], r["tuned"]["P+FF"]
        rows.append(row)
    return pd.DataFrame(rows)


def shares(table: pd.DataFrame, claims: Claims, confidence: float = CONFIDENCE) -> pd.DataFrame:
    """Per claim: ``claim, n, holds, share, low, high`` (Wilson interval) and ``undecided``, the share of
    setups whose interval straddles the claim's boundary (:data:`frictionlib.verdicts.UNDECIDED`)."""
    rows = []
    for c in claims.claims:
        y = table[f"holds.{c['id']}"].astype(bool)
        k, n = int(y.sum()), int(y.size)
        low, high = wilson(k, n, confidence)
        undecided = float((table[f"verdict.{c['id']}"] == UNDECIDED).mean())
        rows.append({"claim": c["id"], "n": n, "holds": k, "share": k / n, "low": low, "high": high,
                     "undecided": undecided})
    return pd.DataFrame(rows)


def wilson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson interval ``(low, high)`` of a binomial share ``k / n`` (``scipy.stats.binomtest``)."""
    ci = scipy.stats.binomtest(int(k), int(n)).proportion_ci(confidence, method="wilson")
    return float(ci.low), float(ci.high)


def _groups(space, table: pd.DataFrame, name: str) -> np.ndarray:
    v = space.variable(name)
    if v.kind == "log":
        u = np.array([v.position(x) for x in table[name]])
        return np.minimum((u * BINS).astype(int), BINS - 1)
    return np.array([v.values.index(x) for x in table[name]])


def first_order(y: np.ndarray, groups: np.ndarray) -> float:
    """The bias-corrected first-order index of ``y`` on a grouping (NaN if ``y`` is constant)."""
    y = np.asarray(y, dtype=float)
    total = np.var(y)
    if total == 0:
        return math.nan
    labels = np.unique(groups)
    means = np.array([y[groups == g].mean() for g in labels])
    weights = np.array([np.mean(groups == g) for g in labels])
    raw = float(np.sum(weights * (means - y.mean()) ** 2) / total)
    bias = (labels.size - 1) / (y.size - 1)
    if bias >= 1.0:
        return math.nan
    return max(0.0, (raw - bias) / (1.0 - bias))


def sensitivity(table: pd.DataFrame, claims: Claims, space) -> pd.DataFrame:
    """First-order indices, one row per claim, one column per variable (NaN where the claim never varies)."""
    groups = {name: _groups(space, table, name) for name in space.names}
    rows = []
    for c in claims.claims:
        y = table[f"holds.{c['id']}"].to_numpy(dtype=float)
        rows.append({"claim": c["id"], **{name: first_order(y, g) for name, g in groups.items()}})
    return pd.DataFrame(rows)


def decisive(sens: pd.DataFrame, claim_id: str, count: int = 2) -> list[str]:
    """The ``count`` variables with the largest first-order index for a claim."""
    row = sens.set_index("claim").loc[claim_id].astype(float).fillna(-1.0)
    return list(row.sort_values(ascending=False).index[:count])


def inverse_search(space, evaluate_many, targets: dict, start_points: np.ndarray, settings: dict):
    """``differential_evolution`` over the unit cube, starting from ``start_points`` (P, d).

    ``evaluate_many(setups) -> records`` evaluates one generation as a batch (the engine, with the
    store). Returns ``(result, evaluated)``: scipy's result and every ``(setup, objective)`` it tried.
    """
    evaluated = []

    def objective(x):
        points = np.atleast_2d(np.asarray(x).T)           # vectorised: x is (d, S)
        setups = [space.setup(p) for p in points]
        values = [inverse_objective(r, targets) for r in evaluate_many(setups)]
        evaluated.extend(zip(setups, values))
        return np.array([min(v, 1e6) for v in values])

    result = scipy.optimize.differential_evolution(
        objective, bounds=[(0.0, 1.0)] * space.dimension, init=start_points, maxiter=int(settings["maxiter"]),
        seed=int(settings["seed"]), vectorized=True, updating="deferred", polish=False, tol=0.0)
    return result, evaluated


# ---------------------------------------------------------------------------------------------
# what the reader reads

#: each variable as the reader reads it (symbol or words, display unit, the factor from SI to it)
VARIABLE_LABELS = {
    "control_period": ("$T$ (ms)", 1e3), "mass": ("$m$ (kg)", 1.0),
    "reference_amplitude": ("reference RMS (mm)", 1e3), "reference_cutoff": ("reference cutoff (Hz)", 1.0),
    "bandwidth_period": (r"$\lambda T$", 1.0), "reaching_rate": (r"$\eta$ (m/s²)", 1.0),
    "feedforward_model": ("feedforward model", None), "noise_fraction": ("noise level (fraction)", 1.0),
    "noise_bandwidth": ("noise bandwidth (Hz)", 1.0), "v1_factor": ("$v_1$ factor", 1.0),
    "friction_level": ("friction level factor", 1.0), "presliding_stiffness": ("stiffness factor", 1.0),
    "viscous": ("viscous factor", 1.0)}

#: each variable in words, for prose (no math: a glued text is not typeset)
VARIABLE_WORDS = {
    "control_period": "the sampling period", "mass": "the mass", "reference_amplitude": "the reference's amplitude",
    "reference_cutoff": "the reference's cutoff", "bandwidth_period": "the product λT",
    "reaching_rate": "the reaching rate η", "feedforward_model": "the feedforward's model",
    "noise_fraction": "the noise level", "noise_bandwidth": "the noise bandwidth",
    "v1_factor": "the factor on the v₁ design", "friction_level": "the friction level",
    "presliding_stiffness": "the presliding stiffness", "viscous": "the viscous term"}

#: each claim in a few words (the scorecard's id -> label)
CLAIM_LABELS = {
    "fig7": "F7 · P error the largest", "t2_p_rms": "T2 · P RMS", "t2_p_max": "T2 · P max",
    "t2_ff_rms": "T2 · P+FF RMS", "t2_ff_max": "T2 · P+FF max", "t2_smc_rms": "T2 · SMC RMS",
    "t2_smc_max": "T2 · SMC max", "t2_p_worst": "T2 · P the worst",
    "t2_ff_equal": "T2 · P+FF as good as SMC", "fig8": "F8 · P+FF grows more", "t3_ff": "T3 · P+FF noise factor",
    "t3_smc": "T3 · SMC noise factor", "smc_robust": "T3 · SMC robust, P+FF not",
    "fig9": "F9 · layer removes chattering", "bl_rms": "F9 · layer RMS", "bl_max": "F9 · layer max",
    "bl_costs": "F9 · layer costs RMS", "bl_costs_max": "F9 · layer costs max",
    "t2_p_ratio": "T2 · P over SMC", "t2_smc_better": "T2 · SMC better than P+FF",
    "t3_ff_sensitive": "T3 · P+FF very sensitive", "t3_ff_max_ratio": "T3 · P+FF max noise factor",
    "t3_ff_rms": "T3 · P+FF RMS", "t3_ff_max": "T3 · P+FF max", "t3_smc_rms": "T3 · SMC RMS",
    "t3_smc_max": "T3 · SMC max", "bl_rms_ratio": "F9 · layer RMS factor", "bl_max_ratio": "F9 · layer max factor"}


def claim_label(claim_id: str) -> str:
    return CLAIM_LABELS.get(claim_id, claim_id)


def share_table(share: pd.DataFrame, book: pd.DataFrame, claims: Claims, scorecard_verdicts: dict) -> pd.DataFrame:
    """The chapter's table of shares: per claim, the verdict at the book's point under the study's protocol
    (GMS plant, grid-tuned gains, short records) beside the scorecard's (asperity plant, the book's tuning
    and records), whether they differ, and the shares of setups where the claim reproduces and where it is
    undecided [%] (with the interval of the first).

    ``scorecard_verdicts``: ``{claim id: verdict}`` from :func:`frictionlib.book.scorecard.build`.
    """
    missing = [c for c in share["claim"] if c not in scorecard_verdicts]
    if missing:
        raise KeyError(f"scorecard_verdicts has no verdict for claim(s) {missing}")
    study_words = [book[f"verdict.{c}"].iloc[0] or "no number" for c in share["claim"]]
    card_words = [scorecard_verdicts[c] for c in share["claim"]]
    return pd.DataFrame({
        "Claim": [claim_label(c) for c in share["claim"]],
        "Book's point, study protocol": study_words,
        "Scorecard (asperity plant)": card_words,
        "Same": ["yes" if a == b else "no" for a, b in zip(study_words, card_words)],
        "Setups where it reproduces (%)": [interval_text(100 * s, 100 * min(lo, s), 100 * max(hi, s))
                                           for s, lo, hi in zip(share["share"], share["low"], share["high"])],
        "Undecided (%)": 100 * share["undecided"].to_numpy(),
    })


def inverse_table(inverse: dict) -> pd.DataFrame:
    """The ten numbers of the inverse search's best setup beside the paper's (mm, as the paper prints them)
    and their ratio."""
    rows = []
    for n in inverse["numbers"]:
        table, scheme, measure = n["quantity"].split(".")
        rows.append({"Paper's": "Table 2" if table == "table2" else "Table 3", "Scheme": scheme,
                     "Error": "RMS" if measure == "rms" else "maximum", "Paper (mm)": as_printed(n["paper_m"], None, si=True),
                     "Best setup (mm)": n["ours_m"] * 1e3, "Ratio": n["ours_m"] / n["paper_m"]})
    return pd.DataFrame(rows).astype({"Paper (mm)": object})


def setup_values_table(space, setups: dict) -> pd.DataFrame:
    """Named setups side by side (``{column title: setup}``) in display units, one row per variable."""
    rows = []
    for v in space.variables:
        label, factor = VARIABLE_LABELS[v.name]
        row = {"Variable": label}
        for title, s in setups.items():
            row[title] = s[v.name] if factor is None else s[v.name] * factor
        low, high = (v.low, v.high) if v.kind == "log" else (None, None)
        row["Range"] = (f"{low * factor:.4g} – {high * factor:.4g}" if low is not None else
                        ", ".join(f"{x * factor:.4g}" if factor else str(x) for x in v.values))
        rows.append(row)
    return pd.DataFrame(rows)
