"""The paper's published numbers (``data/paper_results.json``), validated by the parameter sets' own mechanism.

The paper's numbers are a target the scorecard and the chapters compare against, never an input of a
computation. They are read once by :class:`~frictionlib.book.config.BookConfig` and checked here: each
table row is a :class:`PaperErrors` (an RMS and a maximum tracking error in mm, finite and positive, the
maximum at least the RMS), each table holds the schemes the paper reports, and the boundary layer's
thickness is positive. A mistyped or negative number is refused at load time with the file, the entry and
the field in the message, so a verdict can never rest on a number the paper does not print.
"""
from __future__ import annotations

import json
import types
from dataclasses import dataclass
from typing import Mapping

from frictionlib.params import ParameterSet
from frictionlib.validation import positive

__all__ = ["PaperErrors", "TABLES", "validate_paper", "as_printed", "PAPER_UNIT"]

#: the unit the paper prints its tracking errors in (``paper_results.json`` holds them so)
PAPER_UNIT = "mm"


@dataclass(frozen=True)
class PaperErrors(ParameterSet):
    """One row of the paper's tables: RMS and maximum tracking error [mm], as the paper prints them."""

    rms_error_mm: float
    max_error_mm: float

    def __post_init__(self):
        rms = positive("rms_error_mm", self.rms_error_mm)
        mx = positive("max_error_mm", self.max_error_mm)
        if mx < rms:
            raise ValueError(f"max_error_mm ({mx}) must be at least rms_error_mm ({rms})")


#: the paper's tables and the rows each must hold (the paper's own scheme names)
TABLES = {"table2": ("P", "P+FF", "SMC"), "table3": ("P+FF", "SMC"),
          "figure9": ("switching", "boundary_layer")}


def validate_paper(raw, source: str = "paper_results.json") -> Mapping:
    """``raw`` (the parsed file) checked: every table of :data:`TABLES` with its rows as :class:`PaperErrors`,
    and ``figure9.boundary_layer_thickness_mm`` > 0. Returns it read-only at the top level; errors name the entry."""
    if not isinstance(raw, dict):
        raise TypeError(f"{source}: expected a JSON object of the paper's tables, got {type(raw).__name__}")
    unknown = sorted(set(raw) - set(TABLES) - {"description"})
    if unknown:
        raise ValueError(f"{source}: unknown table(s) {unknown}; the tables are {sorted(TABLES)}")
    out = {}
    for table, rows in TABLES.items():
        entry = raw.get(table)
        if not isinstance(entry, dict):
            raise ValueError(f"{source}: missing table {table!r} (a JSON object)")
        extra = {"description"} | ({"boundary_layer_thickness_mm"} if table == "figure9" else set())
        unknown = sorted(set(entry) - set(rows) - extra)
        missing = [r for r in rows if r not in entry]
        if unknown or missing:
            raise ValueError(f"{source}: {table} must hold the rows {list(rows)}"
                             + (f"; missing {missing}" if missing else "") + (f"; unknown {unknown}" if unknown else ""))
        for row in rows:
            PaperErrors.from_dict(entry[row], source=f"{source}[{table!r}][{row!r}]")
        if table == "figure9":
            try:
                positive("boundary_layer_thickness_mm", entry.get("boundary_layer_thickness_mm"))
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"{source}['figure9']: {exc}") from None
        out[table] = json.loads(json.dumps(entry))
    if "description" in raw:
        out["description"] = raw["description"]
    return types.MappingProxyType(out)


def as_printed(value, unit: str | None = PAPER_UNIT, *, si: bool = False) -> str:
    """One of the paper's numbers as the paper prints it: its own digits in its own unit (``0.1705 mm``).

    ``paper_results.json`` holds the digits the paper prints, in mm; they are shown as stored, never
    rounded to the book's figures nor converted to µm, so a quoted number can be found in the paper.
    ``si=True`` takes a value in metres (as the pipeline's products hold it) and converts it back to the
    paper's mm at the paper's digits (the conversion's floating-point residue removed). ``unit=None``
    leaves the unit out (a table column that names it).

    Raises
    ------
    TypeError
        If ``value`` is not a number.
    ValueError
        If it is not finite and positive (the paper prints no other kind of error).
    """
    v = positive("value", value)
    if si:
        v = float(f"{v * 1e3:.12g}")
    text = repr(float(v))
    text = text[:-2] if text.endswith(".0") else text
    return f"{text}\u00a0{unit}" if unit else text
