"""What the stored study says: shares with intervals, Sobol indices, where a claim holds, the inverse search.

- :func:`setup_table`: one row per setup of the design (its variables, its verdicts, whether each
  claim holds, the inverse search's objective, the tuned gains and where they sit on the grid);
- :func:`shares`: per claim, the share of the design's setups where it holds, where it is undecided
  and where it has no number (no admissible gain, or a diverged loop), with a 95 % interval of the
  first from the design's N independent base rows (each row's d+2 setups averaged; a t interval on
  those N means, :func:`frictionlib.stats.interval`; Wilson's on N when every row agrees);
- :func:`bounds`: per scheme and control period, the share of setups with no admissible gain, tuned at
  the stability bound (the grid's top) and at the grid's low end;
- :func:`sensitivity`: first- and total-order Sobol indices of each claim's 0/1 outcome with bootstrap
  intervals, ``scipy.stats.sobol_indices`` on the Saltelli design (:func:`.space.design`);
- :func:`regions`: where each headline claim holds: its share on a map of the two variables with the
  largest total-order index;
- :func:`inverse_objective` and :func:`inverse_search`: the setup that brings the paper's
  Table 2 and Table 3 numbers (ten of them) closest, by ``scipy.optimize.differential_evolution``
  over the unit cube of the space, every generation evaluated as a batch through the engine.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import scipy.optimize
import scipy.stats

from frictionlib import stats
from frictionlib.stats import CONFIDENCE
from frictionlib.book.ch10_study.claims import Claims, holds, verdicts
from frictionlib.book.ch10_study.evaluate import quantities
from frictionlib.book.paper import as_printed
from frictionlib.book.scorecard import paper_value
from frictionlib.verdicts import UNDECIDED
from frictionlib.book.display import interval_text

__all__ = ["BINS", "TARGETS", "paper_targets", "inverse_objective", "setup_table", "shares", "wilson",
           "bounds", "SOBOL_RESAMPLES", "MIN_MINORITY", "sensitivity", "decisive", "regions", "headline_claims", "resolved_claims", "inverse_search", "VARIABLE_LABELS", "VARIABLE_WORDS",
           "CLAIM_LABELS", "claim_label", "share_table", "inverse_table", "candidates_table", "setup_values_table"]

#: bins of a log variable on a region map (its unit coordinate split evenly)
BINS = 4
#: bootstrap resamples of the Sobol indices (and the seed of their resampling)
SOBOL_RESAMPLES = 999
SOBOL_BOOTSTRAP_SEED = 20261227
#: the Sobol indices of a claim are estimated only when each outcome (holds, does not) occurs in at least this
#: many of the design's 2N independent points (A and B): the estimator divides by the variance of those points,
#: and a rarer outcome gives indices far outside [0, 1] with unbounded intervals
MIN_MINORITY = 8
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


def setup_table(setups, records, claims: Claims, space, targets: dict, rows=None) -> pd.DataFrame:
    """One row per setup: the variables, ``verdict.<id>`` and ``holds.<id>`` per claim, ``objective``, the
    tuned gains ``tuned_<scheme>``, their grid index ``grid_<scheme>`` (-1: no admissible gain) and the
    gain bound, ``row`` the setup's base row in the design (``rows``, one per setup; 0 without)."""
    out = []
    for j, (s, r) in enumerate(zip(setups, records)):
        row = dict(s)
        row.update({f"verdict.{k}": v for k, v in verdicts(r, claims).items()})
        row.update({f"holds.{k}": v for k, v in holds(r, claims).items()})
        row["objective"] = inverse_objective(r, targets)
        t = r["tuned"]
        row["tuned_P"], row["tuned_P+FF"] = t["P"], t["P+FF"]
        row["grid_P"], row["grid_P+FF"] = t["P.grid_index"], t["P+FF.grid_index"]
        row["gain_bound"], row["force_limit"] = t["bound"], r["force_limit"]
        row["row"] = 0 if rows is None else int(rows[j])
        out.append(row)
    return pd.DataFrame(out)


def _share_interval(y: np.ndarray, rows: np.ndarray, confidence: float) -> tuple[float, float]:
    """The interval of the share of ``y`` (0/1) from its base rows' means (see the module docstring)."""
    counts = np.bincount(rows)
    means = np.bincount(rows, weights=y)[counts > 0] / counts[counts > 0]
    if means.size < 2 or np.ptp(means) == 0:
        return wilson(int(round(means.mean() * means.size)), means.size, confidence)
    _, low, high = stats.interval(means, confidence)
    return max(0.0, low), min(1.0, high)


