"""The one pipeline that produces the book's derived results, in dependency order, rerunning only what changed.

What one chapter derives and another uses (the identified GMS, the v1 law, the
tuned gains, every table of ``data/results/``) is produced here, and the
chapters only read it. A *step* is a function of the book's configuration
(:class:`~frictionlib.book.config.BookConfig`) that writes its declared products
through ``config.results`` and reads only the products of the steps it
``needs``. Steps are declared next to the computation they run, with the
:func:`step` decorator, in the modules listed in :data:`STEP_MODULES`::

    @pipeline.step("gms_identified", produces=["gms_identified.json"])
    def produce_identified_gms(config):
        ...
        config.results.write_params("gms_identified.json", params)

Running it (``make results`` calls the first line, ``make results FORCE=1`` the second)::

    python -m frictionlib.book.pipeline                     # the stale steps, with the reason for each
    python -m frictionlib.book.pipeline --force             # every step, from scratch
    python -m frictionlib.book.pipeline --plan              # what is stale and why; runs nothing
    python -m frictionlib.book.pipeline --results /tmp/r    # into another folder
    python -m frictionlib.book.pipeline --only table2       # one step, in place, its needs read from the store
    python -m frictionlib.book.pipeline --list              # the steps in order

Every run records, in ``manifest.json`` of the results folder (committed with the
products; :mod:`frictionlib.book.manifest`), what each step was computed from: the input
files it read (logged by the configuration while the step runs), the real data it
opened, the upstream products it was given, the version of its code (the ``frictionlib``
modules it imports, docstrings left out) and its products. A step is *stale* when one
of those changed, or a step it needs is stale (:mod:`frictionlib.book.staleness`). The
staleness check is the step registry's own, not a workflow tool's: doit keeps its state in
a database per machine, with times, and snakemake tracks files, while this state must travel
with a clone and name what a step read through its configuration; a committed manifest
checked by the registry does both in a few lines.

The stale steps (or, with ``--force``, all of them) run in dependency order in a
temporary folder, each in a folder of its own holding only the products of the steps
it needs (directly or through them; those of steps that are not rerun are copied from
the store), so a step that reads a product it does not declare fails at once, and no
step reads a product that is about to be recomputed; only when every step has
succeeded are the products moved into the results folder and the manifest updated
(files of the folder that no step produces are left alone). Independent steps run in
parallel worker processes (``--workers``, default 2, the cores of the project's
machine); every step is deterministic, so the order of completion changes nothing.
What is not tracked: the versions of third-party packages and of Python (pinned by
``constraints.txt``); after changing them, run with ``--force``.

:func:`compare` holds a regenerated folder against the stored one, product by
product, with the tolerance each product declares (:class:`Product`); the
test suite uses it so that a stale or corrupted result fails CI.
"""
from __future__ import annotations

import argparse
import importlib
import math
import shutil
import sys
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from frictionlib.book import manifest, staleness
from frictionlib.book.compare import compare_products
from frictionlib.book.config import BookConfig, access_log
from frictionlib.book.manifest import CodeIndex

__all__ = ["STEPS", "STEP_MODULES", "Product", "Step", "collect", "compare", "describe", "main", "order", "plan",
           "record_current", "run", "step", "update", "upstream"]

#: modules that declare pipeline steps (imported to collect them), one line each
STEP_MODULES = (
    "frictionlib.book.ch01_derivation.experiments",
    "frictionlib.book.ch02_friction_models.gms_identification",
    "frictionlib.book.ch02_friction_models.phenomena",
    "frictionlib.book.ch03_smc_tuning.steps",
    "frictionlib.book.ch03b_readings.experiments",
    "frictionlib.book.ch04_v1_design.design",
    "frictionlib.book.ch04_v1_design.closed_loop",
    "frictionlib.book.ch07_identification",
    "frictionlib.book.ch05_noise_robustness",
    "frictionlib.book.ch06_boundary_layer.experiments",
    "frictionlib.book.ch08_adaptive_smc",
    "frictionlib.book.ch09_real_friction",
)


@dataclass(frozen=True)
class Product:
    """A file a step writes, and how a regenerated copy is held against the stored one.

    rtol, atol : numeric tolerance for CSV cells and JSON numbers (``numpy.isclose``);
        the default is what a rerun of deterministic code gives (bit-identical numbers printed
        with 10 significant figures). Every product of the book holds it: with the Makefile's
        pins of NumPy's and OpenBLAS's CPU paths a from-scratch run reproduced every stored
        product bit for bit on another machine of the project's kind, the switching laws'
        Monte Carlo included (issue 23; the products once declared 1e-3 and 1e-6 "for a
        last-bit sign flip", which would have let a 2e-4 change of a Table 3 ratio pass)
    why : the reason for a looser tolerance (required when ``rtol > 1e-9``)
    """

    name: str
    rtol: float = 1e-9
    atol: float = 0.0
    why: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or self.name.startswith("/") or ".." in self.name:
            raise ValueError(f"name must be a file name, got {self.name!r}")
        for attr in ("rtol", "atol"):
            value = getattr(self, attr)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"{attr} must be a finite number >= 0, got {value!r}")
        if self.rtol > 1e-9 and not self.why:
            raise ValueError(f"product {self.name!r}: a tolerance looser than rtol=1e-9 needs its reason (why=...)")


