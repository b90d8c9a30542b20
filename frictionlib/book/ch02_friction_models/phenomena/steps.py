"""The pipeline step of chapter 2: the plant's presliding range and the check of the paper's Figure 2.

Both are cheap (a few seconds, most of it the band check repeated on other
junction populations); they are pipeline products because other
chapters and the scorecard use them: chapter 4 states the same presliding
range (:meth:`frictionlib.book.results.ResultStore.presliding_range`), and the
scorecard reads ``fig2.band_present`` from ``scorecard_friction.csv``.
"""
from __future__ import annotations

from frictionlib.book import pipeline
from frictionlib.book import scorecard
from frictionlib.book.ch02_friction_models.phenomena.presliding import book_presliding_range, figure2, figure2_surfaces

__all__ = ["PRESLIDING_RANGE", "SCORECARD", "produce_friction_phenomena"]

#: the product with the plant's presliding range (read with ResultStore.presliding_range)
PRESLIDING_RANGE = "presliding_range.json"
#: the scorecard quantities of chapter 2
SCORECARD = "scorecard_friction.csv"


@pipeline.step("friction_phenomena", produces=[PRESLIDING_RANGE, SCORECARD])
def produce_friction_phenomena(config) -> None:
    """The plant's presliding range (chapter 2) and the scorecard check of the paper's Figure 2."""
    scan, settings = book_presliding_range(config)
    distance = scan.at(settings.speed)
    config.results.write_json(PRESLIDING_RANGE, {
        "description": (
            "The presliding range of the book's plant (chapter 2): the displacement after a reversal at constant "
            "speed at which the friction comes back within the v1 tolerance (data/v1_design.json) of its sliding "
            "level, median over the reversals; 'distance' at 'speed' is the one value the book states, the other "
            "entries the scan over reversal speeds (frictionlib.uncertainty_band.presliding_range, protocol in "
            "data/friction_phenomena.json). SI units."),
        "distance": distance,
        "speed": settings.speed,
        "tolerance": scan.tolerance,
        "speeds": scan.speeds,
        "sliding_level": scan.sliding_level,
        "distances": scan.distance,
        "distances_min": scan.branches.min(axis=1),
        "distances_max": scan.branches.max(axis=1),
    })
    band = figure2(config)
    others = figure2_surfaces(config)
    config.results.write_csv(SCORECARD, scorecard.quantity_table([
        ("fig2.band_present", float(band.band_present)),
        ("fig2.band_share", float(others.mean())),
        ("fig2.surfaces", float(others.size)),
        ("fig2.v1", band.v1),
        ("fig2.v1_fraction", band.v1 / band.peak_speed),
        ("presliding.range", distance),
    ]))
