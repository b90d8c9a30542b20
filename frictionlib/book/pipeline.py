"""The one pipeline that produces the book's derived results, in dependency order.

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

Running it (``make results`` calls the first line)::

    python -m frictionlib.book.pipeline                     # every step, from scratch, into data/results
    python -m frictionlib.book.pipeline --results /tmp/r    # into another folder
    python -m frictionlib.book.pipeline --only table2       # one step, its needs read from the store
    python -m frictionlib.book.pipeline --list              # the steps in order

"From scratch" means: all steps run in dependency order into an empty
temporary folder, so no step can read a stale product, and each step runs in
a folder of its own holding only the products of the steps it needs (directly
or through them), so a step that reads a product it does not declare fails at
once; only when every step has succeeded are the products moved into the
results folder (files of the folder that no step produces, e.g. the study
store, are left alone).
Independent steps run in parallel worker processes (``--workers``, default 2,
the cores of the project's machine); every step is deterministic, so the
order of completion changes nothing.

:func:`compare` holds a regenerated folder against the stored one, product by
product, with the tolerance each product declares (:class:`Product`); the
test suite uses it so that a stale or corrupted result fails CI.
"""
from __future__ import annotations

import argparse
import importlib
import json
import math
import shutil
import sys
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

#: modules that declare pipeline steps (imported to collect them), one line each
STEP_MODULES = (
    "frictionlib.book.ch01_derivation.experiments",
    "frictionlib.book.ch02_friction_models.gms_identification",
    "frictionlib.book.ch02_friction_models.phenomena",
    "frictionlib.book.ch03_smc_tuning.steps",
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
        the default is what a rerun of deterministic code on the same platform gives
        (bit-identical numbers printed with 10 significant figures)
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


def producer_of(product: str) -> str | None:
    """The step that produces ``product`` (None if no step does)."""
    for s in collect().values():
        if any(p.name == product for p in s.products):
            return s.name
    return None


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


def _run_one(name: str, inputs: str, results: str, external: str, isolated: bool = False) -> tuple[str, float]:
    """Run one step in this process (also the worker entry point): the configuration is rebuilt from its folders.

    isolated : run the step in a folder of its own that holds only the products of the steps it
        needs (directly or not), then move its products into ``results``; a step that reads a
        product it does not declare a need for fails at once, whatever the order of the run.
    """
    from frictionlib.book.config import BookConfig

    collect()
    folder = Path(results)
    if isolated:
        folder = Path(tempfile.mkdtemp(prefix=f".step-{name}-", dir=results))
        for need in upstream(name):
            for p in STEPS[need].products:
                source, dest = Path(results) / p.name, folder / p.name
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, dest)
    try:
        config = BookConfig.load(inputs, folder, external)
        started = time.perf_counter()
        STEPS[name].run(config)
        seconds = time.perf_counter() - started
        missing = [p.name for p in STEPS[name].products if not config.results.exists(p.name)]
        if missing:
            raise RuntimeError(f"pipeline step {name!r} did not write its product(s) {missing}")
        if isolated:
            for p in STEPS[name].products:
                dest = Path(results) / p.name
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.move(str(folder / p.name), dest)
    finally:
        if isolated:
            shutil.rmtree(folder, ignore_errors=True)
    return name, seconds


