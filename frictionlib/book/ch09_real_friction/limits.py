"""What the limits of chapter 9's plant do to its verdicts: the pipeline step ``real_plant_limits``.

The plant of :mod:`.loop` takes the GMS fitted to the tribometer record as the
friction of the book's 1 kg stage. Four things about that are assumptions, not
measurements, and each is varied here on the plant while everything else is
held:

- *normal load*: the tribometer pressed its contact with the record's normal
  force (about 5 N), the stage weighs ``m g`` (9.81 N for 1 kg). Read with
  Amontons' law, the friction force scales with the load ratio ``m g / N``:
  every force of the GMS (``Fc``, ``Fs``, ``sigma2``), its stiffnesses (the
  presliding distances kept) and ``C`` (the relaxation times kept) are scaled, on the plant alone (the controllers
  designed from the record as measured) and on the plant and the design (the
  feedforward's GMS and the SMC's ``F_s, f_p, f_s`` scaled with it);
- *instrument compliance*: the fitted stiffness is that of the contact in
  series with the instrument; the contact alone is stiffer. The plant's
  stiffnesses are multiplied by ``stiffness_factors`` (the design keeps the
  record's);
- *the attraction constant* ``C`` of the slip law, which the record does not
  identify (the two halves' fits differ by a factor of about 80): the plant's
  ``C`` is set to each of ``attraction_constants``, on the identified curve and
  on the weakening curve below (on a flat curve ``C`` cannot act: an element
  that breaks loose is already at its sliding force);
- *the Stribeck curve above the identified speed*: the record slides at one
  speed (its speed scale, about 0.25 mm/s), the references run up to a hundred
  times faster, and the fit is flat. Two extrapolations: friction that weakens
  to ``weakening_fraction`` of the identified level with a Stribeck velocity
  ``weakening_speed_factor`` times the record's speed scale (at that speed the
  curve is within a few per cent of the identified level), and friction that
  strengthens by ``strengthening_fraction`` of the level at the references'
  95th-percentile speed (a viscous term).

Every variant runs the controllers tuned on the identified plant
(``controllers_real.json``) unchanged, on the first ``seeds`` Table 2
references; P/SMC and P+FF/SMC are the paired per-reference ratios of the RMS
error with their intervals (chapter 3's :func:`~frictionlib.book.ch03_smc_tuning.table2.summary`),
decided against the paper's ratios by :func:`frictionlib.verdicts.equivalence`
with the scorecard's tolerance. ``verdict changed`` compares each variant's
verdict with the identified plant's on the same references.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import verdicts
from frictionlib.book import pipeline
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings, run_schemes, summary
from frictionlib.book.ch09_real_friction.loop import load_loop_settings, real_loop, tuned_sets, TUNED_FILE
from frictionlib.book.ch09_real_friction.settings import SECTION, load_settings
from frictionlib.book.ch09_real_friction.tribometer import MODELS_FILE, record_summary
from frictionlib.book.schemes import label
from frictionlib.friction.gms import GMS, GMSParams
from frictionlib.params import ParameterSet
from frictionlib.plant import Plant
from frictionlib.validation import fraction, positive, positive_int

__all__ = ["LIMITS", "PRODUCT", "REFERENCE_PERCENTILE", "CLAIMS", "PlantLimitSettings", "Variant", "plant_variants", "variant_ratios",
           "limit_table", "LimitInputs", "limit_inputs", "produce_plant_limits"]

#: the limits of the plant, in the order the table and the chapter state them
LIMITS = ("as identified", "normal load", "instrument compliance", "attraction constant", "Stribeck extrapolation")
PRODUCT = "real_plant_limits.csv"
#: the percentile of the references' speed the strengthening curve is placed at
REFERENCE_PERCENTILE = 95.0
#: the ratio claims decided per variant: scheme key -> the name of its column
CLAIMS = {"P": "P/SMC", "P_feedforward": "P+FF/SMC"}


@dataclass(frozen=True)
class PlantLimitSettings(ParameterSet):
    """The variants of the plant (``data/real_friction.json``, entry ``plant_limits``; module docstring).

    seeds : the first Table 2 references each variant runs on (>= 20); stiffness_factors : the plant's
    stiffness over the identified one (> 1: the contact without the instrument); attraction_constants :
    the plant's ``C`` [N/s]; weakening_fraction : the sliding level far above the identified speed over the
    identified level (in (0, 1)); weakening_speed_factor : the weakening curve's Stribeck velocity over the
    record's speed scale; strengthening_fraction : the viscous rise at the references' 95th-percentile speed
    over the identified level
    """

    seeds: int = 20
    stiffness_factors: tuple = (2.0, 5.0)
    attraction_constants: tuple = (1.0, 10.0, 100.0, 1000.0)
    weakening_fraction: float = 0.7
    weakening_speed_factor: float = 4.0
    strengthening_fraction: float = 0.3

    def __post_init__(self):
        if positive_int("seeds", self.seeds) < 20:
            raise ValueError(f"seeds must be >= 20 (the verdicts are on >= 20 references), got {self.seeds}")
        factors = tuple(positive("stiffness_factors", f) for f in self.stiffness_factors)
        if not factors or min(factors) <= 1.0:
            raise ValueError(f"stiffness_factors must be > 1 (the contact is stiffer than contact plus "
                             f"instrument), got {self.stiffness_factors!r}")
        object.__setattr__(self, "stiffness_factors", factors)
        cs = tuple(positive("attraction_constants", c) for c in self.attraction_constants)
        if len(cs) < 2:
            raise ValueError(f"attraction_constants must hold at least two values, got {self.attraction_constants!r}")
        object.__setattr__(self, "attraction_constants", cs)
        w = fraction("weakening_fraction", self.weakening_fraction)
        if not 0.0 < w < 1.0:
            raise ValueError(f"weakening_fraction must be in (0, 1), got {w}")
        object.__setattr__(self, "weakening_speed_factor", positive("weakening_speed_factor",
                                                                    self.weakening_speed_factor))
        object.__setattr__(self, "strengthening_fraction", positive("strengthening_fraction",
                                                                    self.strengthening_fraction))


@dataclass(frozen=True, eq=False)
class Variant:
    """One reading of the plant: ``limit`` (one of :data:`LIMITS`), its ``name``, the plant's and the
    feedforward's GMS, and the factor on the SMC's friction variables (1 unless the design is scaled)."""

    limit: str
    name: str
    plant: GMSParams
    feedforward: GMSParams
    smc_scale: float = 1.0


def _scaled_forces(p: GMSParams, factor: float) -> GMSParams:
    """``p`` with every force (and so the stiffnesses, the presliding distances kept) times ``factor``."""
    return dataclasses.replace(p, k=p.k * factor, Fc=p.Fc * factor, Fs=p.Fs * factor, sigma2=p.sigma2 * factor,
                               C=p.C * factor)


def plant_variants(plant: GMSParams, feedforward: GMSParams, load_ratio: float, speed_scale: float,
                   reference_speed: float, settings: PlantLimitSettings) -> list[Variant]:
    """The variants of the module docstring, the identified plant first.

    Parameters
    ----------
    plant, feedforward
        the identified plant's GMS and the feedforward's (both flat: ``Fs == Fc``)
    load_ratio
        the stage's weight over the tribometer's normal force, > 0
    speed_scale
        the record's sliding speed [m/s] (its speed scale), > 0
    reference_speed
        the references' 95th-percentile speed [m/s], > 0
    settings
        the :class:`PlantLimitSettings`

    Raises
    ------
    ValueError
        a speed or the load ratio not > 0, or a plant whose Stribeck curve is not flat (the
        extrapolations start from the one identified level)
    """
    load_ratio = positive("load_ratio", load_ratio)
    speed_scale = positive("speed_scale", speed_scale)
    reference_speed = positive("reference_speed", reference_speed)
    if plant.Fs != plant.Fc:
        raise ValueError(f"plant: the extrapolations start from a flat identified curve, got Fs = {plant.Fs} "
                         f"and Fc = {plant.Fc}")
    level = plant.Fc
    weakening = dataclasses.replace(plant, Fs=level, Fc=settings.weakening_fraction * level,
                                    Vs=settings.weakening_speed_factor * speed_scale)
    out = [Variant("as identified", "the GMS fitted to the record", plant, feedforward),
           Variant("normal load", f"forces x{load_ratio:.3g}, the plant only", _scaled_forces(plant, load_ratio),
                   feedforward),
           Variant("normal load", f"forces x{load_ratio:.3g}, the plant and the design",
                   _scaled_forces(plant, load_ratio), _scaled_forces(feedforward, load_ratio), load_ratio)]
    out += [Variant("instrument compliance", f"stiffness x{f:g}", dataclasses.replace(plant, k=plant.k * f),
                    feedforward) for f in settings.stiffness_factors]
    out += [Variant("attraction constant", f"C = {c:g} N/s", dataclasses.replace(plant, C=c), feedforward)
            for c in settings.attraction_constants]
    out += [Variant("attraction constant", f"C = {c:g} N/s, weakening curve", dataclasses.replace(weakening, C=c),
                    feedforward) for c in (min(settings.attraction_constants), max(settings.attraction_constants))]
    out += [Variant("Stribeck extrapolation", f"weakening to {settings.weakening_fraction:g} of the level",
                    weakening, feedforward),
            Variant("Stribeck extrapolation", f"strengthening by {settings.strengthening_fraction:g} of the level "
                    "at the references' speed",
                    dataclasses.replace(plant, sigma2=plant.sigma2 + settings.strengthening_fraction * level
                                        / reference_speed), feedforward)]
    return out


def variant_ratios(loop, tuned: dict, variant: Variant, seeds, paper: dict) -> pd.DataFrame:
    """P, P+FF and the SMC on ``variant``'s plant: chapter 3's Table 2 summary of the three (ratios to the SMC)."""
    smc = tuned["SMC"]
    if variant.smc_scale != 1.0:
        smc = dataclasses.replace(smc, static_friction=smc.static_friction * variant.smc_scale,
                                  presliding_uncertainty=smc.presliding_uncertainty * variant.smc_scale,
                                  sliding_uncertainty=smc.sliding_uncertainty * variant.smc_scale)
    the_loop = dataclasses.replace(loop, plant=Plant(loop.plant.mass, GMS(variant.plant)),
                                   friction_estimate=GMS(variant.feedforward))
    schemes = ("P", "P_feedforward", "SMC")
    runs, _ = run_schemes(the_loop, {**tuned, "SMC": smc}, seeds, schemes)
    return summary(runs, paper, schemes)


def limit_table(loop, tuned: dict, variants, seeds, paper: dict, tolerance: float) -> pd.DataFrame:
    """One row per variant: the limit, the variant, the mean RMS error of P, P+FF and the SMC [m], per claim of
    :data:`CLAIMS` the ratio with its interval, the paper's ratio, the verdict and whether it differs from the
    identified plant's (the first variant)."""
    rows = []
    for variant in variants:
        table = variant_ratios(loop, tuned, variant, seeds, paper).set_index("scheme")
        row = {"limit": variant.limit, "variant": variant.name, "seeds": int(table.loc["SMC", "seeds"]),
               "diverged": int(table["diverged"].sum())}
        row.update({f"{label(key)} rms": table.loc[key, "rms"] for key in ("P", "P_feedforward", "SMC")})
        for key, name in CLAIMS.items():
            r = table.loc[key]
            estimate = verdicts.Estimate(r["ratio_rms"], r["ratio_rms_low"], r["ratio_rms_high"])
            row.update({name: estimate.value, f"{name} low": estimate.low, f"{name} high": estimate.high,
                        f"paper {name}": r["paper_ratio_rms"],
                        f"{name} verdict": verdicts.equivalence(estimate, r["paper_ratio_rms"], tolerance)})
        rows.append(row)
    out = pd.DataFrame(rows)
    for name in CLAIMS.values():
        out[f"{name} verdict changed"] = out[f"{name} verdict"] != out[f"{name} verdict"].iloc[0]
    return out.astype({c: object for c in out.columns if out[c].dtype == object})


