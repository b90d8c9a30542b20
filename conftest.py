"""Session guard for every pytest run of the repository (unit tests and nbval over the chapters).

Tests write nothing into the tree: at the start of the session the bytes and the
modification time of every file git tracks are recorded, and at the end the
session fails, naming the files, if any of them changed or disappeared.
"""
from __future__ import annotations

import os
import tempfile

from frictionlib.devtools import tree_changes, tree_snapshot

# hypothesis keeps its files (example database, constants cache) in .hypothesis/ of the working
# directory unless told otherwise: keep them out of the tree
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", os.path.join(tempfile.gettempdir(), "frictionlib-hypothesis"))

try:  # hypothesis keeps an example database in .hypothesis/ by default: not in our tree
    from hypothesis import settings as _hypothesis_settings

    _hypothesis_settings.register_profile("frictionlib", database=None)
    _hypothesis_settings.load_profile("frictionlib")
except ImportError:  # pragma: no cover
    pass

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
