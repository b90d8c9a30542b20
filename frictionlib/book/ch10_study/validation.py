"""How far the study's shortcuts can be trusted: a seeded subset of its setups rerun without them.

The study (:mod:`.report`) takes three shortcuts to fit its time budget: every
setup runs on the scaled identified GMS instead of the book's asperity plant,
its records are shorter, and its tuning uses fewer reference seeds, than
the book's. :func:`run_validation` draws ``setups`` of the study's
setups at random (seed ``seed``; both in ``settings.validation`` of
``data/study_space.json``) and evaluates each of them again, one shortcut at a time:

- **record**: on the same GMS plant with the record doubled
  (``settings.validation.record`` overrides the study's settings: ``duration``);
- **tuning**: on that doubled record, with the book's tuning seeds as well
  (``settings.validation.tuning``: ``duration``, ``tuning_seeds``), against the record variant;
- **plant**: on the asperity plant of chapter 2 (:class:`.evaluate.AsperityStudyBase`,
  the setup's factors applied to it; every controller designed as in the study,
  from the scaled GMS, the gains retuned on that plant), with the settings of
  ``settings.validation.plant`` overriding the study's (empty: the study's own
  record), and beside it on the GMS plant with the very same settings, so the
  comparison changes the plant and nothing else.

For each claim and each comparison, the *agreement* is the share of the subset
where the claim's verdict (holds / does not, :func:`.claims.holds`) is the same
under the shortcut and without it, with its Wilson interval
(:func:`.analysis.wilson`). Every evaluation goes through the engine into a
store keyed like the study's (:func:`.store.setup_key`: the setup, the variant's
base, the code version), in ``<study folder>/validation/``, so the validation
resumes where it stopped and a repeated ``make study`` recomputes nothing; a
variant whose base is the study's own reads the study's records.

Products (in the study folder): ``validation.csv`` (one row per claim and
comparison: ``claim, comparison, n, agree, agreement, low, high,
holds_shortcut, holds_check``) and ``validation.json`` (what was run: the seed,
the chosen setups and their record keys per variant, the settings of each
variant).
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd

from frictionlib.book.display import interval_cell
from frictionlib.book.ch10_study.analysis import claim_label, wilson
from frictionlib.book.ch10_study.claims import holds, stored_claims
from frictionlib.book.ch10_study.engine import run_setups
from frictionlib.book.ch10_study.evaluate import AsperityStudyBase, StudyBase, base_from_config
from frictionlib.book.ch10_study.space import design, space_from_config
from frictionlib.book.ch10_study.store import StudyStore, read_manifest, setup_key

__all__ = ["COMPARISONS", "OVERRIDES", "ENTRIES", "FOLDER", "ValidationSettings", "validation_settings",
           "variants", "PAIRS", "choose", "agreement", "run_validation", "validate_stored",
           "StoredValidation", "agreement_table", "agreement_rows"]

#: the comparisons, in order: (name, what the shortcut is, what it is checked against)
COMPARISONS = (("record", "the study's record", "the record doubled"),
               ("tuning", "the study's tuning seeds (doubled record)", "the book's tuning seeds (doubled record)"),
               ("plant", "the GMS plant", "the asperity plant"))
#: the settings a variant may override, and the entries of ``settings.validation``
OVERRIDES = ("duration", "transient", "tuning_seeds")
ENTRIES = ("seed", "setups", "record", "tuning", "plant")
FOLDER = "validation"


@dataclasses.dataclass(frozen=True)
class ValidationSettings:
    """``settings.validation`` of the space file, checked (see the module docstring)."""

    seed: int
    setups: int
    record: dict
    tuning: dict
    plant: dict


def _error(entry: str, message: str) -> ValueError:
    return ValueError(f"study space: settings.validation.{entry}: {message}")


def _overrides(entry: str, d, settings: dict) -> dict:
    if not isinstance(d, dict):
        raise _error(entry, f"must be an object of overrides of {OVERRIDES}, got {d!r}")
    unknown = sorted(set(d) - set(OVERRIDES))
    if unknown:
        raise _error(entry, f"unknown key(s) {unknown}; a variant may override {OVERRIDES}")
    merged = {**settings, **d}
    duration, transient = merged["duration"], merged["transient"]
    for name in ("duration", "transient"):
        x = merged[name]
        if not isinstance(x, (int, float)) or isinstance(x, bool) or not np.isfinite(x) or x <= 0:
            raise _error(f"{entry}.{name}", f"must be a positive number of seconds, got {x!r}")
    if not transient < duration:
        raise _error(entry, f"transient ({transient} s) must be shorter than duration ({duration} s)")
    seeds = merged["tuning_seeds"]
    if (not isinstance(seeds, list) or not seeds or len(set(seeds)) != len(seeds)
            or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)):
        raise _error(f"{entry}.tuning_seeds", f"must be a non-empty list of distinct seeds, got {seeds!r}")
    return dict(d)


def validation_settings(space) -> ValidationSettings:
    """``settings.validation`` of ``space``; a missing or malformed entry raises a ValueError naming it."""
    d = space.settings.get("validation")
    if not isinstance(d, dict):
        raise ValueError(f"study space: settings.validation must be an object with {ENTRIES}, got {d!r}")
    missing = [k for k in ENTRIES if k not in d]
    if missing:
        raise ValueError(f"study space: settings.validation lacks {missing}")
    unknown = sorted(set(d) - set(ENTRIES))
    if unknown:
        raise ValueError(f"study space: settings.validation has unknown entries {unknown}")
    seed, n = d["seed"], d["setups"]
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise _error("seed", f"must be a non-negative integer, got {seed!r}")
    most = int(space.settings["n_setups"]) * (space.dimension + 2)
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= most:
        raise _error("setups", f"must be an integer in [1, the design's {most} setups], got {n!r}")
    return ValidationSettings(seed=seed, setups=n, record=_overrides("record", d["record"], space.settings),
                              tuning=_overrides("tuning", d["tuning"], space.settings),
                              plant=_overrides("plant", d["plant"], space.settings))


def variants(base: StudyBase, settings: ValidationSettings, asperity) -> dict:
    """The bases of the evaluations: ``study``, ``record`` (doubled record), ``tuning`` (and the book's tuning
    seeds), ``plant_gms``, ``plant_asperity``."""
    def with_settings(overrides):
        return dataclasses.replace(base, settings={**base.settings, **overrides})

    short = with_settings(settings.plant)
    on_asperity = AsperityStudyBase(**{f.name: getattr(short, f.name) for f in dataclasses.fields(short)},
                                    asperity=asperity)
    return {"study": base, "record": with_settings(settings.record), "tuning": with_settings(settings.tuning),
            "plant_gms": short, "plant_asperity": on_asperity}


#: each comparison's (shortcut, check) variants
PAIRS = {"record": ("study", "record"), "tuning": ("record", "tuning"), "plant": ("plant_gms", "plant_asperity")}


def choose(n_setups: int, settings: ValidationSettings) -> list[int]:
    """The indices of the validated setups among the study's ``n_setups`` (seeded, sorted)."""
    rng = np.random.default_rng(settings.seed)
    return sorted(rng.choice(n_setups, size=settings.setups, replace=False).tolist())


