"""Names other chapters' modules still import from ``tracking`` (kept while they move to the configuration).

:mod:`frictionlib.experiments.noise_robustness` (chapter 5) and
:mod:`frictionlib.experiments.derivation` (chapter 1) used these helpers of
the old one-module ``tracking``; they read ``data/`` on their own, which the
chapter-3 code no longer does. Delete this module when no module imports
these names (``grep -rn "tracking\\." frictionlib``); chapter 3 uses none of them.
"""
from __future__ import annotations

from ...controllers import DivergenceGuard, PFeedforwardParams, build_controller as _build  # noqa: F401
from ...params import read_json, data_path
from ...references import FilteredRandomParams
from .loop import error_measures  # noqa: F401

PLANT_MASS = 1.0
SUBSTEPS = 10
REFERENCE_FILE = "reference_random.json"
TUNED_FILE = "controllers_tuned.json"
PAPER_FILE = "paper_results.json"


def reference_params() -> FilteredRandomParams:
    """The reference parameters of ``data/reference_random.json``."""
    return FilteredRandomParams.load(REFERENCE_FILE)


def plant():
    """The book's plant: the 1 kg mass on the asperity-level friction of ``data/plant_asperity.json``."""
    from ...friction.asperity import AsperityModel
    from ...plant import Plant

    return Plant(PLANT_MASS, AsperityModel.plant())


def identified_gms():
    """The GMS of ``data/gms_identified.json``."""
    from ...friction.gms import GMS, GMSParams

    return GMS(GMSParams.load("gms_identified.json"))


def build_controller(params, friction_estimate=None):
    """The controller of a parameter set; a feedforward gets ``friction_estimate`` (default :func:`identified_gms`)."""
    if isinstance(params, PFeedforwardParams):
        return _build(params, friction_estimate=identified_gms() if friction_estimate is None else friction_estimate)
    return _build(params)


def paper_results() -> dict:
    """The paper's numbers (``data/paper_results.json``)."""
    return read_json(data_path(PAPER_FILE))
