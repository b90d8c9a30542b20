"""Which pipeline steps are stale, and why: the manifest held against the files and code of now.

A step is stale when its manifest entry (:mod:`frictionlib.book.manifest`) no longer matches:
an input file or a real data set it read has other bytes, a module of its code version has
other code, an upstream product it was given has other bytes, one of its products is missing or
was modified, or it has no entry at all; and a step that needs a stale step (directly or
through others) is stale too. :func:`plan` gives every stale step with its reasons, in
dependency order; :func:`snapshot` what a recorded entry would hold for the files of now,
assuming the reads of ``reads`` (the one-off adoption of a store, ``--record-current``).
"""
from __future__ import annotations

import ast
from pathlib import Path
from typing import Mapping, Sequence

from frictionlib.book import manifest as _manifest
from frictionlib.book.manifest import CodeIndex

__all__ = ["Folders", "plan", "reasons", "snapshot", "static_reads", "upstream_products", "upstream_steps"]


class Folders:
    """The three folders of a run (inputs, results, real data), with the file digests cached for one pass."""

    def __init__(self, inputs: str | Path, results: str | Path, external: str | Path):
        self.inputs, self.results, self.external = Path(inputs), Path(results), Path(external)
        self._cache: dict[Path, str | None] = {}

    def digest(self, kind: str, name: str) -> str | None:
        """The digest of ``name`` in the folder ``kind`` (inputs, results or external); None if it is missing."""
        path = getattr(self, kind) / name
        if path not in self._cache:
            self._cache[path] = _manifest.digest(path) if path.exists() else None
        return self._cache[path]


def _changes(label: str, recorded: Mapping[str, str], now: Mapping[str, str | None]) -> list[str]:
    out = []
    for name in sorted(set(recorded) | set(now)):
        if name not in recorded:
            out.append(f"{label} {name} is new")
        elif name not in now:
            out.append(f"{label} {name} is no longer used")
        elif now[name] == recorded[name]:
            continue
        elif now[name] is None:
            out.append(f"{label} {name} missing")
        else:
            out.append(f"{label} {name} changed")
    return out


def reasons(entry: Mapping | None, code: Mapping[str, str], upstream: Sequence[str], products: Sequence[str],
            folders: Folders) -> list[str]:
    """Why the step recorded as ``entry`` is stale (empty if it is current).

    code : the step's code version now (:meth:`CodeIndex.version`)
    upstream, products : the product names of its upstream steps and its own, as declared now
    """
    if entry is None:
        return ["no manifest entry"]
    out = []
    inputs = entry.get("inputs", {})
    out += _changes("input", inputs, {n: folders.digest("inputs", n) for n in inputs})
    external = entry.get("external", {})
    out += _changes("real data", external, {n: folders.digest("external", n) for n in external})
    changed = [m for m in sorted(set(code) | set(entry.get("code", {}))) if entry.get("code", {}).get(m) != code.get(m)]
    if changed:
        shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3 else "")
        out.append(f"code of {shown} changed")
    out += _changes("upstream product", entry.get("upstream", {}), {n: folders.digest("results", n) for n in upstream})
    recorded = entry["products"]
    for name in products:
        now = folders.digest("results", name)
        if name not in recorded:
            out.append(f"product {name} not recorded")
        elif now is None:
            out.append(f"product {name} missing")
        elif now != recorded[name]:
            out.append(f"product {name} modified")
    return out


def plan(steps: Mapping, order: Sequence[str], recorded: Mapping[str, Mapping], folders: Folders,
         code: CodeIndex) -> dict[str, list[str]]:
    """``{step: reasons}`` of every stale step, in the dependency ``order``.

    steps : the registry (``name -> Step``: ``needs``, ``products``, ``run.__module__``)
    recorded : the manifest's entries, ``{step: entry}``
    """
    stale: dict[str, list[str]] = {}
    for name in order:
        s = steps[name]
        own = reasons(recorded.get(name), code.version(s.run.__module__), upstream_products(steps, name),
                      [p.name for p in s.products], folders)
        rerun = [u for u in sorted(s.needs) if u in stale]
        if rerun:
            own.append(f"upstream step{'s' if len(rerun) > 1 else ''} {', '.join(rerun)} rerun")
        if own:
            stale[name] = own
    return stale


def upstream_steps(steps: Mapping, name: str) -> list[str]:
    """Every step ``name`` needs, directly or through its needs (sorted)."""
    seen: set[str] = set()
    todo = list(steps[name].needs)
    while todo:
        n = todo.pop()
        if n not in seen:
            seen.add(n)
            todo.extend(steps[n].needs)
    return sorted(seen)


def upstream_products(steps: Mapping, name: str) -> list[str]:
    """The products a step is given: those of every step it needs, directly or not."""
    return sorted(p.name for u in upstream_steps(steps, name) for p in steps[u].products)


# ---------------------------------------------------------------------------------------------
# adopting an existing store


def static_reads(module_names: Sequence[str], code: CodeIndex, input_files: Sequence[str],
                 attributes: Mapping[str, Sequence[str]]) -> tuple[set[str], bool]:
    """The inputs a step may read, guessed from its code (for a store adopted without a run).

    An input ``name.json`` counts as read when the string ``"name"`` (or ``"name.json"``) is a
    literal anywhere in the step's code closure, a configuration attribute (``attributes``:
    attribute -> its input files) when the attribute is taken anywhere (``x.setup``), and the
    real data sets when ``external_path`` is called. It errs towards more reads than a run logs
    (a string such as ``"noise"`` is also a column name), which only makes the step stale more
    often, until its first real run records what it read. Returns ``(inputs, reads_external)``.
    """
    literals: set[str] = set()
    names: set[str] = set()
    for module in module_names:
        for node in ast.walk(code.tree(module)):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                literals.add(node.value)
            elif isinstance(node, ast.Attribute):
                names.add(node.attr)
            elif isinstance(node, ast.Name):
                names.add(node.id)
    reads = {f for f in input_files if f in literals or f.removesuffix(".json") in literals}
    for attribute, files in attributes.items():
        if attribute in names:
            reads.update(files)
    return reads, "external_path" in names


def snapshot(entry_reads: Mapping | None, code: Mapping[str, str], upstream: Sequence[str], products: Sequence[str],
             folders: Folders, guessed_inputs: set[str], guessed_external: bool) -> dict:
    """A manifest entry for the files of now (the one-off adoption of a store computed by the current code).

    The reads (inputs, real data) are those of ``entry_reads`` (an earlier entry), else the guess of
    :func:`static_reads`; every product must be there.
    """
    if entry_reads is not None:
        inputs, external = sorted(entry_reads.get("inputs", {})), sorted(entry_reads.get("external", {}))
    else:
        inputs = sorted(guessed_inputs)
        external = ["."] if guessed_external and folders.external.is_dir() else []
    missing = [p for p in list(upstream) + list(products) if folders.digest("results", p) is None]
    if missing:
        raise FileNotFoundError(f"cannot record the store {folders.results}: it lacks {missing}")
    return {
        "code": dict(code),
        "inputs": {n: folders.digest("inputs", n) for n in inputs if folders.digest("inputs", n) is not None},
        "external": {n: folders.digest("external", n) for n in external if folders.digest("external", n) is not None},
        "upstream": {n: folders.digest("results", n) for n in upstream},
        "products": {n: folders.digest("results", n) for n in products},
    }
