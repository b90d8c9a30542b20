"""The book's pipeline reruns only what changed: plans on a scratch copy of data/ (inputs, results, real data).

Each test starts from a copy whose manifest is made current with ``record_current`` (the
committed reads, the hashes of now), so these tests check the staleness logic on the real
steps whatever the state of the committed store; whether the committed store is current is
``test_results_regeneration.py::test_the_stored_manifest_is_current``. Only the cheap step
``derivation`` is actually run.
"""
import json
import shutil

import pytest

from frictionlib.book import manifest, pipeline
from frictionlib.book.config import BookConfig
from frictionlib.book.manifest import CodeIndex
from frictionlib.book.staleness import upstream_steps
from frictionlib.params import PACKAGE_DATA


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    root = tmp_path_factory.mktemp("book-data")
    for path in PACKAGE_DATA.glob("*.json"):
        shutil.copy(path, root / path.name)
    shutil.copytree(PACKAGE_DATA / "results", root / "results")
    shutil.copytree(PACKAGE_DATA / "external", root / "external")
    pipeline.record_current(BookConfig.load(root))
    return root


@pytest.fixture
def book(pristine, tmp_path):
    shutil.copytree(pristine, tmp_path / "data")
    return BookConfig.load(tmp_path / "data")


@pytest.fixture(scope="module")
def code():
    return CodeIndex()


def _readers_and_downstream(config, recorded_under: str, name: str) -> set[str]:
    entries = manifest.read(config.results.folder)["steps"]
    readers = {n for n, e in entries.items() if any(name == k or k == "." or name.startswith(k + "/")
                                                    for k in e[recorded_under])}
    steps = pipeline.collect()
    return {n for n in steps if n in readers or set(upstream_steps(steps, n)) & readers}


def _edit(path, **changes):
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}, indent=2))


def test_the_scratch_copy_starts_current(book, code):
    assert pipeline.plan(book, code) == {}


def test_a_chapter_setting_reruns_its_step_only(book, code):
    _edit(book.inputs / "derivation_check.json", mass=1.5)
    assert pipeline.plan(book, code) == {"derivation": ["input derivation_check.json changed"]}
    assert pipeline.update(book, workers=1) == ["derivation"]
    assert pipeline.plan(book, code) == {}
    # the run recorded what the step really read
    assert manifest.read(book.results.folder)["steps"]["derivation"]["inputs"].keys() == {"derivation_check.json"}


def test_a_shared_setting_reruns_its_readers_and_their_downstream(book, code):
    _edit(book.inputs / "tracking.json", description="edited")
    stale = pipeline.plan(book, code)
    assert set(stale) == _readers_and_downstream(book, "inputs", "tracking.json")
    assert stale["tuning"][0] == "input tracking.json changed"
    assert "upstream step" in stale["table3"][-1]
    assert not {"derivation", "friction_phenomena", "gms_identified", "v1_law"} & set(stale)
    assert list(stale) == [n for n in pipeline.order() if n in stale], "the plan is in dependency order"


def test_real_data_reruns_the_steps_that_opened_it(book, code):
    path = next(p for p in sorted((book.external / "tribometer").rglob("*")) if p.is_file() and p.suffix != ".md")
    path.write_bytes(path.read_bytes() + b"\n")
    name = path.relative_to(book.external).as_posix()
    stale = pipeline.plan(book, code)
    assert set(stale) == _readers_and_downstream(book, "external", name)
    assert {"real_friction_identification", "real_friction"} <= set(stale) and "tuning" not in stale


def test_a_deleted_product_reruns_its_step(book, code):
    (book.results.folder / "table2.csv").unlink()
    assert pipeline.plan(book, code) == {"table2": ["product table2.csv missing"]}


def test_a_changed_upstream_product_propagates(book, code):
    # as if gms_identified had been rerun alone and written other bytes
    path = book.results.folder / "gms_identified.json"
    path.write_text(json.dumps(json.loads(path.read_text()), indent=4))
    entries = manifest.read(book.results.folder)["steps"]
    entries["gms_identified"]["products"]["gms_identified.json"] = manifest.digest(path)
    manifest.write(book.results.folder, entries)
    stale = pipeline.plan(book, code)
    steps = pipeline.collect()
    assert set(stale) == {n for n in steps if "gms_identified" in upstream_steps(steps, n)}
    assert stale["tuning"][0] == "upstream product gms_identified.json changed"


def test_a_docstring_edit_makes_nothing_stale_and_a_code_edit_does(book, tmp_path):
    root = tmp_path / "code"
    shutil.copytree(CodeIndex().root / "frictionlib", root / "frictionlib", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    plant = root / "frictionlib" / "plant.py"
    text = plant.read_text()
    head, rest = text.split('"""', 2)[1], text.split('"""', 2)[2]
    plant.write_text('"""' + head + ' An edited docstring."""' + "\n# an added comment" + rest)
    assert pipeline.plan(book, CodeIndex(root)) == {}
    plant.write_text(plant.read_text() + "\n_EDITED = 1\n")
    code = CodeIndex(root)
    stale = pipeline.plan(book, code)
    importers = {n for n, s in pipeline.collect().items() if "frictionlib.plant" in code.closure(s.run.__module__)}
    assert importers and set(stale) >= importers
    assert all(stale[n][0] == "code of frictionlib.plant changed" for n in importers)