def agreement(shortcut: list[dict], check: list[dict], claim_ids) -> pd.DataFrame:
    """Per claim: how often the holds / does not of ``shortcut`` and ``check`` (lists of ``{claim: bool}``,
    one per setup) agree: ``claim, n, agree, agreement, low, high, holds_shortcut, holds_check``."""
    if len(shortcut) != len(check) or not shortcut:
        raise ValueError(f"agreement needs two equally long, non-empty lists, got {len(shortcut)} and {len(check)}")
    rows = []
    for c in claim_ids:
        a = np.array([h[c] for h in shortcut], dtype=bool)
        b = np.array([h[c] for h in check], dtype=bool)
        k, n = int(np.sum(a == b)), int(a.size)
        low, high = wilson(k, n)
        rows.append({"claim": c, "n": n, "agree": k, "agreement": k / n, "low": low, "high": high,
                     "holds_shortcut": int(a.sum()), "holds_check": int(b.sum())})
    return pd.DataFrame(rows)


def run_validation(space, base: StudyBase, setups: list[dict], claims, folder, asperity, scheduler=None,
                   workers: int = 2, client=None, progress: bool = False) -> pd.DataFrame:
    """The validation of the module docstring for the study's sampled ``setups``; writes its two products.

    ``asperity``: the book's asperity plant (``config.plant``). Returns the table of ``validation.csv``.
    """
    settings = validation_settings(space)
    folder = Path(folder)
    study_store, own = StudyStore(folder), StudyStore(folder / FOLDER)
    chosen = choose(len(setups), settings)
    subset = [setups[i] for i in chosen]
    bases = variants(base, settings, asperity)
    verdicts, keys = {}, {}
    for name, b in bases.items():
        store = study_store if b == base and type(b) is type(base) else own
        records = run_setups(subset, b, store, scheduler=scheduler, workers=workers, client=client,
                             progress=progress)
        verdicts[name] = [holds(r, claims) for r in records]
        keys[name] = [setup_key(s, b) for s in subset]
    tables = []
    for comparison, _, _ in COMPARISONS:
        shortcut, check = PAIRS[comparison]
        tables.append(agreement(verdicts[shortcut], verdicts[check], claims.ids).assign(comparison=comparison))
    table = pd.concat(tables, ignore_index=True)[["claim", "comparison", "n", "agree", "agreement", "low",
                                                  "high", "holds_shortcut", "holds_check"]]
    table.to_csv(folder / "validation.csv", index=False)
    run = {"seed": settings.seed, "setups": chosen, "keys": keys,
           "settings": {name: {k: b.settings[k] for k in OVERRIDES} for name, b in bases.items()},
           "plant": {name: ("asperity" if isinstance(b, AsperityStudyBase) else "gms") for name, b in bases.items()},
           "comparisons": {c: {"shortcut": PAIRS[c][0], "check": PAIRS[c][1], "shortcut_is": s, "check_is": k}
                           for c, s, k in COMPARISONS}}
    (folder / "validation.json").write_text(json.dumps(run, indent=1, sort_keys=True) + "\n")
    return table