@dataclass(frozen=True)
class LimitInputs:
    """What the variants are placed by (SI): the record's median normal force [N] and sliding speed (its speed
    scale) [m/s], the stage's weight ``m g`` [N] and its ratio to that force, the references' 95th-percentile
    speed [m/s], and the references (Table 2's first ``seeds``)."""

    normal_force: float
    stage_weight: float
    speed_scale: float
    reference_speed: float
    seeds: tuple

    @property
    def load_ratio(self) -> float:
        return self.stage_weight / self.normal_force


def limit_inputs(config, loop, settings: PlantLimitSettings) -> LimitInputs:
    """The :class:`LimitInputs` of the configuration: the tribometer record's summary and ``loop``'s references."""
    data, records = load_settings(config)
    record = record_summary(config, data, records["tribometer"])
    seeds = tuple(Table2Settings.from_config(config).seeds[:settings.seeds])
    speed = float(np.percentile(np.abs(loop.reference(seeds).velocity), REFERENCE_PERCENTILE))
    return LimitInputs(normal_force=float(record["normal_force"]), stage_weight=loop.mass * data.gravity,
                       speed_scale=float(record["speed_scale"]), reference_speed=speed, seeds=seeds)


@pipeline.step("real_plant_limits", needs=["real_friction_identification", "real_friction"], produces=[PRODUCT])
def produce_plant_limits(config) -> None:
    """What chapter 9's plant limits (load, compliance, C, the Stribeck curve) do to its P/SMC and P+FF/SMC verdicts."""
    config.results.require(MODELS_FILE)
    config.results.require(TUNED_FILE)
    settings = config.section(SECTION, PlantLimitSettings, key="plant_limits")
    loop = real_loop(config, load_loop_settings(config))
    inputs = limit_inputs(config, loop, settings)
    variants = plant_variants(loop.plant.friction.params, loop.friction_estimate.params, inputs.load_ratio,
                              inputs.speed_scale, inputs.reference_speed, settings)
    tolerance = fraction("tolerance", config.section("scorecard").get("tolerance"))
    table = limit_table(loop, tuned_sets(config.results), variants, inputs.seeds, config.paper["table2"], tolerance)
    config.results.write_csv(PRODUCT, table)
