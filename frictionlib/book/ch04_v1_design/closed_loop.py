"""Chapter 4's closed loop: the tuned SMC around the designed ``v1`` (pipeline step ``v1_closed_loop``).

The SMC follows the book's random reference with its switching speed set to
``factor * designed v1`` per reference seed, over the factors of
``data/v1_design.json``; the calibration factor is the swept factor with the
least mean RMS error. The settings and the law come from
:mod:`frictionlib.book.ch04_v1_design.design`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import uncertainty_band as ub
from frictionlib.book import pipeline
from frictionlib.book.display import interval_cell
from frictionlib.book.ch04_v1_design.design import V1DesignParams, settings
from frictionlib.controllers import SlidingMode, SlidingModeParams
from frictionlib.metrics import max_error, rms_error, total_variation_rate
from frictionlib.plant import Plant
from frictionlib.references import FilteredRandomParams, filtered_random
from frictionlib.simulate import simulate
from frictionlib.stats import interval, paired_ratio
from frictionlib.units import MM, UM
from frictionlib.validation import instance

__all__ = ["SWEEP", "CALIBRATION", "ClosedLoopV1Sweep", "closed_loop_v1_sweep", "tuned_smc", "produce_v1_closed_loop"]

#: the products of the step
SWEEP, CALIBRATION = "v1_sweep.csv", "v1_calibration.json"


@dataclass(frozen=True, eq=False)
class ClosedLoopV1Sweep:
    """SMC on the plant following the random reference, switching speed = ``factor * designed v1`` per seed.

    ``rms_error``, ``max_error`` [m], ``control_tv`` [N/s], ``velocity_error_rms``
    (RMS of ``xdot - xdot_d``, m/s) and ``presliding_fraction`` (share of control
    periods with ``|xdot| < v1``, the SMC's presliding regime) have shape
    ``(n_seeds, n_factors)``, as ``v1`` [m/s]; all after the reference's transient.
    """

    seeds: np.ndarray
    factors: np.ndarray
    designed_v1: np.ndarray
    v1: np.ndarray
    rms_error: np.ndarray
    max_error: np.ndarray
    control_tv: np.ndarray
    velocity_error_rms: np.ndarray
    presliding_fraction: np.ndarray

    _COLUMNS = {"v1": "v1_m_per_s", "rms_error": "rms_error_m", "max_error": "max_error_m",
                "control_tv": "control_tv_N_per_s", "velocity_error_rms": "velocity_error_rms_m_per_s",
                "presliding_fraction": "presliding_fraction"}

    @property
    def design_index(self) -> int:
        return int(np.flatnonzero(self.factors == 1.0)[0])

    @property
    def optimum_index(self) -> int:
        """The factor with the least mean RMS error over the seeds."""
        return int(np.argmin(self.rms_error.mean(axis=0)))

    @property
    def optimum_factor(self) -> float:
        return float(self.factors[self.optimum_index])

    @property
    def seed_optimum_factor(self) -> np.ndarray:
        """Each seed's own best factor."""
        return self.factors[np.argmin(self.rms_error, axis=1)]

    def ratio_to(self, index: int, column: str = "rms_error", of: int | None = None) -> tuple[float, float, float]:
        """Paired ratio over the seeds of ``column`` at factor ``of`` (default: the optimum) to factor ``index``."""
        values = getattr(self, column)
        of = self.optimum_index if of is None else of
        return paired_ratio(values[:, of], values[:, index])

    def calibration(self, design_method: str) -> ub.V1Calibration:
        """The calibration factor of the design rule (the least mean RMS error) with its gain over the design."""
        ratio, low, high = self.ratio_to(self.design_index)
        return ub.V1Calibration(factor=self.optimum_factor, design_method=design_method, n_seeds=self.seeds.size,
                                rms_ratio=ratio, rms_ratio_low=low, rms_ratio_high=high)

    def to_table(self) -> pd.DataFrame:
        """One row per run (seed, factor), SI units in the column names (``v1_sweep.csv``)."""
        n_seed, n_fac = self.rms_error.shape
        out = {"seed": np.repeat(self.seeds, n_fac), "v1_factor": np.tile(self.factors, n_seed),
               "designed_v1_m_per_s": np.repeat(self.designed_v1, n_fac)}
        out.update({col: getattr(self, name).ravel() for name, col in self._COLUMNS.items()})
        return pd.DataFrame(out)

    @classmethod
    def from_table(cls, df: pd.DataFrame) -> "ClosedLoopV1Sweep":
        """The sweep back from its per-run table (seed-major, every factor for every seed)."""
        seeds = pd.unique(df["seed"])
        factors = np.sort(pd.unique(df["v1_factor"]))
        shape = (seeds.size, factors.size)
        if len(df) != seeds.size * factors.size:
            raise ValueError(f"the sweep table must hold every factor for every seed, got {len(df)} rows")
        ordered = df.set_index(["seed", "v1_factor"]).loc[[(s, f) for s in seeds for f in factors]]
        fields = {name: ordered[col].to_numpy(float).reshape(shape) for name, col in cls._COLUMNS.items()}
        return cls(seeds=np.asarray(seeds), factors=factors,
                   designed_v1=ordered["designed_v1_m_per_s"].to_numpy(float).reshape(shape)[:, 0], **fields)

    def table(self) -> pd.DataFrame:
        """Per factor, for the reader: RMS error with its 95 % interval, the paired ratio to the design,
        maximum error, velocity error, presliding share and the seeds whose best factor it is."""
        rows = []
        best = self.seed_optimum_factor
        for j, f in enumerate(self.factors):
            mean, low, high = interval(self.rms_error[:, j] * UM)
            ratio = self.ratio_to(self.design_index, of=j)[0]
            rows.append({"$v_1$ / design": f, "RMS error (µm)": interval_cell(mean, low, high),
                         "RMS / RMS at design": ratio,
                         "max error (µm)": self.max_error[:, j].mean() * UM,
                         "velocity error (mm/s)": self.velocity_error_rms[:, j].mean() * MM,
                         "presliding (%)": 100 * self.presliding_fraction[:, j].mean(),
                         "seeds best": int(np.sum(np.isclose(best, f)))})
        return pd.DataFrame(rows).astype({"RMS error (µm)": object})


def closed_loop_v1_sweep(plant: Plant, smc: SlidingModeParams, law: ub.V1Law, design: V1DesignParams,
                         reference: FilteredRandomParams, period: float, substeps: int) -> ClosedLoopV1Sweep:
    """ONE batched ``simulate()`` call over seeds x factors of the switching speed.

    ``smc`` is the tuned SMC with only ``presliding_velocity`` replaced (a ``(B,)``
    array: ``factor * design_v1(law, reference seed, design_method)``); the plant is
    shared by every run, the true state fed back, errors counted after the
    reference's ``transient``.
    """
    instance("plant", plant, Plant)
    instance("smc", smc, SlidingModeParams)
    if np.ndim(smc.presliding_velocity) != 0:
        raise ValueError("smc must have a scalar presliding_velocity (the sweep sets one per run)")
    ref = filtered_random(reference, seeds=design.reference_seeds, period=period)
    designed = ub.design_v1(law, ref.position, ref.period, ref.velocity, ref.acceleration,
                            method=design.design_method)
    factors = np.array(design.v1_factors)
    n_seed, n_fac = ref.batch, factors.size
    v1 = designed[:, None] * factors[None, :]
    runs = np.repeat(np.arange(n_seed), n_fac)            # seed-major: run = seed * n_fac + factor
    params = dataclasses.replace(smc, presliding_velocity=v1.ravel())
    result = simulate(plant, SlidingMode(params), ref.take(runs), substeps=substeps,
                      record=("reference_velocity", "velocity", "feedback_velocity", "control"))
    T, transient, shape = result.period, reference.transient, (n_seed, n_fac)
    start = int(np.ceil(transient / T - 1e-9))
    presliding = np.abs(result.feedback_velocity[:, start:]) < params.presliding_velocity[:, None]
    return ClosedLoopV1Sweep(
        seeds=np.array(design.reference_seeds), factors=factors, designed_v1=designed, v1=v1,
        rms_error=rms_error(result.error, T, transient).reshape(shape),
        max_error=max_error(result.error, T, transient).reshape(shape),
        control_tv=total_variation_rate(result.control, T, transient).reshape(shape),
        velocity_error_rms=rms_error(result.velocity - result.reference_velocity, T, transient).reshape(shape),
        presliding_fraction=presliding.mean(axis=1).reshape(shape))


def tuned_smc(config, key: str) -> SlidingModeParams:
    """The tuned switching SMC (chapter 3's ``controllers_tuned.json``, entry ``key``)."""
    smc = config.results.tuned(key)
    if not isinstance(smc, SlidingModeParams):
        raise ValueError(f"controllers_tuned.json entry {key!r} is a {type(smc).__name__}, not SlidingMode parameters")
    return smc


@pipeline.step("v1_closed_loop", needs=["v1_law", "tuning"], produces=[
    SWEEP,
    CALIBRATION])
def produce_v1_closed_loop(config) -> None:
    """The tuned SMC over switching speeds around the designed v1, and the calibration factor."""
    design = settings(config)
    sweep = closed_loop_v1_sweep(config.book_plant(), tuned_smc(config, design.smc_key), config.results.v1_law(),
                                 design, config.reference, config.setup.control_period, config.setup.substeps)
    config.results.write_csv(SWEEP, sweep.to_table())
    config.results.write_params(CALIBRATION, sweep.calibration(design.design_method), description=(
        "Closed-loop calibration of the v1 design rule (pipeline step v1_closed_loop, "
        "frictionlib.book.ch04_v1_design.closed_loop): the SMC's switching speed is factor * design_v1(v1_law, reference, "
        "design_method); factor = the swept factor with the least mean RMS error over the reference seeds of "
        "data/v1_design.json (per-run results in v1_sweep.csv); rms_ratio = paired ratio of the RMS error at "
        "factor to that at the design (factor 1), with its 95 % interval."))

