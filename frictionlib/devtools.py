"""Checks of the repository itself, used by the test session (see the root ``conftest.py``)."""
from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path


def tracked_files(root: str | Path) -> list[Path]:
    """The files git tracks below ``root`` (empty outside a git checkout)."""
    root = Path(root)
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return []
    return [root / name for name in out.decode().split("\0") if name]


def tree_snapshot(root: str | Path) -> dict[str, tuple[str, int]]:
    """``{relative path: (sha256 of the bytes, modification time in ns)}`` of every tracked file."""
    root = Path(root)
    snap = {}
    for path in tracked_files(root):
        if path.is_symlink() or not path.is_file():
            continue
        snap[str(path.relative_to(root))] = (hashlib.sha256(path.read_bytes()).hexdigest(), path.stat().st_mtime_ns)
    return snap


def tree_changes(root: str | Path, before: dict[str, tuple[str, int]]) -> list[tuple[str, str]]:
    """What changed since ``before``: ``[(path, "bytes changed" | "modification time changed" | "removed")]``."""
    root = Path(root)
    changes = []
    for name, (digest, mtime) in sorted(before.items()):
        path = root / name
        if not path.is_file():
            changes.append((name, "removed"))
            continue
        if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            changes.append((name, "bytes changed"))
        elif path.stat().st_mtime_ns != mtime:
            changes.append((name, "modification time changed"))
    return changes
