"""Chapter stamps: make book re-executes a chapter only when its code cells, the code they import or data/ changed."""
import json
import shutil

import pytest

from frictionlib.book import stamps
from frictionlib.book.manifest import CodeIndex

CHAPTER = "01_derivation.ipynb"


@pytest.fixture
def chapter(tmp_path):
    """A copy of chapter 1 in a chapters folder of its own, and a small data folder."""
    root = CodeIndex().root
    (tmp_path / "chapters").mkdir()
    nb = tmp_path / "chapters" / CHAPTER
    shutil.copy(root / "chapters" / CHAPTER, nb)
    data = tmp_path / "data"
    data.mkdir()
    (data / "setting.json").write_text('{"value": 1}')
    return nb, data


def _edit_cell(nb, cell_type, text):
    d = json.loads(nb.read_text())
    cell = next(c for c in d["cells"] if c["cell_type"] == cell_type)
    cell["source"] = list(cell["source"]) + [text]
    nb.write_text(json.dumps(d))


def test_a_recorded_chapter_is_current_until_its_code_cells_or_data_change(chapter):
    nb, data = chapter
    code = CodeIndex()
    assert stamps.stale([nb], data, code) == {str(nb): "no stamp recorded"}
    stamps.record([nb], data, code)
    assert stamps.stale([nb], data, code) == {}
    # prose and outputs are not what the chapter is computed from
    _edit_cell(nb, "markdown", "\nAnother sentence.")
    d = json.loads(nb.read_text())
    next(c for c in d["cells"] if c["cell_type"] == "code")["outputs"] = []
    nb.write_text(json.dumps(d))
    assert stamps.stale([nb], data, code) == {}
    _edit_cell(nb, "code", "\nprint(1)")
    assert stamps.stale([nb], data, code) == {str(nb): "code cells changed"}
    stamps.record([nb], data, code)
    (data / "results").mkdir()
    (data / "results" / "manifest.json").write_text("{}")      # no chapter reads the results' manifest
    assert stamps.stale([nb], data, code) == {}
    (data / "setting.json").write_text('{"value": 2}')
    assert stamps.stale([nb], data, code) == {str(nb): "data/ changed"}


def test_the_code_it_imports_counts_and_its_docstrings_do_not(chapter, tmp_path):
    nb, data = chapter
    root = tmp_path / "code"
    shutil.copytree(CodeIndex().root / "frictionlib", root / "frictionlib", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    stamps.record([nb], data, CodeIndex(root))
    module = root / "frictionlib" / "book" / "ch01_derivation" / "experiments.py"
    text = module.read_text()
    module.write_text(text.replace('"""', '"""An edited docstring. ', 1))
    assert stamps.stale([nb], data, CodeIndex(root)) == {}
    module.write_text(text + "\n_EDITED = 1\n")
    assert stamps.stale([nb], data, CodeIndex(root)) == {str(nb): "code of the imported modules changed"}
    # a module the chapter does not import changes nothing
    module.write_text(text)
    (root / "frictionlib" / "book" / "ch09_real_friction" / "loop.py").write_text("_EDITED = 2\n")
    assert stamps.stale([nb], data, CodeIndex(root)) == {}


def test_the_command_line_lists_the_chapters_to_execute(chapter, capsys, monkeypatch):
    nb, data = chapter
    monkeypatch.setattr(stamps, "PACKAGE_DATA", data)
    assert stamps.main(["stale", str(nb)]) == 0
    out = capsys.readouterr()
    assert out.out.strip() == str(nb) and "no stamp recorded, re-executed" in out.err
    assert stamps.main(["record", str(nb)]) == 0
    assert stamps.main(["stale", str(nb)]) == 0
    out = capsys.readouterr()
    assert out.out.strip() == "" and "current, not re-executed" in out.err
    assert stamps.main(["stale", "--all", str(nb)]) == 0
    assert capsys.readouterr().out.strip() == str(nb)
    (nb.parent / stamps.STAMPS_FILE).write_text("[1]")
    with pytest.raises(ValueError, match="not a file of chapter stamps"):
        stamps.stale([nb], data)
