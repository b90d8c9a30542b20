"""The book's chapters as the convention tests read them (stored notebooks, cells, outputs).

:data:`CONVERTED` lists the chapters written to the reader conventions of the
README ("How to write a chapter"): fingerprints and glue check lines hidden
with ``remove-stdout``, every prose number glued, tables through
``display.table(df, name=..., caption=...)``, figures in the book's style.
The convention tests (test_glue, test_prose_numbers, test_chapter_conventions)
and the content checks of test_browser apply to these chapters. The list grows
as each chapter's owner converts it, until it holds every chapter.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHAPTERS = ROOT / "chapters"

#: chapters that follow the reader conventions; grows to all chapters (see the module docstring)
CONVERTED = ["scorecard", "01_derivation", "02_friction_models", "03_smc_tuning", "03b_readings", "04_v1_design", "05_noise_robustness",
             "06_boundary_layer", "07_identification", "08_adaptive_smc", "09_real_friction", "10_study"]

#: a line a figure fingerprint prints (frictionlib.book.plotting.figure_fingerprint)
FINGERPRINT_LINE = re.compile(r"^\[.*\] .*: (x\(n=\d+ |x=\[|image: n=)")
#: a check line frictionlib.book.display.glue prints
GLUE_LINE = re.compile(r"^glue (?P<name>[A-Za-z][A-Za-z0-9_]*) = (?P<value>.*)$")


#: a MyST target label line, ``(sec-figure7)=``
LABEL_LINE = re.compile(r"^\((?P<label>[A-Za-z][\w-]*)\)=\s*$", re.M)


def section_labels(nb: dict) -> set[str]:
    """The target labels (``(label)=``) of a stored notebook's markdown cells."""
    return {m["label"] for c in nb["cells"] if c["cell_type"] == "markdown"
            for m in LABEL_LINE.finditer(text(c["source"]))}


def chapter_names() -> list[str]:
    """Every chapter of the book (the notebooks in chapters/)."""
    return sorted(p.stem for p in CHAPTERS.glob("*.ipynb"))


def notebook_path(name: str) -> Path:
    return CHAPTERS / f"{name}.ipynb"


def load(path: Path) -> dict:
    return json.loads(Path(path).read_text())


def text(value) -> str:
    """A notebook field (a string or a list of lines) as one string."""
    return "".join(value) if isinstance(value, list) else str(value)


def stdout(cell: dict) -> str:
    return "".join(text(o.get("text", "")) for o in cell.get("outputs", [])
                   if o.get("output_type") == "stream" and o.get("name") == "stdout")


def tags(cell: dict) -> set[str]:
    return set(cell.get("metadata", {}).get("tags", []))


def glue_records(cell: dict) -> dict[str, str]:
    """The glue records a code cell stores: name -> text/plain of the glued value."""
    records = {}
    for output in cell.get("outputs", []):
        scrapbook = output.get("metadata", {}).get("scrapbook")
        if scrapbook:
            prefix = scrapbook.get("mime_prefix", "")
            records[scrapbook["name"]] = text(output["data"][prefix + "text/plain"])
    return records


def glue_lines(cell: dict) -> dict[str, str]:
    """The glue check lines a code cell printed: name -> printed value."""
    return {m["name"]: m["value"] for m in map(GLUE_LINE.match, stdout(cell).splitlines()) if m}


def run_nbval(notebook: Path) -> subprocess.CompletedProcess:
    """nbval over one notebook (a copy in a temporary folder, say), as ``make test`` runs it."""
    return subprocess.run(
        [sys.executable, "-m", "pytest", "--nbval", "--nbval-current-env",
         "--nbval-sanitize-with", str(ROOT / "tests" / "sanitize.cfg"), str(notebook), "-q", "-p", "no:cacheprovider"],
        cwd=Path(notebook).parent, capture_output=True, text=True, timeout=600,
        env={**os.environ, "PYTHONHASHSEED": "0"},
    )
