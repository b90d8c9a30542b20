"""The pipeline reruns only what changed: the access log, the code version, the manifest and the plan, on toy steps."""
import json
import shutil

import pytest

from frictionlib.book import manifest, pipeline, staleness
from frictionlib.book.config import BookConfig, access_log
from frictionlib.book.manifest import MACHINERY, CodeIndex
from frictionlib.params import PACKAGE_DATA


@pytest.fixture
def toy(monkeypatch, tmp_path):
    """A registry of toy steps a -> b and d, on an inputs folder with two toy settings files; returns its config."""
    monkeypatch.setattr(pipeline, "STEPS", {})
    monkeypatch.setattr(pipeline, "STEP_MODULES", ())
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for path in PACKAGE_DATA.glob("*.json"):
        shutil.copy(path, inputs / path.name)
    (inputs / "toy_a.json").write_text(json.dumps({"value": 1.0}))
    (inputs / "toy_b.json").write_text(json.dumps({"value": 5.0}))

    @pipeline.step("a", produces=["a.json"])
    def make_a(config):
        config.results.write_json("a.json", {"value": config.section("toy_a")["value"]})

    @pipeline.step("b", produces=["b.json"], needs=["a"])
    def make_b(config):
        value = 2 * config.results.read_json("a.json", "value") + config.setup.plant_mass
        config.results.write_json("b.json", {"value": value})

    @pipeline.step("d", produces=["d.json"])
    def make_d(config):
        config.results.write_json("d.json", {"value": config.section("toy_b")["value"]})

    return BookConfig.load(inputs, tmp_path / "results", tmp_path / "external")


def _edit(path, **changes):
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def test_a_run_records_what_each_step_read(toy, tmp_path):
    pipeline.run(toy, workers=1)
    first = (toy.results.folder / manifest.MANIFEST_FILE).read_text()
    steps = json.loads(first)["steps"]
    assert set(steps) == {"a", "b", "d"}
    assert set(steps["a"]["inputs"]) == {"toy_a.json"}
    assert set(steps["b"]["inputs"]) == {"setup.json"} and set(steps["b"]["upstream"]) == {"a.json"}
    assert set(steps["d"]["inputs"]) == {"toy_b.json"}
    assert steps["a"]["products"] == {"a.json": manifest.digest(toy.results.folder / "a.json")}
    assert steps["a"]["inputs"]["toy_a.json"] == manifest.digest(toy.inputs / "toy_a.json")
    assert __name__ in steps["a"]["code"] and "frictionlib.book.config" in steps["a"]["code"]
    assert not set(steps["a"]["code"]) & set(MACHINERY), "the runner's own code is no part of a step's version"
    # deterministic: no folder of this machine in it, the same bytes from a second run
    assert str(tmp_path) not in first
    pipeline.run(toy, workers=1)
    assert (toy.results.folder / manifest.MANIFEST_FILE).read_text() == first
    assert pipeline.plan(toy) == {}


def test_an_edited_setting_reruns_its_readers_and_their_downstream_only(toy):
    pipeline.run(toy, workers=1)
    kept = (toy.results.folder / "d.json").stat().st_mtime_ns
    _edit(toy.inputs / "toy_a.json", value=3.0)
    stale = pipeline.plan(toy)
    assert stale == {"a": ["input toy_a.json changed"], "b": ["upstream step a rerun"]}
    assert pipeline.update(toy, workers=1) == ["a", "b"]
    assert toy.results.read_json("b.json", "value") == 6.0 + toy.setup.plant_mass
    assert (toy.results.folder / "d.json").stat().st_mtime_ns == kept, "a current step is not rerun"
    assert pipeline.plan(toy) == {}
    # a shared setting: only the step that read it
    _edit(toy.inputs / "setup.json", plant_mass=2.0)
    assert pipeline.plan(toy) == {"b": ["input setup.json changed"]}


def test_a_missing_or_modified_product_makes_its_step_stale(toy):
    pipeline.run(toy, workers=1)
    (toy.results.folder / "d.json").unlink()
    (toy.results.folder / "a.json").write_text('{"value": 7.0}')
    assert pipeline.plan(toy) == {"a": ["product a.json modified"], "b": ["upstream product a.json changed",
                                                                           "upstream step a rerun"],
                                  "d": ["product d.json missing"]}
    assert pipeline.update(toy, workers=1) == ["a", "b", "d"]
    assert toy.results.read_json("a.json", "value") == 1.0