@dataclass(frozen=True)
class Step:
    """A pipeline step: ``run(config)`` writes ``products``, reading only the products of ``needs``."""

    name: str
    run: Callable
    products: tuple[Product, ...]
    needs: tuple[str, ...] = ()
    doc: str = field(default="", compare=False)


#: every declared step, by name (filled by :func:`step` when the modules are imported)
STEPS: dict[str, Step] = {}


def step(name: str, produces: Sequence, needs: Sequence[str] = ()):
    """Declare the decorated function ``f(config) -> None`` as the pipeline step ``name``."""
    products = tuple(p if isinstance(p, Product) else Product(p) for p in produces)
    if not products:
        raise ValueError(f"step {name!r} must produce at least one file")

    def register(fn):
        if name in STEPS and STEPS[name].run.__qualname__ != fn.__qualname__:
            raise ValueError(f"pipeline step {name!r} is declared twice")
        STEPS[name] = Step(name, fn, products, tuple(needs), (fn.__doc__ or "").strip().split("\n")[0])
        return fn

    return register


def collect() -> dict[str, Step]:
    """Import the step modules and check the graph: unique products, known needs, no cycle."""
    for module in STEP_MODULES:
        importlib.import_module(module)
    owners: dict[str, str] = {}
    for s in STEPS.values():
        for p in s.products:
            if p.name in owners:
                raise ValueError(f"{p.name} is produced by both {owners[p.name]!r} and {s.name!r}")
            owners[p.name] = s.name
        unknown = [n for n in s.needs if n not in STEPS]
        if unknown:
            raise ValueError(f"step {s.name!r} needs unknown step(s) {unknown}")
    order(list(STEPS))
    return STEPS


def order(names: Sequence[str] | None = None) -> list[str]:
    """``names`` (default: all steps) and everything they need, in dependency order (ties by name)."""
    steps = STEPS
    wanted: list[str] = []

    def visit(n, path=()):
        if n in path:
            raise ValueError("pipeline steps form a cycle: " + " -> ".join(path + (n,)))
        if n not in steps:
            raise KeyError(f"no pipeline step {n!r}; the steps are {sorted(steps)}")
        for m in sorted(steps[n].needs):
            visit(m, path + (n,))
        if n not in wanted:
            wanted.append(n)

    for n in sorted(steps if names is None else names):
        visit(n)
    return wanted


# ---------------------------------------------------------------------------------------------
# running

def upstream(name: str) -> list[str]:
    """Every step ``name`` needs, directly or through its needs (dependency order)."""
    return [n for n in order([name]) if n != name]


def _given(name: str) -> list[str]:
    return staleness.upstream_products(STEPS, name)


def _run_one(name: str, inputs: str, results: str, external: str, isolated: bool = False) -> tuple[str, float, dict]:
    """Run one step in this process (also the worker entry point): the configuration is rebuilt from its folders.

    isolated : run the step in a folder of its own that holds only the products of the steps it
        needs (directly or not), then move its products into ``results``; a step that reads a
        product it does not declare a need for fails at once, whatever the order of the run.

    Returns the step's name, its run time and what it was computed from (a manifest entry
    without ``code``: the input files and real data it read, the products it was given, its products).
    """
    collect()
    folder = Path(results)
    if isolated:
        folder = Path(tempfile.mkdtemp(prefix=f".step-{name}-", dir=results))
        for product in _given(name):
            dest = folder / product
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(Path(results) / product, dest)
    try:
        config = BookConfig.load(inputs, folder, external)
        record = {"upstream": {p: manifest.digest(folder / p) for p in _given(name) if (folder / p).is_file()}}
        with access_log() as log:
            started = time.perf_counter()
            STEPS[name].run(config)
            seconds = time.perf_counter() - started
        missing = [p.name for p in STEPS[name].products if not config.results.exists(p.name)]
        if missing:
            raise RuntimeError(f"pipeline step {name!r} did not write its product(s) {missing}")
        for kind, base, names in (("inputs", Path(inputs), log.inputs), ("external", Path(external), log.external)):
            record[kind] = {n: manifest.digest(base / n) if (base / n).exists() else None for n in sorted(names)}
        record["products"] = {p.name: manifest.digest(folder / p.name) for p in STEPS[name].products}
        if isolated:
            for p in STEPS[name].products:
                dest = Path(results) / p.name
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.move(str(folder / p.name), dest)
    finally:
        if isolated:
            shutil.rmtree(folder, ignore_errors=True)
    return name, seconds, record


