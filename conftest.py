"""Session guard for every pytest run of the repository (unit tests and nbval over the chapters).

Tests write nothing into the tree: at the start of the session the bytes and the
modification time of every file git tracks are recorded, and at the end the
session fails, naming the files, if any of them changed or disappeared.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

# hypothesis keeps its files (example database, constants cache) in .hypothesis/ of the working
# directory unless told otherwise: keep them out of the tree
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", os.path.join(tempfile.gettempdir(), "frictionlib-hypothesis"))

try:  # hypothesis keeps an example database in .hypothesis/ by default: not in our tree
    from hypothesis import settings as _hypothesis_settings

    _hypothesis_settings.register_profile("frictionlib", database=None)
    _hypothesis_settings.load_profile("frictionlib")
except ImportError:  # pragma: no cover
    pass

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


_SNAPSHOT: dict = {}


def pytest_sessionstart(session):
    _SNAPSHOT.update(tree_snapshot(session.config.rootpath))


def pytest_sessionfinish(session, exitstatus):
    if not _SNAPSHOT:
        return
    changed = tree_changes(session.config.rootpath, _SNAPSHOT)
    if changed:
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        lines = ["tracked files changed by the test session (tests must write nothing into the tree):"]
        lines += [f"  {path}: {what}" for path, what in changed]
        if reporter is not None:
            reporter.write_line("\n".join(lines), red=True)
        else:  # pragma: no cover
            print("\n".join(lines))
        session.exitstatus = 1