def test_a_changed_upstream_product_propagates(toy):
    pipeline.run(toy, workers=1)
    _edit(toy.inputs / "toy_a.json", value=4.0)
    pipeline.run(toy, ["a"], workers=1, fresh=False)     # rerun a alone, in place: b was computed from the old a.json
    assert pipeline.plan(toy) == {"b": ["upstream product a.json changed"]}


def test_no_entry_and_a_code_change_are_named(toy):
    pipeline.run(toy, workers=1)
    entries = manifest.read(toy.results.folder)["steps"]
    manifest.write(toy.results.folder, {"a": entries["a"], "b": entries["b"]})
    assert pipeline.plan(toy) == {"d": ["no manifest entry"]}
    pipeline.run(toy, workers=1)

    class Edited(CodeIndex):
        def version(self, module):
            return {**super().version(module), "frictionlib.book.config": "edited"}

    stale = pipeline.plan(toy, code=Edited())
    assert list(stale) == ["a", "b", "d"] and stale["d"] == ["code of frictionlib.book.config changed"]


def test_a_rerun_step_still_sees_only_its_upstream_products(toy):
    pipeline.run(toy, workers=1)
    pipeline.STEPS.pop("b")

    @pipeline.step("b", produces=["b.json"], needs=["a"])      # reads d.json without needing "d"
    def sloppy(config):
        config.results.write_json("b.json", {"value": config.results.read_json("d.json", "value")})

    (toy.results.folder / "b.json").unlink()
    assert toy.results.exists("d.json")
    with pytest.raises(FileNotFoundError, match="d.json"):
        pipeline.update(toy, workers=1)


def test_record_current_adopts_a_store(toy):
    pipeline.run(toy, workers=1)
    path = toy.results.folder / manifest.MANIFEST_FILE
    run_manifest = path.read_text()
    # with an earlier entry, its reads are kept and the hashes taken anew: the same manifest
    pipeline.record_current(toy)
    assert path.read_text() == run_manifest
    # without one, the reads are guessed from the code (the literal "toy_a" and the attribute .setup are in this file)
    path.unlink()
    entries = pipeline.record_current(toy)
    assert {"toy_a.json", "toy_b.json", "setup.json"} <= set(entries["a"]["inputs"])
    assert pipeline.plan(toy) == {}
    (toy.results.folder / "d.json").unlink()
    with pytest.raises(FileNotFoundError, match="d.json"):
        pipeline.record_current(toy)


def test_the_command_line_plans_updates_and_forces(toy, capsys):
    folders = ["--inputs", str(toy.inputs), "--results", str(toy.results.folder), "--external", str(toy.external),
               "--workers", "1"]
    assert pipeline.main(folders + ["--plan"]) == 0
    assert "3 of 3 steps are stale" in capsys.readouterr().out
    assert pipeline.main(folders) == 0
    assert pipeline.main(folders) == 0
    assert "nothing is stale" in capsys.readouterr().out
    _edit(toy.inputs / "toy_b.json", value=6.0)
    assert pipeline.main(folders + ["--dry-run"]) == 0
    assert "d: input toy_b.json changed" in capsys.readouterr().out
    assert toy.results.read_json("d.json", "value") == 5.0, "a plan runs nothing"
    assert pipeline.main(folders + ["--force"]) == 0
    assert toy.results.read_json("d.json", "value") == 6.0 and pipeline.plan(toy) == {}


# ---------------------------------------------------------------------------------------------
# the access log and the code version


