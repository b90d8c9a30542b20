"""The pipeline's mechanics on toy steps: order, from-scratch runs, products, and the comparison."""
import json

import pandas as pd
import pytest

from frictionlib.book import pipeline
from frictionlib.book.config import BookConfig
from frictionlib.book.pipeline import Product


@pytest.fixture
def toy(monkeypatch):
    """An isolated registry holding three toy steps: a -> b -> c (c also needs a)."""
    monkeypatch.setattr(pipeline, "STEPS", {})
    monkeypatch.setattr(pipeline, "STEP_MODULES", ())

    @pipeline.step("a", produces=["a.json"])
    def make_a(config):
        config.results.write_json("a.json", {"value": 2.0})

    @pipeline.step("b", produces=["b.csv"], needs=["a"])
    def make_b(config):
        value = config.results.read_json("a.json", "value")
        config.results.write_csv("b.csv", pd.DataFrame({"x": [1.0, 2.0], "y": [value, 3 * value]}))

    @pipeline.step("c", produces=[Product("c.json", rtol=1e-3, why="toy tolerance")], needs=["b", "a"])
    def make_c(config):
        total = config.results.read_csv("b.csv")["y"].sum()
        config.results.write_json("c.json", {"total": total})

    return pipeline.STEPS


def _config(tmp_path):
    return BookConfig.load().with_results(tmp_path / "results")


def test_order_puts_needs_first(toy):
    assert pipeline.order() == ["a", "b", "c"]
    assert pipeline.order(["b"]) == ["a", "b"]
    with pytest.raises(KeyError, match="no pipeline step 'zz'"):
        pipeline.order(["zz"])


def test_cycle_and_duplicates_are_refused(toy):
    pipeline.STEPS["a"] = pipeline.Step("a", lambda c: None, (Product("a.json"),), ("c",))
    with pytest.raises(ValueError, match="cycle"):
        pipeline.collect()
    with pytest.raises(ValueError, match="at least one"):
        pipeline.step("d", produces=[])


def test_fresh_run_writes_products_and_leaves_other_files(toy, tmp_path):
    config = _config(tmp_path)
    config.results.folder.mkdir(parents=True)
    (config.results.folder / "study.csv").write_text("kept\n")
    (config.results.folder / "a.json").write_text('{"value": 99.0}')   # stale: must not be read
    ran = pipeline.run(config, workers=1)
    assert ran == ["a", "b", "c"]
    assert config.results.read_json("c.json")["total"] == 8.0
    assert (config.results.folder / "study.csv").read_text() == "kept\n"
    assert not list(tmp_path.glob(".pipeline-*")), "the scratch folder must be removed"


def test_parallel_run_equals_serial_run(toy, tmp_path):
    a, b = _config(tmp_path / "serial"), _config(tmp_path / "parallel")
    pipeline.run(a, workers=1)
    # worker processes are forked from this one, so they hold the toy registry too
    pipeline.run(b, workers=2)
    assert pipeline.compare(a.results.folder, b.results.folder) == []


def test_failed_step_leaves_the_target_untouched(toy, tmp_path):
    config = _config(tmp_path)
    pipeline.STEPS.pop("b")

    @pipeline.step("b", produces=["b.csv"], needs=["a"])
    def broken(config):
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        pipeline.run(config, workers=1)
    assert not config.results.exists("a.json")


def test_step_that_forgets_its_product_fails(toy, tmp_path):
    pipeline.STEPS.pop("a")

    @pipeline.step("a", produces=["a.json", "extra.csv"])
    def forgetful(config):
        config.results.write_json("a.json", {"value": 1.0})

    with pytest.raises(RuntimeError, match=r"did not write.*extra\.csv"):
        pipeline.run(_config(tmp_path), steps=["a"], workers=1)


def test_compare_finds_corruption(toy, tmp_path):
    a, b = _config(tmp_path / "stored"), _config(tmp_path / "fresh")
    pipeline.run(a, workers=1)
    pipeline.run(b, workers=1)
    assert pipeline.compare(a.results.folder, b.results.folder) == []
    # a changed CSV cell
    path = a.results.folder / "b.csv"
    path.write_text(path.read_text().replace("6", "6.000001"))
    problems = pipeline.compare(a.results.folder, b.results.folder)
    assert len(problems) == 1 and "b.csv: column 'y'" in problems[0]
    # within a declared tolerance, not a difference; beyond it, one
    c = a.results.folder / "c.json"
    c.write_text(json.dumps({"total": 8.004}))
    assert not any("c.json" in p for p in pipeline.compare(a.results.folder, b.results.folder))
    c.write_text(json.dumps({"total": 8.1}))
    assert any("c.json: .total" in p for p in pipeline.compare(a.results.folder, b.results.folder))
    c.unlink()
    assert any("c.json: not in the stored" in p for p in pipeline.compare(a.results.folder, b.results.folder))


def test_loose_tolerance_needs_a_reason():
    with pytest.raises(ValueError, match="reason"):
        Product("x.csv", rtol=1e-3)
    with pytest.raises(ValueError, match="rtol"):
        Product("x.csv", rtol=float("nan"))
    with pytest.raises(ValueError, match="name"):
        Product("../x.csv")


def test_bad_workers(toy, tmp_path):
    with pytest.raises(ValueError, match="workers"):
        pipeline.run(_config(tmp_path), workers=0)
    with pytest.raises(KeyError, match="no pipeline step"):
        pipeline.run(_config(tmp_path), steps=["nope"])


def test_the_book_pipeline_is_a_valid_graph():
    steps = pipeline.collect()
    assert steps, "the book declares pipeline steps"
    order = pipeline.order()
    for name in order:
        for need in steps[name].needs:
            assert order.index(need) < order.index(name)


def test_a_step_reading_an_undeclared_product_fails_from_scratch(toy, tmp_path):
    pipeline.STEPS.pop("c")

    @pipeline.step("c", produces=["c.json"], needs=["a"])      # reads b.csv without needing "b"
    def sloppy(config):
        total = config.results.read_csv("b.csv")["y"].sum()
        config.results.write_json("c.json", {"total": total})

    with pytest.raises(FileNotFoundError, match="b.csv"):
        pipeline.run(_config(tmp_path), workers=1)
