"""What the loaders of :mod:`frictionlib.datasets` share: the file error and unit conversion.

Every problem found in a data file raises :class:`DataFileError`, a
``ValueError`` whose message starts with ``<file>:<line>:`` (1-based line
numbers, as an editor shows them), so a malformed, truncated or wrong-unit
file is located at once.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

#: factors to SI of the units the loaders accept, per physical quantity
UNIT_FACTORS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "force": {"N": 1.0, "mN": 1e-3, "uN": 1e-6},
}


class DataFileError(ValueError):
    """A data file that does not have the expected content.

    ``path`` is the file as given, ``line`` the 1-based line (``None`` when
    the problem concerns the whole file, e.g. a missing row count).
    """

    def __init__(self, path, line: int | None, message: str):
        self.path = str(path)
        self.line = line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


def as_path(name: str, value) -> Path:
    """``value`` as a :class:`~pathlib.Path` (a ``TypeError`` naming ``name`` otherwise)."""
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {type(value).__name__}")
    return Path(value)


def read_lines(path: Path) -> list[str]:
    """The file's lines without line endings (LF or CRLF); a missing or non-text file is a DataFileError."""
    if not path.is_file():
        raise DataFileError(path, None, "no such file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DataFileError(path, None, f"not a UTF-8 text file ({exc.reason} at byte {exc.start})") from exc
    return text.splitlines()


#: the file beside the data that states each file's sample count and checksum (its provenance)
MANIFEST = "manifest.json"


def manifest_entry(path: Path) -> dict | None:
    """The entry of ``path`` in the :data:`MANIFEST` of its folder (``samples``, ``sha256``); ``None`` if the folder
    has no manifest or it does not list the file. A malformed manifest is a DataFileError naming it."""
    manifest = path.parent / MANIFEST
    if not manifest.is_file():
        return None
    try:
        files = json.loads(manifest.read_text(encoding="utf-8"))["files"]
        entry = files.get(path.name)
        if entry is not None and not (isinstance(entry.get("samples"), int) and isinstance(entry.get("sha256"), str)):
            raise ValueError(f"entry {path.name!r} needs an integer 'samples' and a string 'sha256'")
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise DataFileError(manifest, None, f"not a valid manifest ({exc})") from None
    return entry


def check_manifest(path: Path, entry: dict | None) -> None:
    """The file's bytes must have the SHA-256 of its manifest entry (after the content checks, which say more)."""
    if entry is not None and hashlib.sha256(path.read_bytes()).hexdigest() != entry["sha256"]:
        raise DataFileError(path, None, f"the file differs from the one its {MANIFEST} describes (SHA-256 "
                                        f"mismatch): an edited or corrupted copy")


def unit_factor(path, line: int, column: str, quantity: str, unit: str) -> float:
    """The factor that converts ``unit`` of ``quantity`` to SI, or a DataFileError naming the column."""
    factors = UNIT_FACTORS[quantity]
    if unit not in factors:
        raise DataFileError(path, line, f"column {column!r} has unit {unit!r}; a {quantity} in one of "
                                        f"{sorted(factors)} is expected")
    return factors[unit]


def parse_float(path, line: int, column: str, text: str) -> float:
    """``text`` as a finite float, or a DataFileError naming line and column."""
    try:
        value = float(text)
    except ValueError:
        raise DataFileError(path, line, f"column {column!r}: {text!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise DataFileError(path, line, f"column {column!r}: {text!r} is not a finite number")
    return value


def check_uniform_time(path, first_line: int, time_s, period_s: float, tolerance_s: float) -> None:
    """Time strictly increasing in steps of ``period_s`` (within ``tolerance_s``); the error names the first bad line.

    ``first_line`` is the file line of sample 0.
    """
    for k in range(1, len(time_s)):
        step = time_s[k] - time_s[k - 1]
        if step <= 0:
            raise DataFileError(path, first_line + k, f"time {time_s[k]:g} s does not increase "
                                                      f"(previous sample {time_s[k - 1]:g} s)")
        if abs(step - period_s) > tolerance_s:
            raise DataFileError(path, first_line + k, f"time step {step * 1e3:g} ms differs from the sampling "
                                                      f"period {period_s * 1e3:g} ms")