def shares(table: pd.DataFrame, claims: Claims, confidence: float = CONFIDENCE) -> pd.DataFrame:
    """Per claim: ``claim, n, holds, share, low, high`` (the interval of the module docstring), ``undecided``
    (the share of setups whose interval straddles the claim's boundary, :data:`frictionlib.verdicts.UNDECIDED`)
    and ``no_number`` (the share with no number: no admissible gain, or a diverged loop)."""
    out = []
    rows = table["row"].to_numpy(dtype=int)
    for c in claims.claims:
        y = table[f"holds.{c['id']}"].astype(bool).to_numpy()
        k, n = int(y.sum()), int(y.size)
        low, high = _share_interval(y.astype(float), rows, confidence)
        verdict = table[f"verdict.{c['id']}"].fillna("")
        out.append({"claim": c["id"], "n": n, "holds": k, "share": k / n, "low": min(low, k / n),
                    "high": max(high, k / n), "undecided": float((verdict == UNDECIDED).mean()),
                    "no_number": float((verdict == "").mean())})
    return pd.DataFrame(out)


def wilson(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson interval ``(low, high)`` of a binomial share ``k / n`` (``scipy.stats.binomtest``)."""
    ci = scipy.stats.binomtest(int(k), int(n)).proportion_ci(confidence, method="wilson")
    return float(ci.low), float(ci.high)


def bounds(table: pd.DataFrame, points: int) -> pd.DataFrame:
    """Per scheme (P, P+FF) and control period (and ``all``): ``n``, the shares ``no_gain`` (no admissible
    gain), ``at_bound`` (tuned at the grid's top, the stability bound) and ``at_low_end`` (the grid's lowest
    gain); ``points``: the grid's gains."""
    out = []
    cells = [("all", table)] + [(p, g) for p, g in table.groupby("control_period", sort=True)]
    for scheme in ("P", "P+FF"):
        for period, g in cells:
            k = g[f"grid_{scheme}"].to_numpy(dtype=int)
            out.append({"scheme": scheme, "control_period": period, "n": int(k.size),
                        "no_gain": float(np.mean(k < 0)), "at_bound": float(np.mean(k == points - 1)),
                        "at_low_end": float(np.mean(k == 0))})
    return pd.DataFrame(out)


def sensitivity(table: pd.DataFrame, claims: Claims, space, design, confidence: float = CONFIDENCE) -> pd.DataFrame:
    """First- and total-order Sobol indices of each claim's 0/1 outcome on the Saltelli ``design``
    (``table``: its setups in order), with bootstrap intervals (``scipy.stats.sobol_indices`` and its
    ``bootstrap``, BCa, :data:`SOBOL_RESAMPLES`, seeded). One row per claim and variable:
    ``claim, variable, first, first_low, first_high, total, total_low, total_high`` (NaN where one of the
    claim's outcomes occurs in fewer than :data:`MIN_MINORITY` of the 2N independent points)."""
    out = []
    for c in claims.claims:
        y = table[f"holds.{c['id']}"].to_numpy(dtype=float)
        nan = np.full(space.dimension, np.nan)
        first = first_lo = first_hi = total = total_lo = total_hi = nan
        f_A, f_B, f_AB = design.block(y, f"holds.{c['id']}")
        independent = np.concatenate([f_A.ravel(), f_B.ravel()])
        if min(independent.sum(), independent.size - independent.sum()) >= MIN_MINORITY:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = scipy.stats.sobol_indices(func={"f_A": f_A, "f_B": f_B, "f_AB": f_AB}, n=design.base)
                state = np.random.get_state()       # scipy's bootstrap here draws from numpy's global generator
                np.random.seed(SOBOL_BOOTSTRAP_SEED)
                try:
                    boot = result.bootstrap(confidence_level=confidence, n_resamples=SOBOL_RESAMPLES)
                finally:
                    np.random.set_state(state)
            first, total = np.ravel(result.first_order), np.ravel(result.total_order)
            first_lo, first_hi = (np.ravel(x) for x in boot.first_order.confidence_interval)
            total_lo, total_hi = (np.ravel(x) for x in boot.total_order.confidence_interval)
        for i, name in enumerate(space.names):
            out.append({"claim": c["id"], "variable": name, "first": first[i], "first_low": first_lo[i],
                        "first_high": first_hi[i], "total": total[i], "total_low": total_lo[i],
                        "total_high": total_hi[i]})
    return pd.DataFrame(out)


def decisive(sens: pd.DataFrame, claim_id: str, count: int = 2, order: str = "total") -> list[str]:
    """The ``count`` variables with the largest ``order`` (``first`` or ``total``) index for a claim."""
    rows = sens[sens["claim"] == claim_id].set_index("variable")[order].astype(float).fillna(-1.0)
    return list(rows.sort_values(ascending=False, kind="stable").index[:count])


def headline_claims(claims: Claims) -> list[str]:
    """The paper's comparative conclusions among the study's claims (``conclusion: true`` in the claims file)."""
    return [c["id"] for c in claims.claims if c.get("conclusion")]


def resolved_claims(sens: pd.DataFrame) -> list[str]:
    """The claims whose Sobol indices were estimated (:data:`MIN_MINORITY`), in the table's order."""
    return list(dict.fromkeys(sens.dropna(subset=["total"])["claim"]))


def _cells(space, table: pd.DataFrame, name: str):
    """Each setup's cell on a variable (an index) and the cells' labels ``(low, high)`` or the value."""
    v = space.variable(name)
    if v.kind == "log":
        u = np.array([v.position(x) for x in table[name]])
        cell = np.minimum((u * BINS).astype(int), BINS - 1)
        edges = [v.value(i / BINS) for i in range(BINS + 1)]
        return cell, [(edges[i], edges[i + 1]) for i in range(BINS)]
    values = [x if v.kind == "choice" else float(x) for x in v.values]
    lookup = {str(x): i for i, x in enumerate(values)}
    return np.array([lookup[str(x if v.kind == "choice" else float(x))] for x in table[name]]), values


def regions(table: pd.DataFrame, sens: pd.DataFrame, space, claim_ids) -> pd.DataFrame:
    """Where each claim of ``claim_ids`` holds: per cell of the two variables with the largest total-order
    index (:func:`decisive`), ``claim, x, y, x_cell, y_cell, x_label, y_label, n, share``."""
    out = []
    for cid in claim_ids:
        x, y = decisive(sens, cid, 2, "total")
        cx, lx = _cells(space, table, x)
        cy, ly = _cells(space, table, y)
        held = table[f"holds.{cid}"].astype(bool).to_numpy()
        for i in range(len(lx)):
            for j in range(len(ly)):
                inside = (cx == i) & (cy == j)
                out.append({"claim": cid, "x": x, "y": y, "x_cell": i, "y_cell": j, "x_label": str(lx[i]),
                            "y_label": str(ly[j]), "n": int(inside.sum()),
                            "share": float(held[inside].mean()) if inside.any() else np.nan})
    return pd.DataFrame(out, columns=["claim", "x", "y", "x_cell", "y_cell", "x_label", "y_label", "n", "share"])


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
    (GMS plant, bounded gains tuned on a grid, short records) beside the scorecard's (asperity plant, the
    book's tuning and records), whether they differ, and the shares of setups where the claim reproduces,
    where it is undecided and where it has no number [%] (with the interval of the first).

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
        "No number (%)": 100 * share["no_number"].to_numpy(),
    })


