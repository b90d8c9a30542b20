"""The full study (``make study``) and the products the chapter reads; the chapter's live check.

The numbers the chapter's prose quotes from these products are :mod:`.numbers`.

:func:`run_study` samples the space, evaluates the sampled setups and the
book's own setup through the engine (the store makes a rerun free), runs the
inverse search, and writes into the study folder (``data/study/``):

- ``study.csv``: one row per sampled setup (:func:`.analysis.setup_table`), ``book.csv`` the book's setup;
- ``scorecard_study.csv``: rows ``share.<claim id>, value, low, high`` (the scorecard's column) and
  ``undecided.<claim id>, value`` (the share of setups where the claim is undecided);
- ``shares.csv``, ``sensitivity.csv``: :func:`.analysis.shares`, :func:`.analysis.sensitivity`;
- ``inverse.json``: the inverse search's best setup, its numbers beside the paper's, what it tried;
- ``manifest.json``: the code version, the number of setups and the record key of each, in order;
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
from frictionlib.book.ch10_study.analysis import inverse_search, paper_targets, sensitivity, setup_table, shares
from frictionlib.book.ch10_study.claims import stored_claims, study_claims
from frictionlib.book.ch10_study.engine import SERIAL, LazyClient, run_setups
from frictionlib.book.ch10_study.evaluate import base_from_config, evaluate_chunk, quantities
from frictionlib.book.ch10_study.space import sample, space_from_config
from frictionlib.book.ch10_study.store import MANIFEST, StudyStore, read_manifest, setup_key
from frictionlib.book.ch10_study.validation import run_validation

__all__ = ["tables", "inputs_digest", "rebuild_tables", "run_study", "live_check", "StoredStudy"]

def _write_json(path: Path, d) -> None:
    path.write_text(json.dumps(d, indent=1, sort_keys=True) + "\n")


def tables(config, space, setups, records: list, book_record: dict) -> tuple[dict, object]:
    """The study's tables from its records (nothing is simulated): ``({file name: DataFrame}, claims)``.

    ``records``: the records of ``setups`` in order; ``book_record``: the book setup's. The verdicts and the
    objective read the scorecard's claims and the paper's numbers of ``config``, so a changed
    ``paper_results.json`` or ``scorecard.json`` changes these tables (and :func:`inputs_digest`).
    """
    claims = study_claims(config, records[0])
    targets = paper_targets(config.paper)
    table = setup_table(setups, records, claims, space, targets)
    share = shares(table, claims)
    out = {"study.csv": table,
           "book.csv": setup_table([space.book_setup()], [book_record], claims, space, targets),
           "shares.csv": share,
           "scorecard_study.csv": scorecard.quantity_table(
               [(f"share.{r.claim}", r.share, r.low, r.high) for r in share.itertuples()]
               + [(f"undecided.{r.claim}", r.undecided) for r in share.itertuples()]),
           "sensitivity.csv": sensitivity(table, claims, space)}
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
    setups = sample(space, manifest["n_setups"])
    keys = [setup_key(s, base) for s in setups]
    if keys != manifest["keys"] or setup_key(space.book_setup(), base) != manifest["book_key"]:
        raise ValueError(f"{folder}: the stored study's setups are not those of the current space and code "
                         "(run `make study`)")
    store = StudyStore(folder)
    built, _ = tables(config, space, setups, [store.read(k) for k in keys], store.read(manifest["book_key"]))
    return built


def run_study(config, folder, scheduler=None, workers: int = 2, progress: bool = False, n_setups=None,
              inverse: bool = True, validation: bool = True) -> dict:
    """The study of the module docstring into ``folder``; returns the manifest.

    ``validation``: then also :func:`.validation.run_validation` (``validation.csv``, ``validation.json``).
    """
    space = space_from_config(config)
    base = base_from_config(config, space)
    store = StudyStore(folder)
    setups = sample(space, n_setups)
    book = space.book_setup()
    with (LazyClient(scheduler, workers) if scheduler != SERIAL else _no_client()) as client:
        def evaluate_many(batch):
            return run_setups(batch, base, store, scheduler=scheduler, workers=workers, progress=progress,
                              client=client)

        records = evaluate_many(setups + [book])
        built, claims = tables(config, space, setups, records[:-1], records[-1])
        table = built["study.csv"]
        targets = paper_targets(config.paper)
        inverse_products = {}
        if inverse:
            inv = space.settings["inverse"]
            size = int(inv["popsize"]) * space.dimension
            best = table.sort_values("objective", kind="stable").head(size - 1)
            start = np.array([space.unit_point(book)] + [space.unit_point(r[list(space.names)].to_dict())
                                                         for _, r in best.iterrows()])
            result, tried = inverse_search(space, evaluate_many, targets, start, inv)
            inverse_products = _inverse_products(space, base, store, targets, result, tried, table, inv)
    folder = Path(folder)
    for name, frame in built.items():
        frame.to_csv(folder / name, index=False)
    if inverse:
        _write_json(folder / "inverse.json", inverse_products)
    manifest = {"code_version": CODE_VERSION, "n_setups": len(setups), "claims": list(claims.ids),
                "keys": [setup_key(s, base) for s in setups], "book_key": setup_key(book, base),
                "inputs": inputs_digest(config)}
    _write_json(folder / MANIFEST, manifest)
    if validation:          # after the study's products, so a failed validation loses none of them
        with (LazyClient(scheduler, workers) if scheduler != SERIAL else _no_client()) as client:
            run_validation(space, base, setups, claims, folder, config.plant, scheduler=scheduler,
                           workers=workers, client=client, progress=progress)
    return manifest


class _no_client:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def _inverse_products(space, base, store, targets, result, tried, table, inv) -> dict:
    objectives = np.array([o for _, o in tried])
    best_setup, best = tried[int(np.argmin(objectives))]
    record = store.read(setup_key(best_setup, base))
    q = quantities(record)
    tolerance = float(inv["tolerance"])
    return {"best_setup": best_setup, "best_objective": best, "within_tolerance": bool(best <= tolerance),
            "tolerance": tolerance, "evaluations": len(tried), "generations": int(result.nit),
            "numbers": [{"quantity": name, "ours_m": q[name][0], "paper_m": value} for name, value in
                        targets.items()],
            "best_sampled_objective": float(table["objective"].min()),
            "sampled_within_tolerance": int((table["objective"] <= tolerance).sum()),
            "tried_keys": [setup_key(s, base) for s, _ in tried]}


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
    setups = sample(space, manifest["n_setups"])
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
                diff = np.where(both, np.abs(a - b) / np.maximum(np.abs(b), 1e-300), (a != b).astype(float))
            rows.append({"setup": i, "control_period": period, "mass": setups[i]["mass"],
                         "reference_amplitude": setups[i]["reference_amplitude"],
                         "largest_difference": float(np.max(diff))})
    return pd.DataFrame(rows).sort_values("setup").reset_index(drop=True)


def _flat(record: dict) -> np.ndarray:
    values = [v for name in sorted(record["runs"]) for m in ("rms", "max", "tv") for v in record["runs"][name][m]]
    values += [record["tuned"]["P"], record["tuned"]["P+FF"], record["v1"], record["static_friction"]]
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