def run(config, steps: Sequence[str] | None = None, workers: int = 2, fresh: bool = True,
        log=sys.stderr) -> list[str]:
    """Run ``steps`` (default: all) and what they need, in dependency order; returns the steps run.

    fresh : run every needed step into an empty temporary folder and move the products
        into ``config.results`` at the end (from scratch). With ``fresh=False`` only the
        named ``steps`` run, in place, reading their needs from the store.
    workers : parallel worker processes for independent steps (1 = in this process)
    """
    collect()
    if steps is not None:
        for n in steps:
            if n not in STEPS:
                raise KeyError(f"no pipeline step {n!r}; the steps are {sorted(STEPS)}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    names = order(steps) if fresh else list(steps if steps is not None else order())
    target = config.results.folder
    target.mkdir(parents=True, exist_ok=True)
    if fresh:
        scratch = Path(tempfile.mkdtemp(prefix=".pipeline-", dir=target.parent))
    else:
        scratch = target
    folders = (str(config.inputs), str(scratch), str(config.external))
    try:
        _execute(names, folders, workers, log, isolated=fresh)
        if fresh:
            for n in names:
                for p in STEPS[n].products:
                    dest = target / p.name
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    shutil.move(str(scratch / p.name), dest)
    finally:
        if fresh:
            shutil.rmtree(scratch, ignore_errors=True)
    return names


def _execute(names: list[str], folders: tuple[str, str, str], workers: int, log, isolated: bool = False) -> None:
    pending = list(names)
    done: set[str] = set()
    if workers == 1:
        for n in pending:
            _, seconds = _run_one(n, *folders, isolated)
            print(f"pipeline: {n} done ({seconds:.1f} s)", file=log)
        return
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
                _, seconds = fut.result()  # re-raises a step's error
                done.add(n)
                print(f"pipeline: {n} done ({seconds:.1f} s)", file=log)


# ---------------------------------------------------------------------------------------------
# holding a regenerated folder against the stored one

def compare(stored: str | Path, fresh: str | Path, steps: Sequence[str] | None = None) -> list[str]:
    """Differences between the products of ``steps`` (default: all) in two folders; empty if they agree."""
    collect()
    stored, fresh = Path(stored), Path(fresh)
    problems: list[str] = []
    for n in order(steps):
        for p in STEPS[n].products:
            a, b = stored / p.name, fresh / p.name
            if not a.is_file():
                problems.append(f"{p.name}: not in the stored results {stored}")
            elif not b.is_file():
                problems.append(f"{p.name}: not regenerated")
            else:
                problems += [f"{p.name}: {d}" for d in _compare_file(a, b, p)]
    return problems


def _compare_file(a: Path, b: Path, p: Product) -> list[str]:
    suffix = a.suffix.lower()
    if suffix == ".csv":
        return _compare_csv(a, b, p)
    if suffix == ".json":
        try:
            return _compare_json(json.loads(a.read_text()), json.loads(b.read_text()), p, "")
        except json.JSONDecodeError as exc:
            return [f"not valid JSON ({exc})"]
    if suffix == ".png":
        return _compare_png(a, b, p)
    return [] if a.read_bytes() == b.read_bytes() else ["bytes differ"]


def _compare_csv(a: Path, b: Path, p: Product) -> list[str]:
    import numpy as np
    import pandas as pd

    try:
        x, y = pd.read_csv(a), pd.read_csv(b)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        return [f"not a readable CSV ({exc})"]
    if list(x.columns) != list(y.columns):
        return [f"columns differ: {list(x.columns)} vs {list(y.columns)}"]
    if len(x) != len(y):
        return [f"{len(x)} rows stored, {len(y)} regenerated"]
    out = []
    for col in x.columns:
        u, v = x[col], y[col]
        if pd.api.types.is_numeric_dtype(u) and pd.api.types.is_numeric_dtype(v):
            u, v = u.to_numpy(float), v.to_numpy(float)
            same = np.isclose(u, v, rtol=p.rtol, atol=p.atol, equal_nan=True) | (u == v)
            if not same.all():
                i = int(np.flatnonzero(~same)[0])
                out.append(f"column {col!r} differs in {int((~same).sum())} row(s), first row {i}: "
                           f"stored {u[i]!r}, regenerated {v[i]!r} (rtol {p.rtol:g})")
        else:
            diff = u.fillna("").astype(str).to_numpy() != v.fillna("").astype(str).to_numpy()
            if diff.any():
                i = int(np.flatnonzero(diff)[0])
                out.append(f"column {col!r} differs in {int(diff.sum())} row(s), first row {i}: "
                           f"stored {u.iloc[i]!r}, regenerated {v.iloc[i]!r}")
    return out


def _compare_json(x, y, p: Product, where: str) -> list[str]:
    here = where or "(top)"
    if isinstance(x, bool) or isinstance(y, bool) or not (
            isinstance(x, (int, float)) and isinstance(y, (int, float))):
        if type(x) is not type(y) and not (isinstance(x, (int, float)) and isinstance(y, (int, float))):
            return [f"{here}: stored {x!r}, regenerated {y!r}"]
    if isinstance(x, dict):
        if set(x) != set(y):
            return [f"{here}: keys differ: {sorted(set(x) ^ set(y))}"]
        return [d for k in x for d in _compare_json(x[k], y[k], p, f"{where}.{k}")]
    if isinstance(x, list):
        if len(x) != len(y):
            return [f"{here}: {len(x)} items stored, {len(y)} regenerated"]
        return [d for i, (u, v) in enumerate(zip(x, y)) for d in _compare_json(u, v, p, f"{where}[{i}]")]
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        if x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y)):
            return []
        if math.isfinite(x) and math.isfinite(y) and abs(x - y) <= p.atol + p.rtol * abs(y):
            return []
        return [f"{here}: stored {x!r}, regenerated {y!r} (rtol {p.rtol:g})"]
    return [] if x == y else [f"{here}: stored {x!r}, regenerated {y!r}"]


