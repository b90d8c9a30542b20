"""The numbers chapter 10's prose quotes, from the stored study and its validation.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage; words where the prose pastes
a name: a claim's label, a variable in words). The chapter owns the glue names,
applies the display units and words the verdicts; nothing here knows either.
Nothing is computed afresh: everything is read from the study folder
(:class:`.report.StoredStudy`, :class:`.validation.StoredValidation`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.book.ch10_study.analysis import TARGETS, VARIABLE_WORDS, claim_label, decisive, inverse_objective, paper_targets
from frictionlib.book.ch10_study.validation import PAIRS
from frictionlib.book.scorecard_page import AGREEMENT_FLAG

__all__ = ["verdict_differences", "StudySize", "study_size", "BookGains", "book_gains", "GainBounds", "gain_bounds",
           "ClaimShare", "claim_shares", "Decisive", "FLAG_BELOW", "INTERACTION_MARGIN",
           "decisive_variables", "StudyReach", "study_reach", "InverseNumbers", "inverse_numbers",
           "ValidationRun", "validation_run", "Agreement", "agreements"]


@dataclass(frozen=True)
class StudySize:
    """What the study samples and how it evaluates a setup.

    Attributes
    ----------
    setups, base, variables, claims : int
        The setups of the design (``base`` x (variables + 2)), its base sample N, the setup
        variables, the claims judged.
    duration, transient : float
        Each run's duration and the transient left out of its errors [s].
    evaluation_seeds, tuning_seeds : int
        The references each setup is evaluated and tuned on.
    grid_points : int
        The gains of a tuning grid.
    grid_ratio : float
        The ratio of neighbouring gains of the grid.
    gain_margin : float
        The gain margin the linear loop must keep at a tuned gain (a factor).
    actuator_factor : float
        The actuator limit over the largest force the reference demands (a factor).
    layer_thickness : float
        The boundary layer the study's layered SMC keeps [m].
    feedforward_perturbation : float
        The perturbation of the feedforward's model (a fraction).
    """

    setups: int
    base: int
    variables: int
    claims: int
    duration: float
    transient: float
    evaluation_seeds: int
    tuning_seeds: int
    grid_points: int
    grid_ratio: float
    gain_margin: float
    actuator_factor: float
    layer_thickness: float
    feedforward_perturbation: float


def study_size(study) -> StudySize:
    """The :class:`StudySize` of a :class:`.report.StoredStudy`."""
    s = study.space.settings
    g = s["gain_bound"]
    return StudySize(setups=study.manifest["n_setups"], base=study.manifest["sobol_base"],
                     variables=study.space.dimension, claims=len(study.claims.claims), duration=s["duration"],
                     transient=s["transient"], evaluation_seeds=len(s["evaluation_seeds"]),
                     tuning_seeds=len(s["tuning_seeds"]), grid_points=int(g["points"]), grid_ratio=float(g["ratio"]),
                     gain_margin=float(g["gain_margin"]), actuator_factor=float(s["actuator"]["factor"]),
                     layer_thickness=study.base.layer_thickness,
                     feedforward_perturbation=s["feedforward_perturbation"])


@dataclass(frozen=True)
class BookGains:
    """The P and P+FF gains the study's tuning gives the book's setup, beside chapter 3's [N/m].

    Attributes
    ----------
    p, ff : float
        The study's gains at the book's setup (NaN: no admissible gain).
    bound : float
        The largest admissible gain there (the linear loop's margin).
    ch3_p, ch3_ff : float
        Chapter 3's tuned gains.
    ch3_p_over_bound, ch3_ff_over_bound : float
        Chapter 3's gains over the study's bound.
    """

    p: float
    ff: float
    bound: float
    ch3_p: float
    ch3_ff: float
    ch3_p_over_bound: float
    ch3_ff_over_bound: float


def book_gains(study, tuned: dict) -> BookGains:
    """The :class:`BookGains` of the stored study and chapter 3's tuned sets ``tuned``
    (``P`` and ``P_feedforward``, each with a ``proportional_gain``)."""
    record = study.book_record["tuned"]
    ch3_p, ch3_ff = tuned["P"].proportional_gain, tuned["P_feedforward"].proportional_gain
    bound = record["bound"]
    return BookGains(p=record["P"], ff=record["P+FF"], bound=bound, ch3_p=ch3_p, ch3_ff=ch3_ff,
                     ch3_p_over_bound=ch3_p / bound, ch3_ff_over_bound=ch3_ff / bound)


@dataclass(frozen=True)
class GainBounds:
    """Where the tuned gains sit, over the design's setups (fractions).

    Attributes
    ----------
    no_gain_p, no_gain_ff : float
        No admissible gain for P, for P+FF.
    at_bound_p, at_bound_ff : float
        Tuned at the stability bound (the grid's top).
    at_low_p, at_low_ff : float
        Tuned at the grid's lowest gain.
    no_gain_ff_worst : float
        The largest share without an admissible P+FF gain in one control period;
        ``no_gain_ff_worst_period`` that period [s].
    """

    no_gain_p: float
    no_gain_ff: float
    at_bound_p: float
    at_bound_ff: float
    at_low_p: float
    at_low_ff: float
    no_gain_ff_worst: float
    no_gain_ff_worst_period: float


def gain_bounds(study) -> GainBounds:
    """The :class:`GainBounds` of the stored study's ``bounds.csv``."""
    b = study.bounds
    everywhere = b[b["control_period"].astype(str) == "all"].set_index("scheme")
    cells = b[b["control_period"].astype(str) != "all"]
    ff = cells[cells["scheme"] == "P+FF"].sort_values("no_gain", ascending=False, kind="stable").iloc[0]
    return GainBounds(no_gain_p=float(everywhere.loc["P", "no_gain"]), no_gain_ff=float(everywhere.loc["P+FF", "no_gain"]),
                      at_bound_p=float(everywhere.loc["P", "at_bound"]),
                      at_bound_ff=float(everywhere.loc["P+FF", "at_bound"]),
                      at_low_p=float(everywhere.loc["P", "at_low_end"]), at_low_ff=float(everywhere.loc["P+FF", "at_low_end"]),
                      no_gain_ff_worst=float(ff["no_gain"]), no_gain_ff_worst_period=float(ff["control_period"]))


@dataclass(frozen=True)
class ClaimShare:
    """One claim over the plausible setups.

    Attributes
    ----------
    share, low, high : float
        The share of the setups in which it holds, with its confidence interval (fractions).
    book_verdict : str
        Its verdict at the book's setup (empty when the book's setup gives no number).
    undecided : float
        The share of setups where its verdict is undecided.
    no_number : float
        The share of setups where it has no number (no admissible gain, or a diverged loop).
    """

    share: float
    low: float
    high: float
    book_verdict: str
    undecided: float
    no_number: float


def claim_shares(study) -> dict:
    """``{claim id: ClaimShare}`` for every claim of the study, in the study's order."""
    share = study.shares.set_index("claim")
    return {c: ClaimShare(share=share.loc[c, "share"], low=share.loc[c, "low"], high=share.loc[c, "high"],
                          book_verdict=study.book[f"verdict.{c}"].iloc[0], undecided=share.loc[c, "undecided"],
                          no_number=share.loc[c, "no_number"])
            for c in study.claims.ids}


def verdict_differences(study, scorecard_verdicts: dict) -> tuple[str, ...]:
    """The claims whose verdict at the book's point under the study's protocol differs from the scorecard's."""
    return tuple(c for c in study.claims.ids
                 if (study.book[f"verdict.{c}"].iloc[0] or "no number") != scorecard_verdicts[c])


@dataclass(frozen=True)
class Decisive:
    """The two variables with the largest total-order Sobol index for one claim.

    Attributes
    ----------
    first, second : str
        The variables in words (:data:`.analysis.VARIABLE_WORDS`).
    total, total_low, total_high : float
        The first variable's total-order index and its bootstrap interval.
    total2 : float
        The second variable's total-order index.
    first_order : float
        The first variable's first-order index (alone, without its interactions).
    """

    first: str
    second: str
    total: float
    total_low: float
    total_high: float
    total2: float
    first_order: float


def decisive_variables(study, claim: str) -> Decisive:
    """The :class:`Decisive` variables of ``claim`` (a claim id of the study)."""
    first, second = decisive(study.sensitivity, claim, 2, "total")
    rows = study.sensitivity[study.sensitivity["claim"] == claim].set_index("variable")
    return Decisive(first=VARIABLE_WORDS[first], second=VARIABLE_WORDS[second],
                    total=float(rows.loc[first, "total"]), total_low=float(rows.loc[first, "total_low"]),
                    total_high=float(rows.loc[first, "total_high"]), total2=float(rows.loc[second, "total"]),
                    first_order=float(rows.loc[first, "first"]))


@dataclass(frozen=True)
class StudyReach:
    """How much of the space the study's numbers cover.

    Attributes
    ----------
    no_number : float
        The fraction of the setups whose objective is not finite (no admissible gain or a diverged run).
    table2_within : int
        The design's setups that reproduce the paper's Table 2 within the inverse search's tolerance.
    table2_best_miss : float
        The smallest miss of Table 2 of a design setup (the inverse objective, a fraction).
    max_total, max_first : float
        The largest total-order and first-order index of any claim and variable.
    max_total_claim : str
        The claim of the largest total-order index (its label); ``max_total_variable``: that variable in words.
    interaction_claims : int
        The claims whose largest total-order index exceeds their largest first-order index by more than
        :data:`INTERACTION_MARGIN` (interactions matter).
    varying_claims : int
        The claims whose outcome varies over the design (the others have no indices).
    """

    no_number: float
    table2_within: int
    table2_best_miss: float
    max_total: float
    max_first: float
    max_total_claim: str
    max_total_variable: str
    interaction_claims: int
    varying_claims: int


#: a claim's interactions matter when its largest total-order index exceeds its largest first-order one by more
INTERACTION_MARGIN = 0.1


def study_reach(config, study) -> StudyReach:
    """The :class:`StudyReach` of the stored study (``config`` gives the paper's numbers)."""
    n = study.manifest["n_setups"]
    diverged = int(np.sum(~np.isfinite(study.table["objective"].to_numpy(dtype=float))))
    targets = paper_targets(config.paper)
    table2 = {q: targets[q] for q, _ in TARGETS[:6]}
    misses = [inverse_objective(study.record(k), table2) for k in study.manifest["keys"]]
    sens = study.sensitivity.dropna(subset=["total"])
    top = sens.sort_values("total", ascending=False, kind="stable").iloc[0]
    by_claim = sens.groupby("claim", sort=False)
    gap = by_claim["total"].max() - by_claim["first"].max()
    return StudyReach(no_number=diverged / n,
                      table2_within=int(np.sum(np.asarray(misses) <= study.inverse["tolerance"])),
                      table2_best_miss=float(np.min(misses)), max_total=float(top["total"]),
                      max_first=float(sens["first"].max()), max_total_claim=claim_label(str(top["claim"])),
                      max_total_variable=VARIABLE_WORDS[str(top["variable"])],
                      interaction_claims=int((gap > INTERACTION_MARGIN).sum()), varying_claims=int(by_claim.ngroups))


@dataclass(frozen=True)
class InverseNumbers:
    """The inverse search for a setup that reproduces the paper's numbers, and its re-evaluation.

    Attributes
    ----------
    evaluations, generations, population : int
        The setups it evaluated, its generations, its population.
    sampled_miss, search_miss : float
        The objective (largest relative miss of the ten numbers) of the best design setup and of the best
        setup the search found, on the study's protocol.
    sampled_within : int
        The design's setups within the tolerance.
    tolerance : float
        The miss below which a setup reproduces the paper (a fraction).
    candidates : int
        The top candidates re-evaluated.
    largest_spread : float
        The largest spread of a candidate's objective over the seed sets.
    seed_sets : int
        The seed sets of that spread (the study's and the others).
    full_miss : float
        The smallest objective of a candidate on the full protocol; ``full_within``: the candidates within
        the tolerance there.
    full_duration : float
        The full protocol's record [s]; ``full_references``, ``full_tuning_seeds`` its references and tuning seeds.
    worst_table, worst_scheme, worst_measure : str
        The number the best re-evaluated candidate misses most (``"table2"`` or ``"table3"``, the scheme,
        ``"rms"`` or ``"max"``); ``worst_ratio``: ours over the paper's there.
    """

    evaluations: int
    generations: int
    population: int
    sampled_miss: float
    search_miss: float
    sampled_within: int
    tolerance: float
    candidates: int
    largest_spread: float
    seed_sets: int
    full_miss: float
    full_within: int
    full_duration: float
    full_references: int
    full_tuning_seeds: int
    worst_table: str
    worst_scheme: str
    worst_measure: str
    worst_ratio: float


def inverse_numbers(study) -> InverseNumbers:
    """The :class:`InverseNumbers` of the stored study's ``inverse.json``."""
    inv = study.inverse
    cands = inv["candidates"]
    best = cands[inv["best_full"]]
    finite = [n for n in best["numbers_full"] if np.isfinite(n["ours_m"])]
    worst = max(finite or best["numbers_full"], key=lambda n: abs(n["ours_m"] / n["paper_m"] - 1))
    table, scheme, measure = worst["quantity"].split(".")
    spreads = [c["spread"] for c in cands if np.isfinite(c["spread"])]
    protocol = inv["protocol"]
    return InverseNumbers(evaluations=inv["evaluations"], generations=inv["generations"],
                          population=inv["population"], sampled_miss=inv["best_sampled_objective"],
                          search_miss=inv["best_search_objective"], sampled_within=inv["sampled_within_tolerance"],
                          tolerance=inv["tolerance"], candidates=len(cands),
                          largest_spread=float(max(spreads)) if spreads else float("nan"),
                          seed_sets=len(cands[0]["objective_seed_sets"]), full_miss=best["objective_full"],
                          full_within=int(sum(c["within_tolerance_full"] for c in cands)),
                          full_duration=protocol["duration"], full_references=len(protocol["evaluation_seeds"]),
                          full_tuning_seeds=len(protocol["tuning_seeds"]), worst_table=table, worst_scheme=scheme,
                          worst_measure=measure, worst_ratio=worst["ours_m"] / worst["paper_m"])


@dataclass(frozen=True)
class ValidationRun:
    """What the validation re-evaluated without the study's shortcuts.

    Attributes
    ----------
    setups : int
        The validated setups.
    duration : float
        The doubled record [s] (the comparison ``record``).
    tuning_seeds : int
        The book's tuning references (the comparison ``tuning``).
    plant_duration : float
        The record on the asperity plant [s]; ``plant_tuning_seeds`` its tuning references.
    claims : int
        The claims compared.
    flagged : int
        The claims whose lowest agreement is below :data:`FLAG_BELOW`.
    """

    setups: int
    duration: float
    tuning_seeds: int
    plant_duration: float
    plant_tuning_seeds: int
    claims: int
    flagged: int


#: a claim whose validation agreement is below this is flagged in the scorecard's share column
FLAG_BELOW = AGREEMENT_FLAG


def validation_run(checked) -> ValidationRun:
    """The :class:`ValidationRun` of a :class:`.validation.StoredValidation`."""
    run = checked.run
    record, tuning, plant = (run["settings"][k] for k in ("record", "tuning", "plant_asperity"))
    lowest = checked.table.groupby("claim")["agreement"].min()
    return ValidationRun(setups=len(run["setups"]), duration=record["duration"],
                         tuning_seeds=len(tuning["tuning_seeds"]), plant_duration=plant["duration"],
                         plant_tuning_seeds=len(plant["tuning_seeds"]),
                         claims=int(checked.comparison("record").shape[0]), flagged=int((lowest < FLAG_BELOW).sum()))


@dataclass(frozen=True)
class Agreement:
    """How often a claim's verdict is the same with the study's shortcut and without it, in one comparison.

    Attributes
    ----------
    mean : float
        The mean agreement over the claims (a fraction); ``disagreement`` is ``1 - mean``.
    worst, worst_low : float
        The smallest agreement of a claim and the lower end of its interval.
    worst_claim : str
        That claim's label.
    next_worst : float
        The smallest agreement among the other claims; ``next_worst_claim`` its label.
    full : int
        The claims that agree in every validated setup.
    more, fewer : int
        The claims that hold in more (fewer) validated setups without the shortcut than with it.
    shift_claim : str
        The label of the claim whose count of setups changes most; ``shift_from`` and
        ``shift_to``: its counts with and without the shortcut.
    by_claim : dict
        The agreement of each claim, ``{claim id: fraction}``.
    """

    mean: float
    disagreement: float
    worst: float
    worst_low: float
    worst_claim: str
    next_worst: float
    next_worst_claim: str
    full: int
    more: int
    fewer: int
    shift_claim: str
    shift_from: int
    shift_to: int
    by_claim: dict


def agreements(checked) -> dict:
    """``{comparison name: Agreement}`` for each comparison of :data:`.validation.PAIRS`, in its order."""
    out = {}
    for name in PAIRS:
        t = checked.comparison(name)
        order = t["agreement"].sort_values(kind="stable")
        worst, following = order.index[0], order.index[min(1, len(order) - 1)]
        mean = float(t["agreement"].mean())
        change = t["holds_check"] - t["holds_shortcut"]
        shift = change.abs().idxmax()
        out[name] = Agreement(
            mean=mean, disagreement=1 - mean, worst=float(t.loc[worst, "agreement"]),
            worst_low=float(t.loc[worst, "low"]), worst_claim=claim_label(str(worst)),
            next_worst=float(t.loc[following, "agreement"]), next_worst_claim=claim_label(str(following)),
            full=int((t["agreement"] == 1.0).sum()), more=int((change > 0).sum()), fewer=int((change < 0).sum()),
            shift_claim=claim_label(str(shift)), shift_from=int(t.loc[shift, "holds_shortcut"]),
            shift_to=int(t.loc[shift, "holds_check"]),
            by_claim={c: float(a) for c, a in t["agreement"].items()})
    return out
