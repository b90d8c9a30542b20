"""The reader's path of the README's "Change a setting and rerun a chapter", on a scratch clone.

A copy of the package, ``data/`` and chapter 1 in a temporary folder (the tree is never
touched): edit one setting, the pipeline's plan names the one step that reads it, ``make
results``' command reruns that step alone, and chapter 1 re-executed with nbconvert (the
command ``make execute`` runs) prints the new value.
"""
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from frictionlib.book.manifest import CodeIndex
from frictionlib.params import PACKAGE_DATA

REPO = CodeIndex().root
CHAPTER = "01_derivation.ipynb"


@pytest.fixture
def clone(tmp_path):
    root = tmp_path / "clone"
    shutil.copytree(REPO / "frictionlib", root / "frictionlib", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    (root / "data").mkdir()
    for path in PACKAGE_DATA.glob("*.json"):
        shutil.copy(path, root / "data" / path.name)
    for folder in ("results", "external"):
        shutil.copytree(PACKAGE_DATA / folder, root / "data" / folder)
    (root / "chapters").mkdir()
    shutil.copy(REPO / "chapters" / CHAPTER, root / "chapters" / CHAPTER)
    return root


def _run(clone, *args, timeout=600):
    env = {**os.environ, "PYTHONPATH": str(clone), "PYTHONHASHSEED": "0",
           "MPLBACKEND": "module://matplotlib_inline.backend_inline"}
    done = subprocess.run([sys.executable, *args], cwd=clone, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, f"{args} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout + done.stderr


def test_change_a_setting_and_rerun_a_chapter(clone, tmp_path):
    pipeline = ["-m", "frictionlib.book.pipeline"]
    # the clone's package must be the one that runs (its data/ is the clone's)
    assert str(clone) in _run(clone, "-c", "import frictionlib; print(frictionlib.__file__)")
    # start from a current manifest whatever the state of the committed one (that is another test's job)
    _run(clone, *pipeline, "--record-current")
    assert "nothing is stale" in _run(clone, *pipeline, "--plan")

    settings = clone / "data" / "derivation_check.json"
    d = json.loads(settings.read_text())
    assert d["mass"] == 1.0
    settings.write_text(json.dumps({**d, "mass": 1.5}, indent=2))

    plan = _run(clone, *pipeline, "--plan")
    assert re.search(r"1 of \d+ steps are stale", plan) and "derivation: input derivation_check.json changed" in plan
    ran = _run(clone, *pipeline, "--workers", "1")
    assert re.findall(r"pipeline: (\w+) done", ran) == ["derivation"]
    assert "nothing is stale" in _run(clone, *pipeline, "--plan")

    out = tmp_path / "executed"
    _run(clone, "-m", "nbconvert", "--to", "notebook", "--execute", "--output-dir", str(out),
         "--ExecutePreprocessor.timeout=600", "--ExecutePreprocessor.record_timing=False",
         "--ExecutePreprocessor.kernel_name=python3", f"chapters/{CHAPTER}")
    printed = "".join(
        "".join(o.get("text", "")) for c in json.loads((out / CHAPTER).read_text())["cells"]
        for o in c.get("outputs", []) if o.get("name") == "stdout")
    assert "glue plant_mass = 1.5" in printed
    stored = (clone / "chapters" / CHAPTER).read_text()
    assert "glue plant_mass = 1\\n" in stored, "the stored chapter printed the old value"