def _check(steps: Sequence[str] | None, workers: int) -> None:
    collect()
    for n in steps or ():
        if n not in STEPS:
            raise KeyError(f"no pipeline step {n!r}; the steps are {sorted(STEPS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")


def run(config, steps: Sequence[str] | None = None, workers: int = 2, fresh: bool = True,
        log=sys.stderr) -> list[str]:
    """Run ``steps`` (default: all) and what they need, in dependency order; returns the steps run.

    fresh : run every needed step into an empty temporary folder and move the products
        into ``config.results`` at the end (from scratch). With ``fresh=False`` only the
        named ``steps`` run, in place, reading their needs from the store.
    workers : parallel worker processes for independent steps (1 = in this process)

    The manifest of the results folder gets the entries of the steps run (with ``fresh`` and
    every step, it is written anew).
    """
    _check(steps, workers)
    names = order(steps) if fresh else list(steps if steps is not None else order())
    if fresh:
        _run_isolated(config, names, workers, log, anew=steps is None)
    else:
        config.results.folder.mkdir(parents=True, exist_ok=True)
        code = CodeIndex()
        versions = {n: code.version(STEPS[n].run.__module__) for n in names}
        records = _execute(names, (str(config.inputs), str(config.results.folder), str(config.external)),
                           workers, log, isolated=False)
        _write_manifest(config, versions, records, anew=False)
    return names


def plan(config, code: CodeIndex | None = None) -> dict[str, list[str]]:
    """``{step: [reason, ...]}`` of every stale step of ``config.results``, in dependency order (empty: all current)."""
    collect()
    folders = staleness.Folders(config.inputs, config.results.folder, config.external)
    return staleness.plan(STEPS, order(), manifest.read(config.results.folder)["steps"], folders,
                          CodeIndex() if code is None else code)


def update(config, workers: int = 2, log=sys.stderr, stale: dict[str, list[str]] | None = None) -> list[str]:
    """Rerun the stale steps (:func:`plan`, or ``stale`` if given) as a from-scratch run does; returns them."""
    _check(None, workers)
    names = list(plan(config) if stale is None else stale)
    if names:
        _run_isolated(config, names, workers, log, anew=False)
    return names


def _run_isolated(config, names: list[str], workers: int, log, anew: bool) -> None:
    target = config.results.folder
    target.mkdir(parents=True, exist_ok=True)
    code = CodeIndex()
    versions = {n: code.version(STEPS[n].run.__module__) for n in names}
    scratch = Path(tempfile.mkdtemp(prefix=".pipeline-", dir=target.parent))
    try:
        # the products of the steps that are not rerun, for the rerun steps that need them
        for product in sorted({p for n in names for p in _given(n)} - {p.name for n in names for p in STEPS[n].products}):
            dest = scratch / product
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(target / product, dest)
        records = _execute(names, (str(config.inputs), str(scratch), str(config.external)), workers, log, isolated=True)
        for n in names:
            for p in STEPS[n].products:
                dest = target / p.name
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.move(str(scratch / p.name), dest)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    _write_manifest(config, versions, records, anew)


def _write_manifest(config, versions: dict, records: dict, anew: bool) -> None:
    entries = {} if anew else dict(manifest.read(config.results.folder)["steps"])
    entries.update({n: {"code": versions[n], **records[n]} for n in records})
    manifest.write(config.results.folder, entries, keep=STEPS)


def _execute(names: list[str], folders: tuple[str, str, str], workers: int, log, isolated: bool = False) -> dict:
    pending = list(names)
    done: set[str] = set()
    records = {}
    if workers == 1:
        for n in pending:
            _, seconds, records[n] = _run_one(n, *folders, isolated)
            print(f"pipeline: {n} done ({seconds:.1f} s)", file=log)
        return records
    with ProcessPoolExecutor(max_workers=workers) as pool:
        running = {}
        while pending or running:
            ready = [n for n in pending if all(m in done or m not in names for m in STEPS[n].needs)]
            for n in ready[: max(0, workers - len(running))]:
                pending.remove(n)
                running[pool.submit(_run_one, n, *folders, isolated)] = n
            if not running:
                raise RuntimeError(f"pipeline cannot schedule {pending}")
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                n = running.pop(fut)
                _, seconds, records[n] = fut.result()  # re-raises a step's error
                done.add(n)
                print(f"pipeline: {n} done ({seconds:.1f} s)", file=log)
    return records