def validate_stored(config, folder, scheduler=None, workers: int = 2, progress: bool = False) -> pd.DataFrame:
    """:func:`run_validation` on the study stored in ``folder`` (its manifest's setups and claims), without
    rerunning the study (``python -m frictionlib.book.ch10_study --validation-only``). The validated setups must be the
    store's (same keys), so the study's own records are read, never rewritten."""

    folder = Path(folder)
    manifest = read_manifest(folder)
    space = space_from_config(config)
    base = base_from_config(config, space)
    setups = design(space, manifest["sobol_base"]).setups
    for i in choose(len(setups), validation_settings(space)):
        if setup_key(setups[i], base) != manifest["keys"][i]:
            raise ValueError(f"setup {i}: its key is not the manifest's (the inputs changed: `make study`)")
    return run_validation(space, base, setups, stored_claims(config, manifest), folder, config.plant,
                          scheduler=scheduler, workers=workers, progress=progress)


# ---------------------------------------------------------------------------------------------
# what the reader reads (chapter 10)

@dataclasses.dataclass(frozen=True)
class StoredValidation:
    """The validation's two products, read from a study folder (nothing is computed here)."""

    table: pd.DataFrame
    run: dict

    @classmethod
    def read(cls, folder) -> "StoredValidation":
        folder = Path(folder)
        path = folder / "validation.csv"
        if not path.is_file():
            raise FileNotFoundError(f"{path} does not exist: run `make study` "
                                    "(or `python -m frictionlib.book.ch10_study --validation-only`)")
        return cls(table=pd.read_csv(path), run=json.loads((folder / "validation.json").read_text()))

    def comparison(self, name: str) -> pd.DataFrame:
        return self.table[self.table["comparison"] == name].set_index("claim")


def agreement_table(checked: StoredValidation) -> pd.DataFrame:
    """The chapter's table: per claim and comparison, the agreement [%] with its interval and in how many of
    the validated setups the claim holds with the shortcut and without it (``a → b``)."""

    record = checked.comparison("record")

    def agree(t):
        return [interval_cell(100 * a, 100 * lo, 100 * hi) for a, lo, hi in zip(t["agreement"], t["low"], t["high"])]

    def counts(t):
        return [f"{a} → {b}" for a, b in zip(t["holds_shortcut"], t["holds_check"])]

    out = {"Claim": [claim_label(c) for c in record.index]}
    for name, title in (("record", "Record doubled"), ("tuning", "Book's tuning"), ("plant", "Asperity plant")):
        t = checked.comparison(name).loc[record.index]
        out[f"{title}: agree (%)"] = agree(t)
        out[f"{title}: holds"] = counts(t)
    return pd.DataFrame(out)


def agreement_rows(table: pd.DataFrame) -> list[tuple]:
    """The scorecard's rows ``(agreement.<claim id>, value, low, high)``: per claim, the lowest agreement over
    the comparisons of ``table`` (``validation.csv``), with its Wilson interval (the weakest shortcut)."""
    out = []
    for claim, group in table.groupby("claim", sort=False):
        worst = group.sort_values(["agreement", "comparison"], kind="stable").iloc[0]
        out.append((f"agreement.{claim}", float(worst["agreement"]), float(worst["low"]), float(worst["high"])))
    return out