def test_the_configuration_logs_what_it_is_asked_for():
    config = BookConfig.load()
    assert config.setup.plant_mass > 0        # outside a log: nothing noted, nothing fails
    real = next(p for p in sorted(config.external.rglob("*")) if p.is_file())
    parts = real.relative_to(config.external).parts
    with access_log() as log:
        config.setup
        config.section("tracking")
        config.results, config.inputs      # folders, not inputs
        config.external_path(*parts)
        with pytest.raises(FileNotFoundError):
            config.external_path("no_such_data_set")
    assert log.inputs == {"setup.json", "tracking.json"}
    assert log.external == {"/".join(parts), "no_such_data_set"}
    with access_log() as log:
        config.sections                     # the raw sections taken whole count as every section read
    assert log.inputs == {f"{stem}.json" for stem in config.sections} and "tracking.json" in log.inputs


def _package(root, files):
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return CodeIndex(root)


PACKAGE = {
    "frictionlib/__init__.py": '"""The package."""\n',
    "frictionlib/a.py": '"""A."""\nfrom . import b\n\ndef f():\n    """Docs."""\n    from frictionlib.sub import e  # late\n    return e\n',
    "frictionlib/b.py": "import numpy\nimport frictionlib.c as c\n",
    "frictionlib/c.py": "X = 1\n",
    "frictionlib/unused.py": "Y = 2\n",
    "frictionlib/sub/__init__.py": "",
    "frictionlib/sub/e.py": "from ..c import X\nfrom .. import unused as _u\n",
    "frictionlib/book/__init__.py": "",
    "frictionlib/book/pipeline.py": "from frictionlib import unused\n",
    "frictionlib/steps.py": "from frictionlib.book import pipeline\nfrom frictionlib.a import f\n",
}


def test_the_code_version_follows_every_import_and_ignores_docstrings(tmp_path):
    code = _package(tmp_path, PACKAGE)
    assert code.closure("frictionlib.a") == ("frictionlib", "frictionlib.a", "frictionlib.b", "frictionlib.c",
                                             "frictionlib.sub", "frictionlib.sub.e", "frictionlib.unused")
    # the pipeline's machinery is neither part of the version nor followed
    assert code.closure("frictionlib.steps") == ("frictionlib", "frictionlib.a", "frictionlib.b", "frictionlib.book",
                                                 "frictionlib.c", "frictionlib.steps", "frictionlib.sub",
                                                 "frictionlib.sub.e", "frictionlib.unused")
    before = code.version("frictionlib.a")
    edited = dict(PACKAGE)
    edited["frictionlib/a.py"] = edited["frictionlib/a.py"].replace('"""Docs."""', '"""Other docs,\n    two lines."""')
    edited["frictionlib/c.py"] = "# a comment\n__all__ = [\"X\"]\nX = 1  # the value\n"
    assert _package(tmp_path / "docs", edited).version("frictionlib.a") == before   # comments, docs, __all__
    edited["frictionlib/c.py"] = "X = 2\n"
    after = _package(tmp_path / "code", edited).version("frictionlib.a")
    assert [m for m in before if before[m] != after[m]] == ["frictionlib.c"]
    with pytest.raises(KeyError, match="no module"):
        code.closure("frictionlib.missing")


def test_the_manifest_file_is_checked_and_names_producers(tmp_path):
    assert manifest.read(tmp_path) == manifest.empty() and manifest.producer(tmp_path, "x.csv") is None
    manifest.write(tmp_path, {"s": {"products": {"x.csv": "0"}}, "gone": {"products": {}}}, keep=["s"])
    assert manifest.producer(tmp_path, "x.csv") == "s" and list(manifest.read(tmp_path)["steps"]) == ["s"]
    (tmp_path / manifest.MANIFEST_FILE).write_text('{"steps": [1]}')
    with pytest.raises(ValueError, match="not a pipeline manifest"):
        manifest.read(tmp_path)
    assert manifest.producer(tmp_path, "x.csv") is None


def test_static_reads_guess_from_literals_and_attributes(tmp_path):
    code = _package(tmp_path, {"frictionlib/__init__.py": "",
                               "frictionlib/s.py": 'def f(c):\n    """noise is not read here"""\n'
                                                   '    return c.section("tracking"), c.setup, c.external_path("x")\n'})
    reads, external = staleness.static_reads(["frictionlib.s"], code, ["tracking.json", "noise.json", "setup.json",
                                                                        "v1_design.json"], {"setup": ["setup.json"]})
    assert reads == {"tracking.json", "setup.json"} and external
