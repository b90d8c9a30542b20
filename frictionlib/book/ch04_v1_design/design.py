"""The uncertainty band ``v1`` of the asperity plant, its laws and its design (chapter 4): computation.

Everything here takes its inputs as arguments: the chapter's settings
(:class:`V1DesignParams`, ``data/v1_design.json``, parsed with
:func:`settings`), the plant, the reference and, for the closed loop, the
tuned SMC and the fitted law, which the caller reads from the book's
configuration and its result store. Drawing lives in
:mod:`frictionlib.book.ch04_v1_design.figures`.

``v1`` itself is :func:`frictionlib.uncertainty_band.measure_v1` (branch-wise,
accelerating part, median over branches) against the plant's steady sliding
curve (:func:`frictionlib.book.ch02_friction_models.phenomena.steady_sliding`),
with the one tolerance of the book (``"tolerance"`` of ``data/v1_design.json``).

Prescribed sinusoids: every run of a sweep has the same number of samples
per period, so the step length is ``h = 1/(f*samples_per_period)``, one per
run (``AsperityModel.drive`` accepts a ``(B,)`` step). The asperity model
depends on time only through contact ageing, which sees the true step, so
this is exact for the model and puts every run of the sweep into one batched
call.

Two pipeline steps (bottom of the module) produce what the chapter shows:
``v1_law`` (the sinusoid sweeps on the plant and on the plant without ageing,
the law fits, the tolerance scan, the presliding comparison, the design for
the reference, the scorecard quantities) and, in
:mod:`frictionlib.book.ch04_v1_design.closed_loop`, ``v1_closed_loop`` (the SMC
over a range of switching speeds, and the calibration factor of the design
rule). The chapter reads them back with
:func:`frictionlib.book.ch04_v1_design.report.load_results`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib import uncertainty_band as ub
from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.params import ParameterSet
from frictionlib.references import FilteredRandomParams, filtered_random
from frictionlib.validation import as_finite_array, instance, one_of, positive, positive_int, seeds as valid_seeds
from frictionlib.book.ch02_friction_models import phenomena as fp
from frictionlib.book.scorecard import quantity_table

__all__ = ["SECTION", "PLANTS", "LAW", "SINUSOIDS", "FITS", "TOLERANCE_SCAN", "PRESLIDING",
           "REFERENCE_DESIGN", "SCORECARD", "V1DesignParams", "settings", "sliding_curve", "grid_max_speed",
           "drive_sinusoids", "SinusoidSweep", "sinusoid_sweep", "no_ageing", "run_presliding_distance",
           "dwell_from_reversal", "sinusoid_table", "LawFits", "fit_laws", "tolerance_scan",
           "full_yield_distance", "presliding_comparison", "reference_design", "scorecard_rows",
           "produce_v1_law"]

#: the chapter's settings file (an input section of the configuration)
SECTION = "v1_design"
#: the two plants of the sweep: the book's, and the same without contact ageing (``strength_gain = 0``)
PLANTS = ("plant", "no_ageing")
#: the products of the two steps
LAW, SINUSOIDS, FITS, TOLERANCE_SCAN, PRESLIDING, REFERENCE_DESIGN, SCORECARD = (
    "v1_law.json", "v1_sinusoids.csv", "v1_fits.json", "v1_tolerance_scan.csv", "v1_presliding.json",
    "v1_reference_design.csv", "scorecard_v1.csv")


# ---------------------------------------------------------------------------------------------
# settings

def _positive_tuple(name: str, value, minimum: int = 1) -> tuple:
    arr = as_finite_array(name, value, ndim=1)
    if arr.size < minimum or np.any(arr <= 0):
        raise ValueError(f"{name} must hold at least {minimum} values, all > 0, got {value!r}")
    if np.unique(arr).size != arr.size:
        raise ValueError(f"{name} must not repeat values, got {value!r}")
    return tuple(float(a) for a in arr)


def _on_grid(grid, value) -> bool:
    return bool(np.any(np.isclose(grid, value, rtol=1e-12, atol=0)))


@dataclass(frozen=True)
class V1DesignParams(ParameterSet):
    """Settings of chapter 4 (SI units; ``data/v1_design.json``).

    frequencies, amplitudes : the sweep grid [Hz], [m]; every (A, f) pair is one run
    row_amplitude, row_frequency : the grid's frequency row (at this A) and
        amplitude row (at this f) of the paper's Figures 5 and 6; both must be on the grid
    panel_frequencies, panel_amplitudes : the Figure 5 panels (on the rows)
    samples_per_period, periods : prescribed sinusoids (the stretch before the
        first reversal is no branch of ``measure_v1``)
    tolerance : band of the ``v1`` definition around the sliding curve [N], the book's one value
    tolerance_scan : tolerances of the sensitivity table [N]
    sliding_speeds : number of speeds (per sign) of the steady sliding curve,
        log-spaced from ``sliding_speed_min`` to 1.2 x the largest sweep speed
    reference_seeds : seeds of the random reference for the design table and the closed-loop sweep
    v1_factors : closed-loop sweep, switching speed = factor * designed v1 of each seed (0 allowed)
    design_method : the ``design_v1`` method whose value is "the design" ("rms" or "reversal")
    smc_key : entry of the tuned SMC in ``controllers_tuned.json``
    """

    frequencies: tuple = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)
    amplitudes: tuple = (0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3)
    row_amplitude: float = 1e-3
    row_frequency: float = 2.0
    panel_frequencies: tuple = (5.0, 3.0, 1.0, 0.5)
    panel_amplitudes: tuple = (8e-3, 2e-3, 0.5e-3, 0.25e-3)
    samples_per_period: int = 5000
    periods: int = 5
    tolerance: float = 0.4
    tolerance_scan: tuple = (0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.7)
    sliding_speed_min: float = 1e-5
    sliding_speeds: int = 16
    reference_seeds: tuple = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
    v1_factors: tuple = (0.0, 0.25, 0.5, 0.71, 1.0, 1.19, 1.41, 1.68, 2.0, 2.83, 4.0)
    design_method: str = "rms"
    smc_key: str = "SMC"

    def __post_init__(self):
        object.__setattr__(self, "frequencies", _positive_tuple("frequencies", self.frequencies, 2))
        object.__setattr__(self, "amplitudes", _positive_tuple("amplitudes", self.amplitudes, 2))
        object.__setattr__(self, "row_amplitude", positive("row_amplitude", self.row_amplitude))
        object.__setattr__(self, "row_frequency", positive("row_frequency", self.row_frequency))
        if not _on_grid(self.amplitudes, self.row_amplitude):
            raise ValueError(f"row_amplitude {self.row_amplitude} must be one of the amplitudes")
        if not _on_grid(self.frequencies, self.row_frequency):
            raise ValueError(f"row_frequency {self.row_frequency} must be one of the frequencies")
        for name, grid in (("panel_frequencies", self.frequencies), ("panel_amplitudes", self.amplitudes)):
            values = _positive_tuple(name, getattr(self, name), 2)
            if not all(_on_grid(grid, v) for v in values):
                raise ValueError(f"{name} must be on the sweep grid, got {values}")
            object.__setattr__(self, name, values)
        object.__setattr__(self, "samples_per_period", positive_int("samples_per_period", self.samples_per_period))
        if self.samples_per_period < 100:
            raise ValueError(f"samples_per_period must be >= 100, got {self.samples_per_period}")
        object.__setattr__(self, "periods", positive_int("periods", self.periods))
        if self.periods < 2:
            raise ValueError(f"periods must be >= 2 (a branch lies between two reversals), got {self.periods}")
        object.__setattr__(self, "tolerance", positive("tolerance", self.tolerance))
        scan = _positive_tuple("tolerance_scan", self.tolerance_scan, 2)
        if not _on_grid(scan, self.tolerance):
            raise ValueError(f"tolerance_scan must contain the tolerance {self.tolerance}, got {scan}")
        object.__setattr__(self, "tolerance_scan", scan)
        object.__setattr__(self, "sliding_speed_min", positive("sliding_speed_min", self.sliding_speed_min))
        object.__setattr__(self, "sliding_speeds", positive_int("sliding_speeds", self.sliding_speeds))
        object.__setattr__(self, "reference_seeds", valid_seeds("reference_seeds", self.reference_seeds))
        if len(self.reference_seeds) < 2:
            raise ValueError(f"reference_seeds must hold at least 2 seeds for an interval, got {self.reference_seeds}")
        factors = as_finite_array("v1_factors", self.v1_factors, ndim=1)
        if factors.size < 3 or np.any(factors < 0) or np.any(np.diff(factors) <= 0) or not np.any(factors == 1.0):
            raise ValueError(f"v1_factors must be >= 0, increasing, at least 3, and contain 1.0, got {self.v1_factors}")
        object.__setattr__(self, "v1_factors", tuple(float(a) for a in factors))
        one_of("design_method", self.design_method, ub.DESIGN_METHODS)
        if not isinstance(self.smc_key, str) or not self.smc_key:
            raise ValueError(f"smc_key must be a non-empty string, got {self.smc_key!r}")


def settings(config) -> V1DesignParams:
    """The chapter's settings from the book's configuration (``data/v1_design.json``)."""
    return config.section(SECTION, V1DesignParams)


# ---------------------------------------------------------------------------------------------
# 1. the sinusoid sweep (data of the paper's Figures 5 and 6)

def sliding_curve(plant: AsperityParams, max_speed: float, design: V1DesignParams) -> fp.SteadySliding:
    """Steady sliding of ``plant`` at log-spaced speeds of both signs up to ``1.2*max_speed``."""
    mags = np.geomspace(design.sliding_speed_min, 1.2 * positive("max_speed", max_speed), design.sliding_speeds)
    return fp.steady_sliding(plant, speeds=np.concatenate([-mags[::-1], mags]))


def grid_max_speed(design: V1DesignParams) -> float:
    """The largest speed ``2 pi f A`` of the sweep grid [m/s] (the sliding curve reaches 1.2 x beyond it)."""
    return 2 * np.pi * max(design.frequencies) * max(design.amplitudes)


def drive_sinusoids(plant: AsperityParams, amplitude, frequency, design: V1DesignParams):
    """The plant along ``A_b sin(2 pi f_b t)`` for every run ``b`` in one batched call.

    Returns ``(velocity, friction, step)``: the backward-difference speed the
    model saw (B, n) [m/s], its force (B, n) [N], and each run's step (B,) [s].
    """
    amplitude = as_finite_array("amplitude", amplitude, ndim=1)
    frequency = as_finite_array("frequency", frequency, ndim=1)
    if amplitude.shape != frequency.shape or np.any(amplitude <= 0) or np.any(frequency <= 0):
        raise ValueError("amplitude and frequency must be positive and of one length")
    n_per = design.samples_per_period
    k = np.arange(design.periods * n_per + 1)
    x = amplitude[:, None] * np.sin(2 * np.pi * k[None, :] / n_per)
    step = 1.0 / (frequency * n_per)
    friction = AsperityModel(plant).drive(x, step)
    velocity = np.diff(x, axis=1, prepend=x[:, :1]) / step[:, None]
    return velocity, friction, step


@dataclass(frozen=True, eq=False)
class SinusoidSweep:
    """Friction along ``x = A sin(2 pi f t)`` for every (A, f) of the grid, and the measured ``v1``.

    Per run ``b`` (grid order: frequency-major): ``velocity``/``friction`` ``(B, n)``,
    ``v1`` (B,) the measured band [m/s], ``branches`` (B, n_branch) the per-branch values.
    ``sliding``: the steady sliding curve used as reference.
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    step: np.ndarray
    velocity: np.ndarray
    friction: np.ndarray
    v1: np.ndarray
    branches: np.ndarray
    tolerance: float
    sliding: fp.SteadySliding
    design: V1DesignParams
    plant: AsperityParams

    def run(self, amplitude: float, frequency: float) -> int:
        """Index of the run at (amplitude, frequency)."""
        return _run_index(self.amplitude, self.frequency, amplitude, frequency)

    def frequency_row(self) -> np.ndarray:
        """Run indices of the frequency row (amplitude = ``row_amplitude``), by increasing frequency."""
        return np.array([self.run(self.design.row_amplitude, f) for f in sorted(self.design.frequencies)])

    def amplitude_row(self) -> np.ndarray:
        """Run indices of the amplitude row (frequency = ``row_frequency``), by increasing amplitude."""
        return np.array([self.run(a, self.design.row_frequency) for a in sorted(self.design.amplitudes)])

    def measure(self, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
        """``v1`` and branch values at another tolerance, on the same loops."""
        return ub.measure_v1(self.velocity, self.friction, self.sliding.curve, tolerance, return_branches=True)


def _run_index(amplitudes, frequencies, amplitude: float, frequency: float) -> int:
    hit = np.flatnonzero(np.isclose(amplitudes, amplitude, rtol=1e-12, atol=0)
                         & np.isclose(frequencies, frequency, rtol=1e-12, atol=0))
    if hit.size != 1:
        raise ValueError(f"no run at amplitude {amplitude} m, frequency {frequency} Hz")
    return int(hit[0])


def sinusoid_sweep(plant: AsperityParams, design: V1DesignParams) -> SinusoidSweep:
    """Drive ``plant`` along every sinusoid of the grid in ONE batched call and measure ``v1``."""
    instance("plant", plant, AsperityParams)
    instance("design", design, V1DesignParams)
    f_grid, a_grid = np.meshgrid(np.array(design.frequencies), np.array(design.amplitudes), indexing="ij")
    frequency, amplitude = f_grid.ravel(), a_grid.ravel()
    velocity, friction, step = drive_sinusoids(plant, amplitude, frequency, design)
    sliding = sliding_curve(plant, grid_max_speed(design), design)
    v1, branches = ub.measure_v1(velocity, friction, sliding.curve, design.tolerance, return_branches=True)
    return SinusoidSweep(frequency=frequency, amplitude=amplitude, step=step, velocity=velocity,
                         friction=friction, v1=v1, branches=branches, tolerance=design.tolerance,
                         sliding=sliding, design=design, plant=plant)


def no_ageing(plant: AsperityParams) -> AsperityParams:
    """The plant without contact ageing (``strength_gain = 0``): rate independent, everything else the same."""
    return dataclasses.replace(plant, strength_gain=0.0)


def run_presliding_distance(amplitude, frequency, v1) -> np.ndarray:
    """Per run, the distance from the turning point at which ``A sin(2 pi f t)`` reaches the speed ``v1`` [m].

    The exact kinematics ``v = 2 pi f sqrt(d (2A - d))`` inverted:
    ``d = A - sqrt(A^2 - (v1/(2 pi f))^2)``.
    """
    ratio = np.asarray(v1) / (2 * np.pi * np.asarray(frequency))
    amplitude = np.asarray(amplitude)
    return amplitude - np.sqrt(np.maximum(amplitude ** 2 - ratio ** 2, 0.0))


def dwell_from_reversal(amplitude, frequency, distance) -> np.ndarray:
    """Time [s] the sinusoid takes from its turning point to ``distance``: ``arccos(1 - d/A)/(2 pi f)``."""
    return np.arccos(1.0 - np.asarray(distance) / np.asarray(amplitude)) / (2 * np.pi * np.asarray(frequency))


def sinusoid_table(sweep: SinusoidSweep, plant_name: str) -> pd.DataFrame:
    """One row per run (SI units): the measured band, its branches' spread, the presliding distance and dwell."""
    d = run_presliding_distance(sweep.amplitude, sweep.frequency, sweep.v1)
    with np.errstate(invalid="ignore"):
        spread = (np.nanmax(sweep.branches, axis=1) - np.nanmin(sweep.branches, axis=1)) / sweep.v1
    return pd.DataFrame({"plant": plant_name, "frequency_Hz": sweep.frequency, "amplitude_m": sweep.amplitude,
                         "v1_m_per_s": sweep.v1, "branches": np.sum(np.isfinite(sweep.branches), axis=1),
                         "branch_spread": spread, "presliding_distance_m": d,
                         "dwell_s": dwell_from_reversal(sweep.amplitude, sweep.frequency, d)})


# ---------------------------------------------------------------------------------------------
# 2. the laws (the paper's Figure 6)

@dataclass(frozen=True)
class LawFits:
    """Fits of the measured ``v1`` of one plant.

    ``frequency_fit``: ``v1 = a f`` on the frequency row; ``amplitude_fit``:
    ``v1 = c sqrt(A)`` on the amplitude row; ``law``: the joint kinematic law
    ``v1 = kappa f sqrt(A)`` on the whole grid; ``power``: the free power law
    ``kappa f^p A^q`` on the whole grid.
    """

    frequency_fit: ub.V1LineFit
    amplitude_fit: ub.V1LineFit
    law: ub.V1Law
    power: ub.V1Law

    def to_dict(self) -> dict:
        return {name: getattr(self, name).to_dict() for name in ("frequency_fit", "amplitude_fit", "law", "power")}

    @classmethod
    def from_dict(cls, d: dict, source: str = "") -> "LawFits":
        return cls(frequency_fit=ub.V1LineFit.from_dict(d["frequency_fit"], source=f"{source}.frequency_fit"),
                   amplitude_fit=ub.V1LineFit.from_dict(d["amplitude_fit"], source=f"{source}.amplitude_fit"),
                   law=ub.V1Law.from_dict(d["law"], source=f"{source}.law"),
                   power=ub.V1Law.from_dict(d["power"], source=f"{source}.power"))


def fit_laws(sweep: SinusoidSweep) -> LawFits:
    """Fit the paper's two line laws on the rows and the joint (fixed and free) laws on the grid."""
    fr, ar = sweep.frequency_row(), sweep.amplitude_row()
    return LawFits(frequency_fit=ub.fit_v1_frequency(sweep.frequency[fr], sweep.v1[fr]),
                   amplitude_fit=ub.fit_v1_amplitude(sweep.amplitude[ar], sweep.v1[ar]),
                   law=ub.fit_v1_law(sweep.amplitude, sweep.frequency, sweep.v1),
                   power=ub.fit_v1_law(sweep.amplitude, sweep.frequency, sweep.v1, form="power"))


def tolerance_scan(sweep: SinusoidSweep) -> pd.DataFrame:
    """How the definition's tolerance changes ``v1`` and the law (same loops, no new simulation).

    Per tolerance [N]: ``kappa`` [m^0.5] and R^2 of the kinematic law, the presliding
    distance it implies [m], the free exponents and their R^2, and the largest relative
    spread of the branch values within a run, ``(max - min)/median`` (large when
    sliding-regime departures such as the post-reversal overshoot count as presliding).
    """
    rows = []
    for tol in sweep.design.tolerance_scan:
        v1, branches = sweep.measure(tol)
        law = ub.fit_v1_law(sweep.amplitude, sweep.frequency, v1)
        power = ub.fit_v1_law(sweep.amplitude, sweep.frequency, v1, form="power")
        spread = (np.nanmax(branches, axis=1) - np.nanmin(branches, axis=1)) / v1
        rows.append({"tolerance_N": tol, "kappa_m05": law.kappa, "r_squared_kinematic": law.r_squared,
                     "presliding_distance_m": law.presliding_distance, "frequency_exponent": power.frequency_exponent,
                     "amplitude_exponent": power.amplitude_exponent, "r_squared_power": power.r_squared,
                     "max_branch_spread": float(np.max(spread))})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------------
# 3. the law's coefficient against the plant's virgin curve

def full_yield_distance(plant: AsperityParams) -> float:
    """The displacement from rest at which every junction of the virgin surface has yielded [m].

    The virgin curve is ``sum_i k_i min(x, lim_i)`` with ``lim_i`` the junctions' elastic limits aged to
    ``initial_age`` (:meth:`~frictionlib.friction.asperity.AsperityModel.virgin_curve`); it reaches the
    static capacity at ``x = max_i lim_i``. (Not the book's presliding range, which chapter 2 measures
    after a reversal in sliding: :meth:`frictionlib.book.results.ResultStore.presliding_range`.)
    """
    instance("plant", plant, AsperityParams)
    model = AsperityModel(plant)
    virgin = model.state_dict(model.initial_state(1))
    limit = virgin["yield_deflection"][0] * float(plant.aging_factor(plant.initial_age))
    return float(np.max(np.where(virgin["stiffness"][0] > 0, limit, 0.0)))


def presliding_comparison(plant: AsperityParams, law: ub.V1Law, tolerance: float,
                          resolution: float = 1e-8) -> dict:
    """The fitted law's presliding distance against the plant's virgin curve ``V(x)`` [m, N].

    ``law_distance``: ``kappa^2/(8 pi^2)``. ``virgin_distance``: the ``x`` where
    ``V = V_max - tolerance/2`` (``V_max`` = ``static_force``, the virgin capacity);
    ``masing_distance``: twice that, the distance a reversal from ``-V_max`` needs to come
    within ``tolerance`` of ``+V_max`` by Masing's rule (a reversal branch is the virgin curve
    stretched by two); ``full_yield``: :func:`full_yield_distance`, where every junction has yielded.
    """
    model = AsperityModel(plant)
    cap = float(model.virgin_static_force()[0])
    tolerance = positive("tolerance", tolerance)
    if tolerance / 2 >= cap:
        raise ValueError(f"tolerance {tolerance} N is not below twice the virgin capacity {cap} N")
    full = full_yield_distance(plant)
    x = np.arange(0.0, full + positive("resolution", resolution), resolution)
    virgin = model.virgin_curve(x)[0]
    x_tol = float(x[np.argmax(virgin >= cap - tolerance / 2)])
    return {"tolerance_N": tolerance, "static_force_N": cap, "law_distance_m": law.presliding_distance,
            "virgin_distance_m": x_tol, "masing_distance_m": 2 * x_tol, "full_yield_m": full}


# ---------------------------------------------------------------------------------------------
# 4. design for the paper's random reference

def reference_design(law: ub.V1Law, reference: FilteredRandomParams, seeds, period: float) -> pd.DataFrame:
    """Designed ``v1`` for every seed of the random reference, with both methods of ``design_v1`` (SI units).

    One row per seed: the equivalent amplitude [m], each method's equivalent frequency [Hz]
    and designed ``v1`` [m/s], from the reference's exact velocity and acceleration.
    """
    ref = filtered_random(reference, seeds=seeds, period=period)
    out = {"seed": list(valid_seeds("seeds", seeds))}
    for method in ub.DESIGN_METHODS:
        amplitude, frequency = ub.equivalent_sinusoid(ref.position, ref.period, ref.velocity, ref.acceleration,
                                                      method=method)
        out["amplitude_m"] = amplitude
        out[f"frequency_{method}_Hz"] = frequency
        out[f"v1_{method}_m_per_s"] = law(amplitude, frequency)
    return pd.DataFrame(out)


def scorecard_rows(sinusoids: pd.DataFrame, fits: LawFits, design: V1DesignParams) -> list[tuple]:
    """The scorecard quantities of chapter 4 (``scorecard_v1.csv``).

    ``fig5.monotonic``: 1 if, across the panels of the paper's Figure 5 (``panel_frequencies``
    at ``row_amplitude``, ``panel_amplitudes`` at ``row_frequency``), ``v1`` grows with the
    frequency and with the amplitude; ``v1.frequency_exponent``, ``v1.amplitude_exponent``: the
    free power law's exponents with their 95 % intervals.
    """
    plant = sinusoids[sinusoids["plant"] == "plant"]

    def v1_at(a, f):
        return float(plant["v1_m_per_s"].iloc[_run_index(plant["amplitude_m"], plant["frequency_Hz"], a, f)])

    by_f = [v1_at(design.row_amplitude, f) for f in sorted(design.panel_frequencies)]
    by_a = [v1_at(a, design.row_frequency) for a in sorted(design.panel_amplitudes)]
    monotonic = bool(np.all(np.diff(by_f) > 0) and np.all(np.diff(by_a) > 0))
    p, q = fits.power.frequency_exponent, fits.power.amplitude_exponent
    return [("fig5.monotonic", float(monotonic)),
            ("v1.frequency_exponent", p, *fits.power.interval("frequency_exponent")),
            ("v1.amplitude_exponent", q, *fits.power.interval("amplitude_exponent"))]


@pipeline.step("v1_law", produces=[LAW, SINUSOIDS, FITS, TOLERANCE_SCAN, PRESLIDING, REFERENCE_DESIGN, SCORECARD])
def produce_v1_law(config) -> None:
    """The band v1 of prescribed sinusoids of the plant (and without ageing), its laws, and the design rule."""

    design = settings(config)
    tables, fits, presliding = [], {}, {}
    for name, plant in zip(PLANTS, (config.plant, no_ageing(config.plant))):
        sweep = sinusoid_sweep(plant, design)
        tables.append(sinusoid_table(sweep, name))
        fits[name] = fit_laws(sweep)
        presliding[name] = presliding_comparison(plant, fits[name].law, design.tolerance)
        if name == "plant":
            scan = tolerance_scan(sweep)
    sinusoids = pd.concat(tables, ignore_index=True)
    law = fits["plant"].law
    description = (
        "Uncertainty band design law v1 = kappa * f**frequency_exponent * A**amplitude_exponent (SI: m/s, Hz, m), "
        "the kinematic form (exponents 1 and 1/2) fitted by the pipeline step v1_law "
        "(frictionlib.book.ch04_v1_design.design, fit_laws -> frictionlib.uncertainty_band.fit_v1_law) to v1 measured "
        f"by measure_v1 (tolerance {design.tolerance:g} N about the steady sliding curve, median over branches, "
        f"accelerating part) on {law.n_points} prescribed sinusoids of the asperity plant (seed {config.plant.seed}), "
        "settings in data/v1_design.json. Use with frictionlib.uncertainty_band.design_v1.")
    config.results.write_params(LAW, law, description=description)
    config.results.write_csv(SINUSOIDS, sinusoids)
    config.results.write_json(FITS, {name: f.to_dict() for name, f in fits.items()})
    config.results.write_csv(TOLERANCE_SCAN, scan)
    config.results.write_json(PRESLIDING, presliding)
    config.results.write_csv(REFERENCE_DESIGN, reference_design(law, config.reference, design.reference_seeds,
                                                                config.setup.control_period))
    config.results.write_csv(SCORECARD, quantity_table(scorecard_rows(sinusoids, fits["plant"], design)))