def _compare_png(a: Path, b: Path, p: Product) -> list[str]:
    import matplotlib.image
    import numpy as np

    x, y = matplotlib.image.imread(a), matplotlib.image.imread(b)
    if x.shape != y.shape:
        return [f"image sizes differ: {x.shape} vs {y.shape}"]
    worst = float(np.max(np.abs(x.astype(float) - y.astype(float)))) if x.size else 0.0
    return [] if worst <= p.atol else [f"pixels differ by up to {worst:.3g} (atol {p.atol:g})"]


# ---------------------------------------------------------------------------------------------
# command line

def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m frictionlib.book.pipeline", description=__doc__.split("\n")[0])
    parser.add_argument("--inputs", help="folder of the input parameter sets (default: the package data)")
    parser.add_argument("--results", help="folder of the derived results (default: <inputs>/results)")
    parser.add_argument("--external", help="folder of the real data sets (default: <inputs>/external)")
    parser.add_argument("--only", nargs="+", metavar="STEP", help="run only these steps, in place")
    parser.add_argument("--workers", type=int, default=2, help="parallel worker processes (default 2)")
    parser.add_argument("--list", action="store_true", help="list the steps in dependency order and exit")
    parser.add_argument("--compare", metavar="FOLDER",
                        help="compare the results folder with FOLDER (e.g. a fresh run) and exit")
    args = parser.parse_args(argv)
    from frictionlib.book.config import BookConfig

    config = BookConfig.load(args.inputs, args.results, args.external)
    collect()
    if args.list:
        for n in order():
            s = STEPS[n]
            needs = f" (needs {', '.join(s.needs)})" if s.needs else ""
            print(f"{n}{needs}: {', '.join(p.name for p in s.products)}")
        return 0
    if args.compare:
        problems = compare(config.results.folder, args.compare)
        print("\n".join(problems) if problems else "the two folders agree")
        return 1 if problems else 0
    started = time.perf_counter()
    ran = run(config, args.only, workers=args.workers, fresh=args.only is None)
    print(f"pipeline: {len(ran)} step(s) in {time.perf_counter() - started:.1f} s into {config.results.folder}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    # run the main of the imported module, not of this ``__main__`` copy: the step modules
    # register their steps in ``frictionlib.book.pipeline.STEPS``
    from frictionlib.book import pipeline as _pipeline

    sys.exit(_pipeline.main())
