"""The stored derived results are what the pipeline produces now: regenerated from scratch and compared.

A stale result (code or inputs changed since it was written) or a corrupted
one fails here, with the file, the column or key, and the first difference.
Regenerating is the most expensive test of the suite (the whole pipeline, on
both cores; marked ``regeneration``, so ``-m "not regeneration"`` leaves it out
while developing). The fast check that the stored manifest is current (no step
stale for the committed inputs, code and products) is not marked: a forgotten
``make results`` fails it in seconds.
"""
import pytest

from frictionlib.book import manifest, pipeline
from frictionlib.book.config import BookConfig

#: files of data/results/ that no step of ``make results`` produces, and why
NOT_PIPELINE_PRODUCTS = {
    manifest.MANIFEST_FILE: "what each step was computed from, written by the pipeline itself",
}


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    config = BookConfig.load()
    fresh = config.with_results(tmp_path_factory.mktemp("regenerated") / "results")
    pipeline.run(fresh, workers=2)
    return config, fresh


@pytest.mark.regeneration
def test_every_stored_product_is_regenerated_equal(regenerated):
    config, fresh = regenerated
    problems = pipeline.compare(config.results.folder, fresh.results.folder)
    assert not problems, "stored results differ from a fresh `make results`:\n" + "\n".join(problems)


@pytest.mark.regeneration
def test_the_stored_manifest_records_every_read_of_a_fresh_run(regenerated):
    config, fresh = regenerated
    stored = manifest.read(config.results.folder)["steps"]
    for name, entry in manifest.read(fresh.results.folder)["steps"].items():
        assert name in stored, f"the stored manifest has no entry for the step {name!r}"
        kept = stored[name]
        assert set(entry["inputs"]) <= set(kept["inputs"]), \
            f"{name}: a fresh run reads {sorted(set(entry['inputs']) - set(kept['inputs']))}, the manifest does not say so"
        unrecorded = [p for p in entry["external"]
                      if not any(k == "." or p == k or p.startswith(k + "/") for k in kept["external"])]
        assert not unrecorded, f"{name}: a fresh run opens the real data {unrecorded}, the manifest does not say so"
        assert set(entry["upstream"]) == set(kept["upstream"]) and set(entry["code"]) == set(kept["code"])


def test_the_stored_manifest_is_current():
    config = BookConfig.load()
    stale = pipeline.plan(config)
    assert not stale, ("the stored results are not those of the committed inputs and code; run `make results` "
                       "and commit data/results:\n" + pipeline.describe(stale, config.results.folder))


def test_every_stored_result_file_has_a_producer():
    config = BookConfig.load()
    steps = pipeline.collect()
    products = {p.name for s in steps.values() for p in s.products}
    stored = {str(p.relative_to(config.results.folder)) for p in config.results.folder.rglob("*") if p.is_file()}
    orphans = sorted(n for n in stored - products if not any(n.startswith(k) for k in NOT_PIPELINE_PRODUCTS))
    assert not orphans, f"files in {config.results.folder} that no pipeline step produces: {orphans}"
