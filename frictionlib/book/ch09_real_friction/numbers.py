"""The numbers chapter 9's prose quotes that take more than reading one cell of a stored table.

Each function returns one group of named quantities in SI units (ratios and
fractions plain). The chapter owns the glue names and applies the display unit
(``display.glue(name, value, unit="µm")``); nothing here knows either.
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

__all__ = ["MapNumbers", "map_numbers", "PreslidingNumbers", "presliding_numbers", "RecordNumbers", "record_numbers", "ModelNumbers",
           "model_numbers", "DesignNumbers", "design_numbers", "LoopNumbers", "loop_numbers", "LimitNumbers",
           "limit_numbers"]


@dataclass(frozen=True)
class MapNumbers:
    """What the screw drives' model selection chose (``real_drive_maps.csv``).

    Attributes
    ----------
    directions : int
        The direction maps fitted (each drive's ``+`` and ``-``).
    stribeck : int
        Those among them whose speed levels resolve a Stribeck term that the F-test keeps.
    """

    directions: int
    stribeck: int


def map_numbers(maps: pd.DataFrame) -> MapNumbers:
    """The :class:`MapNumbers` of the drive maps table (columns ``drive``, ``map``, ``direction``)."""
    one_way = maps[maps["direction"].isin(["+", "-"])]
    pairs = one_way[["drive", "direction"]].drop_duplicates()
    stribeck = one_way.loc[one_way["map"] == "Stribeck", ["drive", "direction"]].drop_duplicates()
    return MapNumbers(directions=len(pairs), stribeck=len(stribeck))


@dataclass(frozen=True)
class PreslidingNumbers:
    """The presliding distance of the tribometer against the book's plant on the same path.

    Attributes
    ----------
    real, plant : float
        The presliding distance ``d`` of the tribometer's record and of the asperity plant [m].
    real_over_plant : float
        ``real / plant``.
    loop_stiffness : float
        ``2 F_s / d`` of the tribometer (its whole record's ``F_s``) [N/m]: the stiffness
        of the contact's presliding loop.
    """

    real: float
    plant: float
    real_over_plant: float
    loop_stiffness: float


def presliding_numbers(phenomena_numbers: pd.DataFrame, smc_sets: pd.DataFrame) -> PreslidingNumbers:
    """The :class:`PreslidingNumbers` of the stored phenomena numbers and SMC variables.

    Parameters
    ----------
    phenomena_numbers : DataFrame
        ``real_phenomena_numbers.csv``: ``record``, ``quantity``, ``value``.
    smc_sets : DataFrame
        ``real_smc_variables.csv``: ``set``, ``variable``, ``value``.
    """
    ev = phenomena_numbers.set_index(["record", "quantity"])["value"]
    real = ev.loc[("tribometer", "presliding distance")]
    plant = ev.loc[("asperity plant", "presliding distance")]
    level = smc_sets.set_index(["set", "variable"]).loc[("tribometer", "F_s"), "value"]
    return PreslidingNumbers(real=real, plant=plant, real_over_plant=real / plant,
                             loop_stiffness=2 * level / real)


@dataclass(frozen=True)
class RecordNumbers:
    """What the tribometer record is, beyond :func:`.tribometer.record_summary`.

    Attributes
    ----------
    rate : float
        The sampling rate, one over the nominal period [Hz].
    """

    rate: float


def record_numbers(summary: dict) -> RecordNumbers:
    """The :class:`RecordNumbers` of the record's :func:`.tribometer.record_summary`."""
    return RecordNumbers(rate=1 / summary["period"])


@dataclass(frozen=True)
class ModelNumbers:
    """The fitted models of the record.

    Attributes
    ----------
    lugre_viscous_force : float
        The first half's LuGre fit: its viscous coefficient ``sigma2`` times the record's
        speed scale [N].
    """

    lugre_viscous_force: float


def model_numbers(params: pd.DataFrame, summary: dict) -> ModelNumbers:
    """The :class:`ModelNumbers` of ``real_model_parameters.csv`` (``model``, ``fitted on``,
    ``parameter``, ``value``) and the record's :func:`.tribometer.record_summary`."""
    p = params.set_index(["model", "fitted on", "parameter"])["value"]
    return ModelNumbers(lugre_viscous_force=p[("LuGre", "first half", "sigma2")] * summary["speed_scale"])


@dataclass(frozen=True)
class DesignNumbers:
    """Chapter 4's design rule with the tribometer's presliding distance, and the start-stop runs.

    Attributes
    ----------
    largest_over_book : float
        The largest designed ``v1`` over the book's tuned ``v1``.
    start_stop_rate : float
        The slowest sampling rate of the screw drives' start-stop runs [Hz].
    """

    largest_over_book: float
    start_stop_rate: float


def design_numbers(design: pd.DataFrame, book_v1: float, attempts: pd.DataFrame) -> DesignNumbers:
    """The :class:`DesignNumbers` of ``real_v1_design.csv`` (column ``v1`` [m/s]), the book's ``v1``
    [m/s] and the start-stop attempts (``real_start_stop.csv``, column ``period_s`` [s])."""
    return DesignNumbers(largest_over_book=design["v1"].max() / book_v1,
                         start_stop_rate=1 / attempts["period_s"].max())


@dataclass(frozen=True)
class LoopNumbers:
    """The loop with the tribometer's friction against the book's plant.

    Attributes
    ----------
    layer_thickness : float
        The boundary layer of the layered SMC, ``phi / lambda`` [m].
    static_friction_over_book : float
        The SMC's ``F_s`` on this plant over that on the book's.
    smc_max_over_book, smc_max_over_paper : float
        The SMC's mean maximum error on this plant over the book's plant's and over the paper's.
    """

    layer_thickness: float
    static_friction_over_book: float
    smc_max_over_book: float
    smc_max_over_paper: float


def loop_numbers(tuned: dict, book_tuned: dict, table2: pd.DataFrame, book_table2: pd.DataFrame) -> LoopNumbers:
    """The :class:`LoopNumbers` of the tuned sets of both plants and both Table 2 summaries.

    Parameters
    ----------
    tuned, book_tuned : dict
        The controllers tuned on this plant (``SMC``, ``SMC_boundary_layer``) and on the book's (``SMC``).
    table2, book_table2 : DataFrame
        ``real_table2.csv`` and ``table2.csv``: one row per scheme, ``max`` [m] and ``paper_max`` [m].
    """
    layered = tuned["SMC_boundary_layer"]
    t2, b2 = table2.set_index("scheme"), book_table2.set_index("scheme")
    return LoopNumbers(
        layer_thickness=layered.boundary_layer / layered.bandwidth,
        static_friction_over_book=tuned["SMC"].static_friction / book_tuned["SMC"].static_friction,
        smc_max_over_book=t2.loc["SMC", "max"] / b2.loc["SMC", "max"],
        smc_max_over_paper=t2.loc["SMC", "max"] / t2.loc["SMC", "paper_max"])


@dataclass(frozen=True)
class LimitNumbers:
    """What the plant's limits do to its ratios (``real_plant_limits.csv``; dicts keyed by the variant's name).

    Attributes
    ----------
    p_ratio, ff_ratio : dict
        P/SMC and P+FF/SMC (paired mean of the per-reference RMS ratios) per variant.
    smc_rms : dict
        The SMC's mean RMS error per variant [m].
    changed : int
        The variants (the identified plant left out) under which at least one of the two verdicts changes.
    variants : int
        The variants, the identified plant left out.
    p_changed, ff_changed : int
        The variants under which P/SMC's, or P+FF/SMC's, verdict changes.
    c_effect : float
        The largest relative change of a ratio when only C changes on the identified (flat) curve.
    """

    p_ratio: dict
    ff_ratio: dict
    smc_rms: dict
    changed: int
    variants: int
    p_changed: int
    ff_changed: int
    c_effect: float


def limit_numbers(limits: pd.DataFrame) -> LimitNumbers:
    """The :class:`LimitNumbers` of the plant-limit table."""
    by = limits.set_index("variant")
    rest = limits.iloc[1:]
    p_changed, ff_changed = rest["P/SMC verdict changed"], rest["P+FF/SMC verdict changed"]
    flat_c = limits[(limits["limit"] == "attraction constant") & ~limits["variant"].str.contains("weakening")]
    base = limits.iloc[0]
    c_effect = max(float((flat_c[name] / base[name] - 1).abs().max()) for name in ("P/SMC", "P+FF/SMC"))
    return LimitNumbers(p_ratio=by["P/SMC"].to_dict(), ff_ratio=by["P+FF/SMC"].to_dict(),
                        smc_rms=by["SMC rms"].to_dict(), changed=int((p_changed | ff_changed).sum()),
                        variants=len(rest), p_changed=int(p_changed.sum()), ff_changed=int(ff_changed.sum()),
                        c_effect=c_effect)
