"""The stored derived results are what the pipeline produces now: regenerated from scratch and compared.

A stale result (code or inputs changed since it was written) or a corrupted
one fails here, with the file, the column or key, and the first difference.
This is the most expensive test of the suite (the whole pipeline, on both
cores); ``-m "not regeneration"`` leaves it out while developing.
"""
import pytest

from frictionlib.book import pipeline
from frictionlib.book.config import BookConfig

pytestmark = pytest.mark.regeneration

#: files of data/results/ that no step of ``make results`` produces, and why
NOT_PIPELINE_PRODUCTS = {
}


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    config = BookConfig.load()
    fresh = config.with_results(tmp_path_factory.mktemp("regenerated") / "results")
    pipeline.run(fresh, workers=2)
    return config, fresh


def test_every_stored_product_is_regenerated_equal(regenerated):
    config, fresh = regenerated
    problems = pipeline.compare(config.results.folder, fresh.results.folder)
    assert not problems, "stored results differ from a fresh `make results`:\n" + "\n".join(problems)


def test_every_stored_result_file_has_a_producer():
    config = BookConfig.load()
    steps = pipeline.collect()
    products = {p.name for s in steps.values() for p in s.products}
    stored = {str(p.relative_to(config.results.folder)) for p in config.results.folder.rglob("*") if p.is_file()}
    orphans = sorted(n for n in stored - products if not any(n.startswith(k) for k in NOT_PIPELINE_PRODUCTS))
    assert not orphans, f"files in {config.results.folder} that no pipeline step produces: {orphans}"