def record_current(config) -> dict[str, dict]:
    """Write the manifest of the store ``config.results`` from the files there, without running a step.

    A one-off for adopting a store that the current code and inputs produced (as the
    regeneration test proves): every product is hashed as it is. What a step reads is kept
    from its earlier entry, if it has one; else it is guessed from its code
    (:func:`frictionlib.book.staleness.static_reads`, more reads than a run logs), until its
    first run records it. Returns the entries written.
    """
    collect()
    folders = staleness.Folders(config.inputs, config.results.folder, config.external)
    code = CodeIndex()
    old = manifest.read(config.results.folder)["steps"]
    input_files = sorted(p.name for p in config.inputs.glob("*.json"))
    attributes = {**config.sources, "sections": [f"{stem}.json" for stem in config.sections]}
    entries = {}
    for n in order():
        module = STEPS[n].run.__module__
        scanned = [m for m in code.closure(module) if m != BookConfig.__module__]   # the reader itself reads all
        guessed, external = staleness.static_reads(scanned, code, input_files, attributes)
        entries[n] = staleness.snapshot(old.get(n), code.version(module), _given(n), [p.name for p in STEPS[n].products],
                                        folders, guessed, external)
    manifest.write(config.results.folder, entries, keep=STEPS)
    return entries


# ---------------------------------------------------------------------------------------------
# holding a regenerated folder against the stored one

def compare(stored: str | Path, fresh: str | Path, steps: Sequence[str] | None = None) -> list[str]:
    """Differences between the products of ``steps`` (default: all) in two folders; empty if they agree
    (:func:`frictionlib.book.compare.compare_products`)."""
    for name, folder in (("stored", stored), ("fresh", fresh)):
        if not Path(folder).is_dir():
            raise FileNotFoundError(f"{name} folder {folder} does not exist (compare needs two results folders)")
    collect()
    return compare_products(stored, fresh, [p for n in order(steps) for p in STEPS[n].products])


# ---------------------------------------------------------------------------------------------
# command line

def describe(stale: dict[str, list[str]], folder: Path) -> str:
    """The plan in words: each stale step with its reasons, or that nothing is stale."""
    if not stale:
        return f"pipeline: nothing is stale, the {len(STEPS)} steps' products in {folder} are current"
    lines = [f"pipeline: {len(stale)} of {len(STEPS)} steps are stale and rerun:"]
    lines += [f"  {n}: {'; '.join(why)}" for n, why in stale.items()]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m frictionlib.book.pipeline", description=__doc__.split("\n")[0])
    parser.add_argument("--inputs", help="folder of the input parameter sets (default: the package data)")
    parser.add_argument("--results", help="folder of the derived results (default: <inputs>/results)")
    parser.add_argument("--external", help="folder of the real data sets (default: <inputs>/external)")
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--plan", "--dry-run", action="store_true", help="print the stale steps and why, run nothing")
    what.add_argument("--force", action="store_true", help="rerun every step from scratch")
    what.add_argument("--only", nargs="+", metavar="STEP", help="run only these steps, in place")
    what.add_argument("--record-current", action="store_true",
                      help="one-off: write the manifest from the products there (a store the current code produced)")
    what.add_argument("--list", action="store_true", help="list the steps in dependency order and exit")
    what.add_argument("--compare", metavar="FOLDER",
                      help="compare the results folder with FOLDER (e.g. a fresh run) and exit")
    parser.add_argument("--workers", type=int, default=2, help="parallel worker processes (default 2)")
    args = parser.parse_args(argv)

    config = BookConfig.load(args.inputs, args.results, args.external)
    collect()
    folder = config.results.folder
    if args.list:
        for n in order():
            s = STEPS[n]
            needs = f" (needs {', '.join(s.needs)})" if s.needs else ""
            print(f"{n}{needs}: {', '.join(p.name for p in s.products)}")
        return 0
    if args.compare:
        if not Path(args.compare).is_dir():
            parser.error(f"--compare: no such folder {args.compare}")
        problems = compare(folder, args.compare)
        print("\n".join(problems) if problems else "the two folders agree")
        return 1 if problems else 0
    if args.record_current:
        entries = record_current(config)
        print(f"pipeline: recorded {len(entries)} steps from the files in {folder} into {manifest.MANIFEST_FILE}")
        return 0
    started = time.perf_counter()
    if args.force or args.only:
        ran = run(config, args.only, workers=args.workers, fresh=args.only is None)
    else:
        stale = plan(config)
        print(describe(stale, folder), flush=True)
        if args.plan or not stale:
            return 0
        ran = update(config, workers=args.workers, stale=stale)
    print(f"pipeline: {len(ran)} step(s) in {time.perf_counter() - started:.1f} s into {folder}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    # run the main of the imported module, not of this ``__main__`` copy: the step modules
    # register their steps in ``frictionlib.book.pipeline.STEPS``
    from frictionlib.book import pipeline as _pipeline

    sys.exit(_pipeline.main())
