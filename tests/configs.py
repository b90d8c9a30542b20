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


def starting_smc():
    """A hand-set switching SMC for tests that need one independent of the tuning (the starting values the
    book's tuning began from: F_s between the Coulomb and break-away levels, v1 = 1 mm/s)."""
    from frictionlib.controllers import SlidingModeParams

    return SlidingModeParams(mass=1.0, bandwidth=200.0, reaching_rate=0.5, static_friction=1.2,
                             presliding_uncertainty=1.5, sliding_uncertainty=0.35, presliding_velocity=1e-3,
                             boundary_layer=None, regime_velocity="measured")
