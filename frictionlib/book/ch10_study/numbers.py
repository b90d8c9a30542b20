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

__all__ = ["verdict_differences", "StudySize", "study_size", "BookGains", "book_gains", "ClaimShare", "claim_shares", "Decisive",
           "decisive_variables", "StudyReach", "study_reach", "InverseNumbers", "inverse_numbers",
           "ValidationRun", "validation_run", "Agreement", "agreements"]


@dataclass(frozen=True)
class StudySize:
    """What the study samples and how it evaluates a setup.

    Attributes
    ----------
    setups, variables, claims : int
        The sampled setups, the setup variables, the claims judged.
    duration, transient : float
        Each run's duration and the transient left out of its errors [s].
    evaluation_seeds, tuning_seeds : int
        The references each setup is evaluated and tuned on.
    grid_points : int
        The points of the gain grid of a P tuning.
    grid_ratio : float
        The ratio of neighbouring gains of the grid, ``sqrt(gain_margin)``.
    gain_margin : float
        The gain margin of the tuning (a factor).
    grid_low : float
        The lowest gain of the grid over the linear stability limit.
    layer_thickness : float
        The boundary layer the study's layered SMC keeps [m].
    feedforward_perturbation : float
        The perturbation of the feedforward's model (a fraction).
    """

    setups: int
    variables: int
    claims: int
    duration: float
    transient: float
    evaluation_seeds: int
    tuning_seeds: int
    grid_points: int
    grid_ratio: float
    gain_margin: float
    grid_low: float
    layer_thickness: float
    feedforward_perturbation: float


def study_size(study) -> StudySize:
    """The :class:`StudySize` of a :class:`.report.StoredStudy`."""
    s = study.space.settings
    return StudySize(setups=study.manifest["n_setups"], variables=study.space.dimension,
                     claims=len(study.claims.claims), duration=s["duration"], transient=s["transient"],
                     evaluation_seeds=len(s["evaluation_seeds"]), tuning_seeds=len(s["tuning_seeds"]),
                     grid_points=s["gain_grid_points"], grid_ratio=float(np.sqrt(study.base.gain_margin)),
                     gain_margin=study.base.gain_margin, grid_low=s["gain_grid_low"],
                     layer_thickness=study.base.layer_thickness,
                     feedforward_perturbation=s["feedforward_perturbation"])


@dataclass(frozen=True)
class BookGains:
    """The P and P+FF gains the study's tuning gives the book's setup, beside chapter 3's [N/m].

    Attributes
    ----------
    p, ff : float
        The study's gains at the book's setup.
    ch3_p, ch3_ff : float
        Chapter 3's tuned gains.
    p_ratio, ff_ratio : float
        The study's over chapter 3's.
    """

    p: float
    ff: float
    ch3_p: float
    ch3_ff: float
    p_ratio: float
    ff_ratio: float


def book_gains(study, tuned: dict) -> BookGains:
    """The :class:`BookGains` of the stored study and chapter 3's tuned sets ``tuned``
    (``P`` and ``P_feedforward``, each with a ``proportional_gain``)."""
    record = study.book_record["tuned"]
    ch3_p, ch3_ff = tuned["P"].proportional_gain, tuned["P_feedforward"].proportional_gain
    return BookGains(p=record["P"], ff=record["P+FF"], ch3_p=ch3_p, ch3_ff=ch3_ff,
                     p_ratio=record["P"] / ch3_p, ff_ratio=record["P+FF"] / ch3_ff)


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
    """

    share: float
    low: float
    high: float
    book_verdict: str
    undecided: float


def claim_shares(study) -> dict:
    """``{claim id: ClaimShare}`` for every claim of the study, in the study's order."""
    share = study.shares.set_index("claim")
    return {c: ClaimShare(share=share.loc[c, "share"], low=share.loc[c, "low"], high=share.loc[c, "high"],
                          book_verdict=study.book[f"verdict.{c}"].iloc[0], undecided=share.loc[c, "undecided"])
            for c in study.claims.ids}


def verdict_differences(study, scorecard_verdicts: dict) -> tuple[str, ...]:
    """The claims whose verdict at the book's point under the study's protocol differs from the scorecard's."""
    return tuple(c for c in study.claims.ids
                 if (study.book[f"verdict.{c}"].iloc[0] or "no number") != scorecard_verdicts[c])


@dataclass(frozen=True)
class Decisive:
    """The two variables with the largest first-order sensitivity index for one claim.

    Attributes
    ----------
    first, second : str
        The variables in words (:data:`.analysis.VARIABLE_WORDS`).
    index, index2 : float
        Their first-order indices.
    """

    first: str
    second: str
    index: float
    index2: float


def decisive_variables(study, claim: str) -> Decisive:
    """The :class:`Decisive` variables of ``claim`` (a claim id of the study)."""
    first, second = decisive(study.sensitivity, claim)
    row = study.sensitivity.set_index("claim").loc[claim]
    return Decisive(first=VARIABLE_WORDS[first], second=VARIABLE_WORDS[second], index=float(row[first]),
                    index2=float(row[second]))


@dataclass(frozen=True)
class StudyReach:
    """How much of the space the study's numbers cover.

    Attributes
    ----------
    edge : float
        The fraction of the setups whose P or P+FF tuning ends at the grid's edge or is not admissible.
    no_number : float
        The fraction of the setups whose objective is not finite (a run diverged).
    table2_within : int
        The sampled setups that reproduce the paper's Table 2 within the inverse search's tolerance.
    table2_best_miss : float
        The smallest miss of Table 2 of a sampled setup (the inverse objective, a fraction).
    max_index : float
        The largest first-order index of any claim and variable.
    max_index_claim : str
        That claim's label; ``max_index_variable``: that variable in words.
    """

    edge: float
    no_number: float
    table2_within: int
    table2_best_miss: float
    max_index: float
    max_index_claim: str
    max_index_variable: str


