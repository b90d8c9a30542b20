"""The inverse search and its check: the setup nearest the paper's ten numbers, re-evaluated on the book's protocol.

:func:`run_inverse` starts ``scipy.optimize.differential_evolution``
(:func:`.analysis.inverse_search`; ``settings.inverse``: ``popsize`` x d members, ``maxiter``
generations, ``seed``) from the book's setup and the best setups of the design, on the study's
objective (its common reference and disturbance seeds, so the objective of a setup is one
deterministic number). Then the ``candidates`` best distinct setups it evaluated are evaluated again:

- on each seed set of ``spread_seeds`` (the study's protocol with other references and
  disturbances): the spread of the objective over seed sets, to compare with the tolerance;
- on ``protocol``: the book's record, tuning seeds and at least 20 references, on the asperity plant
  (:class:`.evaluate.AsperityStudyBase`): the objective the chapter concludes from.

Every evaluation goes through the engine into a store (the search's own setups into the study's
store, the re-evaluations into ``<study folder>/inverse/``), so a rerun computes nothing.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from frictionlib.book.ch10_study.analysis import inverse_objective, inverse_search
from frictionlib.book.ch10_study.evaluate import AsperityStudyBase, StudyBase, quantities
from frictionlib.book.ch10_study.store import StudyStore, setup_key

__all__ = ["FOLDER", "protocol_bases", "candidates", "run_inverse"]

FOLDER = "inverse"


def protocol_bases(base: StudyBase, settings: dict, asperity) -> tuple[list, StudyBase]:
    """``(spread bases, full-protocol base)`` of ``settings.inverse`` (the study's base with overrides)."""
    spread = [dataclasses.replace(base, settings={**base.settings, **o}) for o in settings["spread_seeds"]]
    full = dataclasses.replace(base, settings={**base.settings, **settings["protocol"]})
    if len(full.settings["evaluation_seeds"]) != len(full.settings["disturbance_seeds"]):
        raise ValueError("settings.inverse.protocol: needs one disturbance seed per evaluation seed")
    on_asperity = AsperityStudyBase(**{f.name: getattr(full, f.name) for f in dataclasses.fields(full)},
                                    asperity=asperity)
    return spread, on_asperity


def candidates(tried, base: StudyBase, count: int) -> list[tuple[dict, float]]:
    """The ``count`` best distinct setups of ``tried`` [(setup, objective)], best first (ties in trial order)."""
    order = np.argsort(np.array([o for _, o in tried]), kind="stable")
    seen, out = set(), []
    for i in order:
        key = setup_key(tried[i][0], base)
        if key not in seen:
            seen.add(key)
            out.append(tried[i])
        if len(out) == count:
            break
    return out


def run_inverse(space, base: StudyBase, folder, table, targets: dict, run, asperity) -> dict:
    """The search and the re-evaluations of the module docstring; returns the product ``inverse.json``.

    ``table``: the design's setup table (its ``objective``); ``run(setups, base, store) -> records``: the
    engine; ``asperity``: the book's asperity plant.
    """
    inv = space.settings["inverse"]
    study_store, own = StudyStore(folder), StudyStore(folder / FOLDER)
    size = int(inv["popsize"]) * space.dimension
    ranked = table.sort_values("objective", kind="stable").drop_duplicates(list(space.names))
    start = np.array([space.unit_point(space.book_setup())]
                     + [space.unit_point(r[list(space.names)].to_dict()) for _, r in ranked.head(size - 1).iterrows()])
    result, tried = inverse_search(space, lambda setups: run(setups, base, study_store), targets, start, inv)
    chosen = candidates(tried, base, int(inv["candidates"]))
    setups = [s for s, _ in chosen]
    spread_bases, full = protocol_bases(base, inv, asperity)
    spread = [[inverse_objective(r, targets) for r in run(setups, b, own)] for b in spread_bases]
    full_records = run(setups, full, own)
    tolerance = float(inv["tolerance"])
    rows = []
    for j, ((setup, objective), record) in enumerate(zip(chosen, full_records)):
        seed_sets = [objective] + [s[j] for s in spread]
        q = quantities(record)
        full_objective = inverse_objective(record, targets)
        rows.append({"setup": setup, "key": setup_key(setup, base), "objective": objective,
                     "objective_seed_sets": seed_sets, "spread": float(np.max(seed_sets) - np.min(seed_sets)),
                     "objective_full": full_objective, "within_tolerance_full": bool(full_objective <= tolerance),
                     "numbers_full": [{"quantity": name, "ours_m": q[name][0], "paper_m": value}
                                      for name, value in targets.items()]})
    best = min(range(len(rows)), key=lambda j: (rows[j]["objective_full"], j))
    return {"tolerance": tolerance, "evaluations": len(tried), "generations": int(result.nit),
            "population": size, "best_sampled_objective": float(table["objective"].min()),
            "sampled_within_tolerance": int((table["objective"] <= tolerance).sum()),
            "best_search_objective": float(chosen[0][1]), "candidates": rows, "best_full": best,
            "protocol": dict(inv["protocol"]), "spread_seeds": list(inv["spread_seeds"]),
            "tried_keys": [setup_key(s, base) for s, _ in tried]}
