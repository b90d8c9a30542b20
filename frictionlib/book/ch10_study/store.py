"""The study's store: one record per setup, keyed by a hash of the setup, the shared inputs and the code version.

``<folder>/records/<key>.json`` holds ``{"key", "setup", "record"}``. The key
is the SHA-256 of the setup, of every shared input of the evaluation (the
study's settings, the identified GMS, the v1 law, the loop constants: the
:class:`~.evaluate.StudyBase`) and of :data:`frictionlib.book.ch10_study.CODE_VERSION`,
so a record is reused only for the very computation that produced it: an
interrupted study resumes where it stopped, a repeated one recomputes
nothing, and a change of any input recomputes everything it touches. Each
record is written to a temporary file and renamed into place, so a killed
writer never leaves half a record. Floats are stored with ``repr`` precision
(JSON), so a record read back is bit-identical to the one computed.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path


from frictionlib.book.ch10_study import CODE_VERSION
from frictionlib.params import jsonable

__all__ = ["setup_key", "StudyStore", "MANIFEST", "read_manifest"]


def setup_key(setup: dict, base) -> str:
    """The record key of a setup (see the module docstring)."""
    text = json.dumps({"setup": jsonable(setup), "base": jsonable(base), "code": CODE_VERSION}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class StudyStore:
    """The records of a study in ``folder`` (created on first write)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.records = self.folder / "records"

    def path(self, key: str) -> Path:
        return self.records / f"{key}.json"

    def has(self, key: str) -> bool:
        return self.path(key).is_file()

    def write(self, key: str, setup: dict, record: dict) -> None:
        self.records.mkdir(parents=True, exist_ok=True)
        tmp = self.records / f".{key}.{os.getpid()}.tmp"
        tmp.write_text(json.dumps({"key": key, "setup": jsonable(setup), "record": jsonable(record)},
                                  sort_keys=True))
        os.replace(tmp, self.path(key))

    def read(self, key: str) -> dict:
        """The record of ``key``; an error naming the store if it is missing."""
        if not self.has(key):
            raise FileNotFoundError(f"the study store {self.folder} has no record {key} (run `make study`)")
        return json.loads(self.path(key).read_text())["record"]

    def keys(self) -> list[str]:
        return sorted(p.stem for p in self.records.glob("*.json")) if self.records.is_dir() else []

    def product(self, name: str) -> Path:
        """Path of a derived product of the study (a table the chapter reads)."""
        return self.folder / name


#: the study folder's index: the code version, the number of setups and the record key of each (``report``)
MANIFEST = "manifest.json"


def read_manifest(folder) -> dict:
    """The manifest of a stored study, or a clear error naming the file and the command that writes it."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: run `make study`")
    return json.loads(path.read_text())
