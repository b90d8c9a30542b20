"""What each pipeline step was computed from: content hashes, the code version, the manifest file.

The pipeline (:mod:`frictionlib.book.pipeline`) keeps one manifest in the results folder,
``manifest.json`` beside the products, committed with them. For every step it records

- ``inputs``: the input files of ``data/`` the step read through its configuration (each
  :class:`~frictionlib.book.config.BookConfig` attribute and section it asked for), with the
  sha256 of their bytes;
- ``external``: the real data sets it opened (``BookConfig.external_path``), file or folder;
- ``upstream``: the products of the steps it needs (directly or through them) it was given;
- ``code``: the version of every ``frictionlib`` module the step's module imports, directly or
  through others (:class:`CodeIndex`);
- ``products``: the sha256 of each file it wrote.

The file is deterministic (sorted keys, no times, no absolute paths), so it travels with a
clone and its diff says which steps were rerun. This module knows the format and the hashes;
deciding what is stale is :mod:`frictionlib.book.staleness`.
"""
from __future__ import annotations

import ast
import hashlib
import json
import sys
from pathlib import Path
from typing import Iterable, Mapping

from frictionlib.params import read_json

__all__ = ["MANIFEST_FILE", "MACHINERY", "CodeIndex", "digest", "empty", "producer", "read", "write"]

#: the manifest's name inside a results folder
MANIFEST_FILE = "manifest.json"

#: modules that run the steps but compute none of their numbers: their own code is not part of a
#: step's code version (improving the runner makes no result stale), and their imports are not followed
MACHINERY = ("frictionlib.book.pipeline", "frictionlib.book.staleness", "frictionlib.book.manifest",
             "frictionlib.book.compare")

#: what the manifest says about itself (its first key)
ABOUT = ("What each pipeline step of this folder was computed from (sha256 of the input files and real data "
         "it read, of the upstream products it was given, of its products, and of the code of every frictionlib "
         "module it imports, docstrings left out). Written by `python -m frictionlib.book.pipeline` "
         "(`make results`); do not edit by hand.")


def digest(path: str | Path, ignore: Iterable[str] = ()) -> str:
    """The sha256 of a file's bytes; of a folder, of its files' relative names and bytes (sorted).

    ignore : files of the folder left out (relative names, ``/``-separated)
    """
    path = Path(path)
    if path.is_file():
        return hashlib.sha256(path.read_bytes()).hexdigest()
    if not path.is_dir():
        raise FileNotFoundError(f"{path} does not exist")
    ignore = set(ignore)
    h = hashlib.sha256()
    for f in sorted(p for p in path.rglob("*") if p.is_file()):
        name = f.relative_to(path).as_posix()
        if name not in ignore:
            h.update(name.encode() + b"\0" + digest(f).encode() + b"\n")
    return h.hexdigest()


# ---------------------------------------------------------------------------------------------
# the code version


def _is_all(node: ast.AST) -> bool:
    """``__all__ = [...]`` (the module's public names: no computation depends on it)."""
    return (isinstance(node, ast.Assign) and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name) and node.targets[0].id == "__all__")


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
        if isinstance(node, ast.Module):
            node.body = [n for n in node.body if not _is_all(n)] or [ast.Pass()]
    return tree


