"""Configurations for the tests: the book's inputs copied into a temporary folder, optionally edited,
with a results folder holding copies of chosen stored products (tests write nothing into the tree)."""
from __future__ import annotations

import json
import shutil

from frictionlib.book.config import BookConfig
from frictionlib.params import PACKAGE_DATA


def copied_config(tmp_path, edit=None, products=()):
    """The book's input files copied to ``tmp_path/inputs`` (``edit(stem, dict)`` may change each, in place
    or by returning a new dict), ``tmp_path/results`` with copies of the named stored ``products``, and the
    :class:`~frictionlib.book.config.BookConfig` that reads them."""
    folder, results = tmp_path / "inputs", tmp_path / "results"
    folder.mkdir()
    results.mkdir()
    for path in PACKAGE_DATA.glob("*.json"):
        d = json.loads(path.read_text())
        if edit is not None:
            d = edit(path.stem, d) or d
        (folder / path.name).write_text(json.dumps(d))
    stored = BookConfig.load().results
    for name in products:
        shutil.copy(stored.path(name), results / name)
    return BookConfig.load(folder, results)
