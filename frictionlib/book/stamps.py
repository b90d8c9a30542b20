"""Whether a chapter's stored outputs are current, so that ``make book`` re-executes only the chapters that changed.

A chapter's *stamp* has three sha256 digests: of its code cells (markdown cells and outputs
left out), of the code of every ``frictionlib`` module its cells import, directly or through
others (the pipeline's :class:`~frictionlib.book.manifest.CodeIndex`, so docstrings and
comments do not count), and of the folder ``data/`` (the inputs, the derived results, the
study, the real data sets: everything a chapter may read; the results' manifest is left out,
since no chapter reads it). ``make execute
NB=...`` records the stamp of the chapter it has just executed in ``chapters/stamps.json``
(committed with the notebooks); ``make book`` re-executes a chapter only when its stamp is
missing or differs, and every chapter with ``FORCE=1``::

    python -m frictionlib.book.stamps stale chapters/*.ipynb     # the chapters to re-execute (reasons on stderr)
    python -m frictionlib.book.stamps record chapters/01_derivation.ipynb
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Sequence

from frictionlib.book import manifest
from frictionlib.book.manifest import CodeIndex
from frictionlib.params import PACKAGE_DATA, read_json

__all__ = ["STAMPS_FILE", "stamp", "stale", "record", "main"]

#: the stamps' file, in the chapters' folder
STAMPS_FILE = "stamps.json"

#: what each part of a stamp covers (the reason printed when it differs)
PARTS = {"cells": "code cells changed", "code": "code of the imported modules changed", "data": "data/ changed"}


def _cells(notebook: Path) -> list[str]:
    try:
        nb = json.loads(notebook.read_text(encoding="utf-8"))
        cells = nb["cells"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{notebook}: not a readable notebook ({exc})") from None
    return ["".join(c["source"]) if isinstance(c["source"], list) else c["source"]
            for c in cells if c.get("cell_type") == "code"]


def stamp(notebook: str | Path, data: str | Path | None = None, code: CodeIndex | None = None) -> dict[str, str]:
    """The stamp of ``notebook`` now: ``{"cells", "code", "data"}`` digests (see the module docstring).

    data : the folder ``data/`` (default: the package data); code : the index of the package's modules
    """
    notebook = Path(notebook)
    code = CodeIndex() if code is None else code
    cells = _cells(notebook)
    # IPython's magics and shell lines are no Python: left out of the import scan
    source = "\n".join(line for cell in cells for line in cell.splitlines() if not line.lstrip().startswith(("%", "!")))
    modules = sorted({m for name in code.imports_of_source(source) for m in code.closure(name)})
    return {
        "cells": hashlib.sha256(json.dumps(cells).encode()).hexdigest(),
        "code": hashlib.sha256(json.dumps({m: code.digest(m) for m in modules}, sort_keys=True).encode()).hexdigest(),
        # the results' manifest says what they were computed from; the chapters read the results themselves
        "data": manifest.digest(PACKAGE_DATA if data is None else data, ignore=[f"results/{manifest.MANIFEST_FILE}"]),
    }


def _stamps_path(notebook: Path) -> Path:
    return notebook.parent / STAMPS_FILE


def _recorded(path: Path) -> dict:
    if not path.is_file():
        return {}
    d = read_json(path)
    if not isinstance(d, dict) or not all(isinstance(v, dict) for v in d.values()):
        raise ValueError(f"{path}: not a file of chapter stamps ({{notebook: {{part: digest}}}})")
    return d


def stale(notebooks: Sequence[str | Path], data: str | Path | None = None,
          code: CodeIndex | None = None) -> dict[str, str]:
    """``{notebook: reason}`` of the ``notebooks`` whose recorded stamp is missing or differs from their stamp now."""
    code = CodeIndex() if code is None else code
    out = {}
    for nb in notebooks:
        nb = Path(nb)
        recorded = _recorded(_stamps_path(nb)).get(nb.name)
        if recorded is None:
            out[str(nb)] = "no stamp recorded"
            continue
        now = stamp(nb, data, code)
        changed = [PARTS[k] for k in PARTS if recorded.get(k) != now[k]]
        if changed:
            out[str(nb)] = "; ".join(changed)
    return out


def record(notebooks: Sequence[str | Path], data: str | Path | None = None, code: CodeIndex | None = None) -> None:
    """Record the stamps of ``notebooks`` now (after they were executed), in their folder's stamps file."""
    code = CodeIndex() if code is None else code
    for nb in notebooks:
        nb = Path(nb)
        path = _stamps_path(nb)
        stamps = _recorded(path)
        stamps[nb.name] = stamp(nb, data, code)
        path.write_text(json.dumps(stamps, indent=1, sort_keys=True) + "\n", encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m frictionlib.book.stamps", description=__doc__.split("\n")[0])
    parser.add_argument("command", choices=["stale", "record"])
    parser.add_argument("notebooks", nargs="+")
    parser.add_argument("--all", action="store_true", help="with stale: every notebook (make book FORCE=1)")
    args = parser.parse_args(argv)
    if args.command == "record":
        record(args.notebooks)
        return 0
    reasons = {nb: "forced" for nb in args.notebooks} if args.all else stale(args.notebooks)
    for nb in args.notebooks:
        print(f"{nb}: {reasons[nb]}, re-executed" if nb in reasons else f"{nb}: current, not re-executed",
              file=sys.stderr)
    print(" ".join(nb for nb in args.notebooks if nb in reasons))
    return 0


if __name__ == "__main__":
    sys.exit(main())
