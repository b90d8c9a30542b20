"""The full study (``make study``) and the products the chapter reads; the chapter's live check.

The numbers the chapter's prose quotes from these products are :mod:`.numbers`.

:func:`run_study` evaluates the study's Saltelli design (:func:`.space.design`, N*(d+2)
setups) and the book's own setup through the engine (the store makes a rerun free), runs the
inverse search and its re-evaluations (:mod:`.inverse`) and the validation (:mod:`.validation`),
and writes into the study folder (``data/study/``):

- ``study.csv``: one row per setup of the design (:func:`.analysis.setup_table`), ``book.csv`` the book's setup;
- ``scorecard_study.csv``: rows ``share.<claim id>, value, low, high`` (the scorecard's column),
  ``undecided.<claim id>, value`` (the share of setups where the claim is undecided) and
  ``agreement.<claim id>, value, low, high`` (the validation's lowest agreement on the claim,
  :func:`.validation.agreement_rows`);
- ``shares.csv``, ``sensitivity.csv``, ``bounds.csv``, ``regions.csv``: :func:`.analysis.shares`,
  :func:`.analysis.sensitivity`, :func:`.analysis.bounds`, :func:`.analysis.regions`;
- ``inverse.json``: the inverse search, its candidates re-evaluated (:func:`.inverse.run_inverse`);
- ``manifest.json``: the code version, the design's base N, the number of setups and the record key of
  each, in order;
- ``validation.csv``, ``validation.json``: how far the study's shortcuts can be trusted (:mod:`.validation`).

Nothing here reads the clock: the products depend only on the inputs.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pandas as pd

from frictionlib.book import scorecard
from frictionlib.book.ch10_study import CODE_VERSION
from frictionlib.book.ch10_study.analysis import (bounds, paper_targets, regions, resolved_claims, sensitivity,
                                                  setup_table, shares)
from frictionlib.book.ch10_study.claims import stored_claims, study_claims
from frictionlib.book.ch10_study.engine import SERIAL, LazyClient, run_setups
from frictionlib.book.ch10_study.evaluate import base_from_config, evaluate_chunk
from frictionlib.book.ch10_study.inverse import run_inverse
from frictionlib.book.ch10_study.space import design, space_from_config
from frictionlib.book.ch10_study.store import MANIFEST, StudyStore, read_manifest, setup_key
from frictionlib.book.ch10_study.validation import agreement_rows, run_validation

__all__ = ["tables", "inputs_digest", "rebuild_tables", "run_study", "live_check", "StoredStudy"]

def _write_json(path: Path, d) -> None:
    path.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")


def tables(config, space, plan, records: list, book_record: dict, validation=None) -> tuple[dict, object]:
    """The study's tables from its records (nothing is simulated): ``({file name: DataFrame}, claims)``.

    ``plan``: the :class:`.space.Design`; ``records``: the records of its setups in order; ``book_record``:
    the book setup's; ``validation``: the table of ``validation.csv`` (its agreement rows join
    ``scorecard_study.csv``) or None. The verdicts and the objective read the scorecard's claims and the
    paper's numbers of ``config``, so a changed ``paper_results.json`` or ``scorecard.json`` changes these
    tables (and :func:`inputs_digest`).
    """
    claims = study_claims(config, records[0])
    targets = paper_targets(config.paper)
    table = setup_table(plan.setups, records, claims, space, targets, rows=plan.row())
    share = shares(table, claims)
    sens = sensitivity(table, claims, space, plan)
    rows = ([(f"share.{r.claim}", r.share, r.low, r.high) for r in share.itertuples()]
            + [(f"undecided.{r.claim}", r.undecided) for r in share.itertuples()]
            + (agreement_rows(validation) if validation is not None else []))
    out = {"study.csv": table,
           "book.csv": setup_table([space.book_setup()], [book_record], claims, space, targets),
           "shares.csv": share,
           "scorecard_study.csv": scorecard.quantity_table(rows),
           "sensitivity.csv": sens,
           "bounds.csv": bounds(table, int(space.settings["gain_bound"]["points"])),
           "regions.csv": regions(table, sens, space, resolved_claims(sens))}
    return out, claims


def inputs_digest(config) -> str:
    """The sha256 of what the study's tables read besides the records: the paper's numbers and the
    scorecard's claims and tolerance (the records themselves are keyed by their setup and the code)."""
    spec = config.section("scorecard")
    text = json.dumps({"paper": json.loads(json.dumps(dict(config.paper))), "claims": spec["claims"],
                       "tolerance": spec["tolerance"]}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def rebuild_tables(config, folder) -> dict:
    """The tables of the stored study in ``folder`` rebuilt from its records with ``config`` (for the check
    that the stored tables are what the records and the current inputs give)."""
    space = space_from_config(config)
    base = base_from_config(config, space)
    manifest = read_manifest(Path(folder))
    plan = design(space, manifest["sobol_base"])
    keys = [setup_key(s, base) for s in plan.setups]
    if keys != manifest["keys"] or setup_key(space.book_setup(), base) != manifest["book_key"]:
        raise ValueError(f"{folder}: the stored study's setups are not those of the current space and code "
                         "(run `make study`)")
    store = StudyStore(folder)
    checked = Path(folder) / "validation.csv"
    built, _ = tables(config, space, plan, [store.read(k) for k in keys], store.read(manifest["book_key"]),
                      pd.read_csv(checked) if checked.is_file() else None)
    return built


def run_study(config, folder, scheduler=None, workers: int = 2, progress: bool = False, n_setups=None,
              inverse: bool = True, validation: bool = True) -> dict:
    """The study of the module docstring into ``folder``; returns the manifest.

    ``n_setups``: the design's base N (default the space file's); ``inverse``, ``validation``: run the
    inverse search (:func:`.inverse.run_inverse`) and the validation (:func:`.validation.run_validation`).
    """
    space = space_from_config(config)
    base = base_from_config(config, space)
    store = StudyStore(folder)
    plan = design(space, n_setups)
    setups = plan.setups
    book = space.book_setup()
    folder = Path(folder)
    targets = paper_targets(config.paper)
    with (LazyClient(scheduler, workers) if scheduler != SERIAL else _no_client()) as client:
        def run(batch, b, s):
            return run_setups(batch, b, s, scheduler=scheduler, workers=workers, progress=progress, client=client)

        records = run(setups + [book], base, store)
        built, claims = tables(config, space, plan, records[:-1], records[-1])
        if inverse:
            _write_json(folder / "inverse.json",
                        run_inverse(space, base, folder, built["study.csv"], targets, run, config.plant))
        for name, frame in built.items():
            frame.to_csv(folder / name, index=False)
        manifest = {"code_version": CODE_VERSION, "sobol_base": plan.base, "n_setups": len(setups),
                    "claims": list(claims.ids), "keys": [setup_key(s, base) for s in setups],
                    "book_key": setup_key(book, base), "inputs": inputs_digest(config)}
        _write_json(folder / MANIFEST, manifest)
        if validation:          # after the study's products, so a failed validation loses none of them
            checked = run_validation(space, base, setups, claims, folder, config.plant, scheduler=scheduler,
                                     workers=workers, client=client, progress=progress)
            built, _ = tables(config, space, plan, records[:-1], records[-1], checked)
            built["scorecard_study.csv"].to_csv(folder / "scorecard_study.csv", index=False)
    return manifest


class _no_client:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def live_check(config, folder, count=None, seed=None) -> pd.DataFrame:
    """Re-evaluate a seeded random subset of the stored setups here and now; compare with the store.

    Returns one row per setup: its number in the sample, what it is (control period [s], mass [kg], RMS
    reference amplitude [m]), and the largest relative difference of any stored measure (0 when the
    rerun reproduces the record bit for bit). Each setup's record key is checked against the manifest
    (ValueError when the inputs changed) but not returned: a hash tells the reader nothing.
    """
    space = space_from_config(config)
    base = base_from_config(config, space)
    store = StudyStore(folder)
    manifest = read_manifest(folder)
    count = int(space.settings["live_setups"] if count is None else count)
    rng = np.random.default_rng(int(space.settings["live_seed"] if seed is None else seed))
    setups = design(space, manifest["sobol_base"]).setups
    chosen = sorted(rng.choice(len(setups), size=count, replace=False).tolist())
    rows = []
    by_period: dict = {}
    for i in chosen:
        by_period.setdefault(setups[i]["control_period"], []).append(i)
    for period, idx in sorted(by_period.items()):
        fresh = evaluate_chunk([setups[i] for i in idx], base)
        for i, rec in zip(idx, fresh):
            key = setup_key(setups[i], base)
            if key != manifest["keys"][i]:
                raise ValueError(f"setup {i}: key {key} is not the manifest's (the inputs changed: `make study`)")
            stored = store.read(key)
            a, b = _flat(rec), _flat(stored)
            with np.errstate(invalid="ignore", divide="ignore"):
                both = np.isfinite(a) & np.isfinite(b)
                same = (a == b) | (np.isnan(a) & np.isnan(b))        # NaN: a scheme with no admissible gain
                diff = np.where(both, np.abs(a - b) / np.maximum(np.abs(b), 1e-300), (~same).astype(float))
            rows.append({"setup": i, "control_period": period, "mass": setups[i]["mass"],
                         "reference_amplitude": setups[i]["reference_amplitude"],
                         "largest_difference": float(np.max(diff))})
    return pd.DataFrame(rows).sort_values("setup").reset_index(drop=True)


def _flat(record: dict) -> np.ndarray:
    values = [v for name in sorted(record["runs"]) for m in ("rms", "max", "tv") for v in record["runs"][name][m]]
    values += [record["tuned"]["P"], record["tuned"]["P+FF"], record["v1"], record["static_friction"],
               record["force_limit"]]
    return np.array(values, dtype=float)


class StoredStudy:
    """The products of a stored study, read for the chapter (nothing is computed here)."""

    def __init__(self, config, folder):
        self.folder = Path(folder)
        self.manifest = read_manifest(self.folder)
        self.space = space_from_config(config)
        self.base = base_from_config(config, self.space)
        self.store = StudyStore(self.folder)
        self.table = pd.read_csv(self.folder / "study.csv")
        self.book = pd.read_csv(self.folder / "book.csv").fillna("")
        self.shares = pd.read_csv(self.folder / "shares.csv")
        self.sensitivity = pd.read_csv(self.folder / "sensitivity.csv")
        self.bounds = pd.read_csv(self.folder / "bounds.csv")
        self.regions = pd.read_csv(self.folder / "regions.csv")
        self.inverse = json.loads((self.folder / "inverse.json").read_text())
        self.claims = stored_claims(config, self.manifest)
        for v in self.space.variables:                       # the categories read back as written
            if v.kind == "choice":
                self.table[v.name] = self.table[v.name].astype(str)

    def record(self, key: str) -> dict:
        return self.store.read(key)

    @property
    def book_record(self) -> dict:
        return self.store.read(self.manifest["book_key"])