def inverse_table(inverse: dict, study_record: dict) -> pd.DataFrame:
    """The ten numbers of the best re-evaluated candidate: the paper's (mm), on the study's protocol
    (``study_record``: its record in the study's store) and on the full protocol, and the last over the paper's."""
    best = inverse["candidates"][inverse["best_full"]]
    q = quantities(study_record)
    rows = []
    for n in best["numbers_full"]:
        table, scheme, measure = n["quantity"].split(".")
        rows.append({"Paper's": "Table 2" if table == "table2" else "Table 3", "Scheme": scheme,
                     "Error": "RMS" if measure == "rms" else "maximum", "Paper (mm)": as_printed(n["paper_m"], None, si=True),
                     "Study protocol (mm)": q[n["quantity"]][0] * 1e3, "Full protocol (mm)": n["ours_m"] * 1e3,
                     "Full / paper": n["ours_m"] / n["paper_m"]})
    return pd.DataFrame(rows).astype({"Paper (mm)": object})


def candidates_table(inverse: dict) -> pd.DataFrame:
    """The inverse search's top candidates: the objective on the study's protocol, on each seed set and its
    spread, and on the full protocol (largest relative misses, %)."""
    rows = []
    for j, c in enumerate(inverse["candidates"]):
        rows.append({"Candidate": j + 1, "Study protocol (%)": 100 * c["objective"],
                     "Other seed sets (%)": ", ".join(f"{100 * o:.3g}" for o in c["objective_seed_sets"][1:]),
                     "Spread (%)": 100 * c["spread"], "Full protocol (%)": 100 * c["objective_full"]})
    return pd.DataFrame(rows)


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
