"""Parameter sets and their JSON files.

A parameter set is a frozen dataclass whose ``__post_init__`` validates every
field (see :mod:`frictionlib.validation`). :class:`ParameterSet` maps it to
and from JSON. Files are always named explicitly: the book's input sets live
in the package data folder ``frictionlib/data`` (the repository's ``data/``,
shipped in the wheel and found with ``importlib.resources``), and the
book's configuration (``frictionlib.book.config``) is the one place that says
which folder is read.

:func:`read_json` is the one JSON reader: a missing file, a truncated or
malformed file and a missing key all raise an error that names the file (and
the key).
"""
from __future__ import annotations

import dataclasses
import importlib.resources
import json
from pathlib import Path

import numpy as np

__all__ = ["ParameterSet", "read_json", "write_json", "jsonable", "PACKAGE_DATA"]

#: the input parameter sets shipped with the package (the repository's ``data/``)
PACKAGE_DATA = Path(str(importlib.resources.files("frictionlib") / "data"))

def read_json(path: str | Path, key: str | None = None):
    """The parsed JSON of ``path`` (optionally its entry ``key``), with errors that name the file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} does not exist") from None
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    if key is None:
        return d
    if not isinstance(d, dict) or key not in d:
        raise KeyError(f"{path} has no entry {key!r}")
    return d[key]


def write_json(path: str | Path, d) -> Path:
    """Write ``d`` as indented JSON (numpy values converted), creating the folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        json.dump(jsonable(d), fh, indent=2)
        fh.write("\n")
    return path


def jsonable(value):
    """``value`` with numpy arrays/scalars and dataclasses turned into JSON types."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    return value


class ParameterSet:
    """Mixin for dataclass parameter sets: dict/JSON round trip."""

    @classmethod
    def from_dict(cls, d: dict, source: str | None = None):
        """Build from a dict; ``source`` (a file name) is quoted in the errors."""
        where = f"{source}: " if source else ""
        if not isinstance(d, dict):
            raise TypeError(f"{where}{cls.__name__} needs a JSON object, got {type(d).__name__}")
        fields = dataclasses.fields(cls)
        names = {f.name for f in fields}
        unknown = set(d) - names - {"description"}
        if unknown:
            raise ValueError(f"{where}{cls.__name__}: unknown parameter(s) {sorted(unknown)}")
        required = {f.name for f in fields if f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING and f.init}
        missing = required - set(d)
        if missing:
            raise ValueError(f"{where}{cls.__name__}: missing parameter(s) {sorted(missing)}")
        try:
            return cls(**{k: v for k, v in d.items() if k in names})
        except (TypeError, ValueError) as exc:
            if source is None:
                raise
            raise type(exc)(f"{where}{exc}") from exc

    def to_dict(self) -> dict:
        """The parameter set as JSON-ready values (:func:`jsonable`)."""
        return jsonable(self)
