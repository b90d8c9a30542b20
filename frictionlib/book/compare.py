"""Holding a regenerated product against the stored one, with the tolerance the product declares.

:func:`compare_products` compares two folders file by file: CSV tables cell by cell and JSON
records number by number (within ``rtol``/``atol`` of the product's
:class:`~frictionlib.book.pipeline.Product`), PNG figures pixel by pixel (within ``atol``),
other files byte by byte. Each difference names the file, the column or key, and the first
differing value. :func:`frictionlib.book.pipeline.compare` applies it to the products of steps.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Sequence

import matplotlib.image
import numpy as np
import pandas as pd

__all__ = ["compare_products"]


def compare_products(stored: str | Path, fresh: str | Path, products: Sequence) -> list[str]:
    """Differences between the ``products`` (each with ``name``, ``rtol``, ``atol``) of two folders; empty if they agree."""
    stored, fresh = Path(stored), Path(fresh)
    problems: list[str] = []
    for p in products:
        a, b = stored / p.name, fresh / p.name
        if not a.is_file():
            problems.append(f"{p.name}: not in the stored results {stored}")
        elif not b.is_file():
            problems.append(f"{p.name}: not regenerated")
        else:
            problems += [f"{p.name}: {d}" for d in _compare_file(a, b, p)]
    return problems


def _compare_file(a: Path, b: Path, p) -> list[str]:
    suffix = a.suffix.lower()
    if suffix == ".csv":
        return _compare_csv(a, b, p)
    if suffix == ".json":
        try:
            return _compare_json(json.loads(a.read_text()), json.loads(b.read_text()), p, "")
        except json.JSONDecodeError as exc:
            return [f"not valid JSON ({exc})"]
    if suffix == ".png":
        return _compare_png(a, b, p)
    return [] if a.read_bytes() == b.read_bytes() else ["bytes differ"]


def _compare_csv(a: Path, b: Path, p) -> list[str]:
    try:
        x, y = pd.read_csv(a), pd.read_csv(b)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        return [f"not a readable CSV ({exc})"]
    if list(x.columns) != list(y.columns):
        return [f"columns differ: {list(x.columns)} vs {list(y.columns)}"]
    if len(x) != len(y):
        return [f"{len(x)} rows stored, {len(y)} regenerated"]
    out = []
    for col in x.columns:
        u, v = x[col], y[col]
        if pd.api.types.is_numeric_dtype(u) and pd.api.types.is_numeric_dtype(v):
            u, v = u.to_numpy(float), v.to_numpy(float)
            same = np.isclose(u, v, rtol=p.rtol, atol=p.atol, equal_nan=True) | (u == v)
            if not same.all():
                i = int(np.flatnonzero(~same)[0])
                out.append(f"column {col!r} differs in {int((~same).sum())} row(s), first row {i}: "
                           f"stored {u[i]!r}, regenerated {v[i]!r} (rtol {p.rtol:g})")
        else:
            diff = u.fillna("").astype(str).to_numpy() != v.fillna("").astype(str).to_numpy()
            if diff.any():
                i = int(np.flatnonzero(diff)[0])
                out.append(f"column {col!r} differs in {int(diff.sum())} row(s), first row {i}: "
                           f"stored {u.iloc[i]!r}, regenerated {v.iloc[i]!r}")
    return out


def _compare_json(x, y, p, where: str) -> list[str]:
    here = where or "(top)"
    if isinstance(x, bool) or isinstance(y, bool) or not (
            isinstance(x, (int, float)) and isinstance(y, (int, float))):
        if type(x) is not type(y) and not (isinstance(x, (int, float)) and isinstance(y, (int, float))):
            return [f"{here}: stored {x!r}, regenerated {y!r}"]
    if isinstance(x, dict):
        if set(x) != set(y):
            return [f"{here}: keys differ: {sorted(set(x) ^ set(y))}"]
        return [d for k in x for d in _compare_json(x[k], y[k], p, f"{where}.{k}")]
    if isinstance(x, list):
        if len(x) != len(y):
            return [f"{here}: {len(x)} items stored, {len(y)} regenerated"]
        return [d for i, (u, v) in enumerate(zip(x, y)) for d in _compare_json(u, v, p, f"{where}[{i}]")]
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        if x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y)):
            return []
        if math.isfinite(x) and math.isfinite(y) and abs(x - y) <= p.atol + p.rtol * abs(y):
            return []
        return [f"{here}: stored {x!r}, regenerated {y!r} (rtol {p.rtol:g})"]
    return [] if x == y else [f"{here}: stored {x!r}, regenerated {y!r}"]


def _compare_png(a: Path, b: Path, p) -> list[str]:
    x, y = matplotlib.image.imread(a), matplotlib.image.imread(b)
    if x.shape != y.shape:
        return [f"image sizes differ: {x.shape} vs {y.shape}"]
    worst = float(np.max(np.abs(x.astype(float) - y.astype(float)))) if x.size else 0.0
    return [] if worst <= p.atol else [f"pixels differ by up to {worst:.3g} (atol {p.atol:g})"]