def study_reach(config, study) -> StudyReach:
    """The :class:`StudyReach` of the stored study (``config`` gives the paper's numbers)."""
    n = study.manifest["n_setups"]
    top = int(study.space.settings["gain_grid_points"]) - 1
    edge = 0
    for key in study.manifest["keys"]:
        t = study.record(key)["tuned"]
        edge += any(t[f"{k}.grid_index"] in (0, top) or not t[f"{k}.admissible"] for k in ("P", "P+FF"))
    diverged = int(np.sum(~np.isfinite(study.table["objective"].to_numpy(dtype=float))))
    targets = paper_targets(config.paper)
    table2 = {q: targets[q] for q, _ in TARGETS[:6]}
    misses = [inverse_objective(study.record(k), table2) for k in study.manifest["keys"]]
    sens = study.sensitivity.set_index("claim").astype(float)
    largest = sens.max(axis=1)
    return StudyReach(edge=edge / n, no_number=diverged / n,
                      table2_within=int(np.sum(np.asarray(misses) <= study.inverse["tolerance"])),
                      table2_best_miss=float(np.min(misses)), max_index=float(largest.max()),
                      max_index_claim=claim_label(str(largest.idxmax())),
                      max_index_variable=VARIABLE_WORDS[str(sens.loc[largest.idxmax()].idxmax())])


@dataclass(frozen=True)
class InverseNumbers:
    """The inverse search for a setup that reproduces the paper's numbers.

    Attributes
    ----------
    worst_table, worst_scheme, worst_measure : str
        The number its best setup misses most: ``"table2"`` or ``"table3"`` (without or with
        noise), the scheme's label, ``"rms"`` or ``"max"``.
    improved : bool
        Whether the search found a better setup than the best sampled one.
    miss, sampled_miss : float
        The inverse objective of its best setup and of the best sampled setup (fractions).
    tolerance : float
        The miss below which a setup reproduces the paper (a fraction).
    within_tolerance : bool
        Whether its best setup is within the tolerance.
    evaluations, generations : int
        The setups it evaluated and its generations.
    sampled_within : int
        The sampled setups within the tolerance.
    """

    worst_table: str
    worst_scheme: str
    worst_measure: str
    improved: bool
    miss: float
    sampled_miss: float
    tolerance: float
    within_tolerance: bool
    evaluations: int
    generations: int
    sampled_within: int


def inverse_numbers(study) -> InverseNumbers:
    """The :class:`InverseNumbers` of the stored study's ``inverse.json``."""
    inv = study.inverse
    worst = max(inv["numbers"], key=lambda n: abs(n["ours_m"] / n["paper_m"] - 1))
    table, scheme, measure = worst["quantity"].split(".")
    return InverseNumbers(worst_table=table, worst_scheme=scheme, worst_measure=measure,
                          improved=bool(inv["best_objective"] < inv["best_sampled_objective"]),
                          miss=inv["best_objective"], sampled_miss=inv["best_sampled_objective"],
                          tolerance=inv["tolerance"], within_tolerance=bool(inv["within_tolerance"]),
                          evaluations=inv["evaluations"], generations=inv["generations"],
                          sampled_within=inv["sampled_within_tolerance"])


@dataclass(frozen=True)
class ValidationRun:
    """What the validation re-evaluated without the study's shortcuts.

    Attributes
    ----------
    setups : int
        The validated setups.
    duration, transient : float
        The duration and transient of the book's record on the GMS plant [s].
    tuning_seeds : int
        Its tuning references.
    plant_duration : float
        The duration on the asperity plant [s]; ``plant_tuning_seeds`` its tuning references.
    claims : int
        The claims compared.
    """

    setups: int
    duration: float
    transient: float
    tuning_seeds: int
    plant_duration: float
    plant_tuning_seeds: int
    claims: int


def validation_run(checked) -> ValidationRun:
    """The :class:`ValidationRun` of a :class:`.validation.StoredValidation`."""
    run = checked.run
    record, plant = run["settings"]["record"], run["settings"]["plant_asperity"]
    return ValidationRun(setups=len(run["setups"]), duration=record["duration"], transient=record["transient"],
                         tuning_seeds=len(record["tuning_seeds"]), plant_duration=plant["duration"],
                         plant_tuning_seeds=len(plant["tuning_seeds"]),
                         claims=int(checked.comparison("record").shape[0]))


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
        worst = t["agreement"].idxmin()
        mean = float(t["agreement"].mean())
        change = t["holds_check"] - t["holds_shortcut"]
        shift = change.abs().idxmax()
        out[name] = Agreement(
            mean=mean, disagreement=1 - mean, worst=float(t.loc[worst, "agreement"]),
            worst_low=float(t.loc[worst, "low"]), worst_claim=claim_label(str(worst)),
            full=int((t["agreement"] == 1.0).sum()), more=int((change > 0).sum()), fewer=int((change < 0).sum()),
            shift_claim=claim_label(str(shift)), shift_from=int(t.loc[shift, "holds_shortcut"]),
            shift_to=int(t.loc[shift, "holds_check"]),
            by_claim={c: float(a) for c, a in t["agreement"].items()})
    return out
