"""The library's public interface: ``__all__`` on every public module, and the API page that documents it.

A module's ``__all__`` must exist, name only things the module has, hold every
public (non-underscore) function and class the module defines, and, in a
package ``__init__``, every public function and class it re-exports from its
submodules. The API page of the book (``api.md``) documents every public
module of the library with an ``automodule`` directive.

The library is ``frictionlib`` without ``frictionlib.book`` (the book's
machinery) and without private modules (``_files``).
"""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import types

import pytest

import frictionlib
from book import ROOT

#: the book's machinery, not the library (no API page, no ``__all__`` rule)
BOOK = "frictionlib.book"
#: packages not checked yet, neither their ``__all__`` nor their place on the API page: other helpers of
#: issue 18 own them (their docstrings still make the page's build warn, so api.md keeps their sections
#: commented out). The lead empties this tuple once their branches are merged; every library module is
#: then checked, and api.md must document them.
PENDING = ()
API_PAGE = ROOT / "api.md"


def _under(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def library_modules() -> list[str]:
    """Every public module of the library (``frictionlib`` itself included), sorted."""
    names = ["frictionlib"] + [m.name for m in pkgutil.walk_packages(frictionlib.__path__, "frictionlib.")]
    return sorted(n for n in names if not _under(n, BOOK)
                  and not any(part.startswith("_") for part in n.split(".")))


def all_problems(module: types.ModuleType) -> list[str]:
    """What is wrong with a module's ``__all__`` (empty: nothing)."""
    name = module.__name__
    if not hasattr(module, "__all__"):
        return [f"{name} declares no __all__"]
    exported = module.__all__
    if not isinstance(exported, (list, tuple)) or not all(isinstance(n, str) for n in exported):
        return [f"{name}.__all__ must be a list of names, got {exported!r}"]
    problems = [f"{name}.__all__ names {n!r} twice" for n in sorted(set(exported)) if exported.count(n) > 1]
    problems += [f"{name}.__all__ names {n!r}, which {name} does not have" for n in exported
                 if not hasattr(module, n)]
    is_package = hasattr(module, "__path__")
    for attr, obj in sorted(vars(module).items()):
        if attr.startswith("_") or attr in exported or not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        origin = getattr(obj, "__module__", None) or ""
        if origin == name:
            problems.append(f"{name} defines the public {attr!r}, missing from its __all__")
        elif is_package and _under(origin, name):
            problems.append(f"{name} re-exports {attr!r} from {origin}, missing from its __all__")
    return problems


def test_the_library_is_the_package_without_the_book():
    modules = library_modules()
    for expected in ("frictionlib", "frictionlib.friction.gms", "frictionlib.controllers.adaptive",
                     "frictionlib.simulate", "frictionlib.identification", "frictionlib.datasets.tribometer"):
        assert expected in modules
    assert not [m for m in modules if _under(m, BOOK)]
    assert "frictionlib.datasets._files" not in modules


CHECKED = [m for m in library_modules() if not any(_under(m, p) for p in PENDING)]


@pytest.mark.parametrize("name", CHECKED)
def test_a_library_module_declares_its_public_names_in_all(name):
    problems = all_problems(importlib.import_module(name))
    assert not problems, "\n".join(problems)


def test_the_all_check_reports_a_missing_an_unknown_and_an_absent_all():
    module = types.ModuleType("frictionlib.fake")
    exec("def shown(): pass\ndef forgotten(): pass\nclass Hidden: pass\ndef _private(): pass\n"
         "from math import sqrt\n__all__ = ['shown', 'ghost']", module.__dict__)
    for obj in (module.shown, module.forgotten, module.Hidden):
        obj.__module__ = "frictionlib.fake"
    problems = all_problems(module)
    assert any("'forgotten'" in p and "missing" in p for p in problems), problems
    assert any("'Hidden'" in p and "missing" in p for p in problems), problems
    assert any("'ghost'" in p and "does not have" in p for p in problems), problems
    assert not any("sqrt" in p or "_private" in p or "'shown'" in p for p in problems), problems
    package = types.ModuleType("frictionlib.fakepkg")
    package.__path__ = []
    exec("class Reexported: pass\n__all__ = []", package.__dict__)
    package.Reexported.__module__ = "frictionlib.fakepkg.sub"
    assert any("re-exports 'Reexported'" in p for p in all_problems(package))
    assert all_problems(types.ModuleType("frictionlib.bare")) == ["frictionlib.bare declares no __all__"]


AUTOMODULE = re.compile(r"^\.\. automodule:: (\S+)\s*$", re.M)


def test_the_api_page_documents_every_library_module_once():
    page = API_PAGE.read_text()
    documented = AUTOMODULE.findall(page)
    twice = sorted({m for m in documented if documented.count(m) > 1})
    assert not twice, f"api.md documents these modules more than once: {twice}"
    missing = [m for m in library_modules() if m not in documented and m != "frictionlib"
               and not any(_under(m, p) for p in PENDING)]
    assert not missing, f"api.md has no automodule directive for {missing}"
    unknown = [m for m in documented if m not in library_modules()]
    assert not unknown, f"api.md documents modules that are not library modules: {unknown}"


def test_the_api_page_is_the_books_last_page_outside_the_numbered_chapters():
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    last = toc["parts"][-1]
    assert [c["file"] for c in last["chapters"]][-1] == API_PAGE.stem
    assert not last.get("numbered"), "the API page must not get a chapter number"


BOOK_MODULES = sorted(m.name for m in pkgutil.walk_packages(importlib.import_module(BOOK).__path__, BOOK + ".")
                      if not any(part.startswith("_") for part in m.name.split(".")))


@pytest.mark.parametrize("name", [BOOK] + BOOK_MODULES)
def test_a_book_module_declares_its_public_names_in_all(name):
    problems = all_problems(importlib.import_module(name))
    assert not problems, "\n".join(problems)