def _statements(tree: ast.AST):
    """Every statement of ``tree``, at any depth (imports are statements: expressions need no visit)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            children = getattr(node, name, ())
            if isinstance(children, list):
                todo.extend(children)
                yield from children


class CodeIndex:
    """The ``frictionlib`` modules below ``root`` (the folder holding the ``frictionlib`` package), read statically.

    :meth:`version` gives, for a module, the digest of each module in its import closure: the module,
    every ``frictionlib`` module it imports (absolute or relative, at module or function level),
    transitively, and the packages holding them (their ``__init__`` runs on import), except
    :data:`MACHINERY`. A module's digest is the sha256 of its syntax tree with the docstrings removed
    (``ast.unparse``), so editing a comment, a docstring or ``__all__`` changes no version. Nothing is imported.
    """

    def __init__(self, root: str | Path | None = None):
        self.root = Path(__file__).resolve().parents[2] if root is None else Path(root)   # .../frictionlib/book/
        if not (self.root / "frictionlib" / "__init__.py").is_file():
            raise FileNotFoundError(f"root {self.root} holds no frictionlib package")
        self._trees: dict[str, ast.Module] = {}
        self._digests: dict[str, str] = {}
        self._closures: dict[str, tuple[str, ...]] = {}
        self._imports: dict[str, set[str]] = {}

    def file(self, module: str) -> Path | None:
        """The source file of ``module`` (None if it is not a module of the package).

        A module outside the package (a step declared in a script or a test) is found through
        ``sys.modules``; only its ``frictionlib`` imports are followed.
        """
        base = self.root.joinpath(*module.split("."))
        for candidate in (base.with_suffix(".py"), base / "__init__.py"):
            if candidate.is_file():
                return candidate
        if not module.startswith("frictionlib"):
            path = getattr(sys.modules.get(module), "__file__", None)
            if path and path.endswith(".py"):
                return Path(path)
        return None

    def tree(self, module: str) -> ast.Module:
        """The syntax tree of ``module``, its docstrings removed."""
        if module not in self._trees:
            path = self.file(module)
            if path is None:
                raise KeyError(f"no module {module!r} below {self.root}")
            self._trees[module] = _strip_docstrings(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        return self._trees[module]

    def digest(self, module: str) -> str:
        """The sha256 of ``module``'s code without its docstrings."""
        if module not in self._digests:
            self._digests[module] = hashlib.sha256(ast.unparse(self.tree(module)).encode()).hexdigest()
        return self._digests[module]

    def imports(self, module: str) -> set[str]:
        """The ``frictionlib`` modules ``module`` imports anywhere in its code (with their packages)."""
        if module not in self._imports:
            package = module.split(".")
            if self.file(module).name != "__init__.py":
                package = package[:-1]
            self._imports[module] = self._imported(self.tree(module), package)
        return self._imports[module]

    def imports_of_source(self, text: str) -> set[str]:
        """The ``frictionlib`` modules a piece of top-level code (a notebook's cells) imports."""
        return self._imported(ast.parse(text), [])

    def _imported(self, tree: ast.AST, package: list[str]) -> set[str]:
        found: set[str] = set()
        for node in _statements(tree):
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    up = package[:len(package) - (node.level - 1)]
                    base = ".".join(up + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                found.add(base)
                found.update(f"{base}.{a.name}" for a in node.names)   # ``from pkg import submodule``
        out = set()
        for name in found:
            parts = name.split(".")
            if parts[0] != "frictionlib":
                continue
            out.update(p for p in (".".join(parts[:i]) for i in range(1, len(parts) + 1)) if self.file(p))
        return out

    def closure(self, module: str) -> tuple[str, ...]:
        """``module``, its packages and everything they import from ``frictionlib``, sorted (see the class)."""
        if module not in self._closures:
            if self.file(module) is None:
                raise KeyError(f"no module {module!r} below {self.root}")
            parts = module.split(".")
            todo = [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
            seen: set[str] = set()
            while todo:
                m = todo.pop()
                if m in seen or m in MACHINERY:
                    continue
                seen.add(m)
                todo.extend(self.imports(m) - seen)
            self._closures[module] = tuple(sorted(seen))
        return self._closures[module]

    def version(self, module: str) -> dict[str, str]:
        """``{module name: digest}`` over the import closure of ``module``: what a step's ``code`` records."""
        return {m: self.digest(m) for m in self.closure(module)}


# ---------------------------------------------------------------------------------------------
# the file


def empty() -> dict:
    """A manifest with no step."""
    return {"about": ABOUT, "steps": {}}


def read(folder: str | Path) -> dict:
    """The manifest of the results ``folder`` (an empty one if there is none); an error naming a malformed one."""
    path = Path(folder) / MANIFEST_FILE
    if not path.is_file():
        return empty()
    d = read_json(path)
    if not isinstance(d, dict) or not isinstance(d.get("steps"), dict) or not all(
            isinstance(e, dict) and isinstance(e.get("products"), dict) for e in d["steps"].values()):
        raise ValueError(f"{path}: not a pipeline manifest (an object with 'steps': {{step: {{'products': ...}}}})")
    return d


def write(folder: str | Path, steps: Mapping[str, Mapping], keep: Iterable[str] | None = None) -> Path:
    """Write the manifest of ``folder`` from ``{step: entry}`` (sorted keys, one line per hash).

    keep : the steps that exist; entries of other steps (removed or renamed) are dropped
    """
    keep = None if keep is None else set(keep)
    entries = {n: e for n, e in steps.items() if keep is None or n in keep}
    d = {"about": ABOUT, "steps": entries}
    path = Path(folder) / MANIFEST_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(d, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def producer(folder: str | Path, product: str) -> str | None:
    """The step that produced ``product`` according to the manifest of ``folder`` (None if none says so)."""
    try:
        steps = read(folder)["steps"]
    except (ValueError, OSError):
        return None
    return next((n for n, e in sorted(steps.items()) if product in e["products"]), None)
