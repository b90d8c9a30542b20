"""Chapter 6: the boundary layer of the sliding-mode controller, chattering against precision (computation).

The paper replaces ``sign(s)`` by ``sat(s/Phi)`` in a layer of thickness
0.02 mm and reports less chattering but a larger tracking error (its
Figure 9). This module studies the trade-off over a range of widths; the
reading side (tables, numbers) is :mod:`frictionlib.book.ch06_boundary_layer.report`,
the drawing :mod:`frictionlib.book.ch06_boundary_layer.figures`.

Conventions
-----------
- ``Phi`` is the layer on the sliding variable ``s = edot + lambda*e`` [m/s],
  the :class:`~frictionlib.controllers.SlidingModeParams` field
  ``boundary_layer``. Once ``|s| <= Phi`` holds, the error obeys ``edot +
  lambda*e = s``, so ``|e| <= Phi/lambda`` after the transient; the paper's
  0.02 mm is read as ``Phi/lambda``, i.e. ``Phi = lambda * 0.02 mm``
  (:func:`paper_boundary_layer`, the bound from the setup input ``tracking.json`` ``tuning.layer_error_bound``).
- The switched estimate and gain are the SMC's own
  (:meth:`SlidingModeParams.estimate_and_band`): ``K_sl = f_p + m*eta`` in
  sliding (``|w| >= v1``), ``K_pre = f_s + m*eta`` in presliding.
- Sampling (period ``T``, zero-order hold, plant ``m*xddot = u + d``): over one
  period the law changes ``s`` by
  ``s[k+1] - s[k] = -(1 + lambda*T/2)*(T/m)*K*switch(s[k]) + (1 + lambda*T/2)*(T/m)*d
  - (lambda*T)^2/2 * edot[k]``. The *sampling step* is ``delta = (1 + lambda*T/2)*K*T/m``
  (:func:`sampling_step`): the switching law cannot hold ``s`` closer to 0
  than about ``delta``, and inside a layer the loop on ``s`` is linear with
  the per-period factor ``1 - delta/Phi``: unstable for ``Phi < delta/2``,
  oscillating but settling for ``delta/2 < Phi < delta``, monotone for
  ``Phi >= delta``. The recommended layer is the larger step, ``delta_s``.

The pipeline step ``boundary_layer`` (bottom) runs the width sweep (both
measurement conditions), the comparison at the paper's width on more seeds,
and the error-bound check on a frictionless plant; the chapter reads them and
runs only the one-seed traces of its Figure 9 (:func:`figure9`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from frictionlib import metrics
from frictionlib.book import pipeline
from frictionlib.controllers import SlidingMode, SlidingModeParams
from frictionlib.disturbances import Measurement, NoiseParams, gaussian_input_disturbance
from frictionlib.estimators import KalmanVelocity
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.params import ParameterSet
from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol
from frictionlib.plant import Plant
from frictionlib.references import FilteredRandomParams, Reference, filtered_random
from frictionlib.simulate import SimulationResult, simulate
from frictionlib.stats import interval, paired_ratio
from frictionlib.validation import instance, nonnegative, positive, positive_int, seed, seeds
from frictionlib.book.scorecard import quantity_table

__all__ = ["SECTION", "SWEEP", "COMPARISON", "BOUND", "SCORECARD", "CONDITIONS", "CONDITION_LABELS", "LAWS",
           "RECORD", "BoundaryLayerSettings", "settings", "switching_smc", "paper_thickness",
           "paper_boundary_layer", "switching_gains", "sampling_step", "recommended_boundary_layer",
           "sweep_widths", "after", "regime_velocity", "run_metrics", "width_sweep",
           "paper_width_comparison", "bounded_disturbance", "error_bound_check", "scorecard_rows",
           "produce_boundary_layer", "Figure9Result", "figure9"]

#: the chapter's settings file (an input section of the configuration)
SECTION = "boundary_layer"
#: the products of the step
SWEEP, COMPARISON, BOUND, SCORECARD = ("boundary_layer_sweep.csv", "boundary_layer_comparison.csv",
                                       "boundary_layer_bound.csv", "scorecard_boundary_layer.csv")
#: measurement conditions of the sweep: true state, or noisy quantised position with Kalman velocity
CONDITIONS = ("true_state", "kalman")
CONDITION_LABELS = {"true_state": "true state", "kalman": "noisy position + Kalman velocity"}
#: the laws of the comparison at the paper's width
LAWS = ("switching", "paper", "recommended")
#: what a run records (the metrics need no more)
RECORD = ("control", "friction", "feedback_velocity", "reference_velocity", "sliding_variable")


# --------------------------------------------------------------------------------------------
# settings and the SMC
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class BoundaryLayerSettings(ParameterSet):
    """Settings of the chapter (``data/boundary_layer.json``; its description says what each is)."""

    reference_seeds: tuple
    comparison_seeds: tuple
    duration: float = 10.0
    transient: float = 1.0
    chatter_frequency: float = metrics.CHATTER_FREQUENCY
    width_min: float = 1e-4
    width_max: float = 1e-1
    points_per_decade: int = 4
    chatter_tolerance_factor: float = 2.0
    kalman_unmodelled_force_state: bool = True
    figure_seed: int = 1
    bound_check_duration: float = 4.0
    bound_check_disturbance_bandwidth: float = 20.0
    bound_check_disturbance_seed: int = 6601
    bound_check_disturbance_fractions: tuple = field(default=(0.8, 1.5))

    def __post_init__(self):
        for name in ("reference_seeds", "comparison_seeds"):
            values = seeds(name, self.reference_seeds if name == "reference_seeds" else self.comparison_seeds)
            if len(values) < 2:
                raise ValueError(f"{name} must hold at least 2 seeds for an interval, got {values}")
            object.__setattr__(self, name, values)
        for name in ("duration", "chatter_frequency", "width_min", "width_max", "chatter_tolerance_factor",
                     "bound_check_duration", "bound_check_disturbance_bandwidth"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        object.__setattr__(self, "transient", nonnegative("transient", self.transient))
        if self.transient >= self.duration or self.transient >= self.bound_check_duration:
            raise ValueError(f"transient ({self.transient}) must be shorter than duration and bound_check_duration")
        if self.width_max <= self.width_min:
            raise ValueError(f"width_max ({self.width_max}) must exceed width_min ({self.width_min})")
        object.__setattr__(self, "points_per_decade", positive_int("points_per_decade", self.points_per_decade))
        if self.chatter_tolerance_factor < 1:
            raise ValueError(f"chatter_tolerance_factor must be >= 1, got {self.chatter_tolerance_factor}")
        object.__setattr__(self, "figure_seed", seed("figure_seed", self.figure_seed))
        if self.figure_seed not in self.reference_seeds:
            raise ValueError(f"figure_seed ({self.figure_seed}) must be one of reference_seeds {self.reference_seeds}")
        object.__setattr__(self, "bound_check_disturbance_seed",
                           seed("bound_check_disturbance_seed", self.bound_check_disturbance_seed))
        fractions = tuple(positive("bound_check_disturbance_fractions", f)
                          for f in np.atleast_1d(self.bound_check_disturbance_fractions))
        object.__setattr__(self, "bound_check_disturbance_fractions", fractions)
        if not isinstance(self.kalman_unmodelled_force_state, (bool, np.bool_)):
            raise TypeError(f"kalman_unmodelled_force_state must be true or false, "
                            f"got {self.kalman_unmodelled_force_state!r}")


def settings(config) -> BoundaryLayerSettings:
    """The chapter's settings from the book's configuration (``data/boundary_layer.json``)."""
    return config.section(SECTION, BoundaryLayerSettings)


def switching_smc(config) -> SlidingModeParams:
    """The tuned SMC of chapter 3 (``controllers_tuned.json`` entry ``"SMC"``) with ``sign(s)``: the
    chapter supplies the layer."""
    params = config.results.tuned("SMC")
    instance("the tuned 'SMC'", params, SlidingModeParams)
    return dataclasses.replace(params, boundary_layer=None)


def paper_thickness(config) -> float:
    """The paper's layer as the book reads it, a bound on the error [m]: the one setup input
    ``tracking.json`` ``tuning.layer_error_bound`` (the paper's numbers are never an input)."""
    return TuningProtocol.from_config(config).layer_error_bound


def _scalar(name: str, value) -> float:
    if np.ndim(value) != 0:
        raise ValueError(f"the chapter's SMC needs a scalar {name}, got an array")
    return float(value)


def paper_boundary_layer(params: SlidingModeParams, thickness: float) -> float:
    """The paper's layer (``thickness`` in the error [m]) as ``Phi`` on ``s``: ``lambda * thickness`` [m/s]."""
    return _scalar("bandwidth", params.bandwidth) * positive("thickness", thickness)


def switching_gains(params: SlidingModeParams) -> dict:
    """``K`` in sliding and in presliding [N], from the SMC's own switched band (one gain if ``v1 = 0``)."""
    v1 = _scalar("presliding_velocity", params.presliding_velocity)
    _, sliding = params.estimate_and_band(v1)
    _, presliding = params.estimate_and_band(0.0)
    return {"sliding": float(sliding), "presliding": float(presliding)}


def sampling_step(params: SlidingModeParams, period: float) -> dict:
    """``delta = (1 + lambda*T/2)*K*T/m`` per regime [m/s]: the change of ``s`` over one period of full switching.

    See the module docstring: the sampled switching law keeps ``|s|`` of the
    order of ``delta``; a layer is stable for ``Phi > delta/2`` and free of
    oscillation for ``Phi >= delta``.
    """
    T = positive("period", period)
    factor = (1.0 + 0.5 * _scalar("bandwidth", params.bandwidth) * T) * T / _scalar("mass", params.mass)
    return {regime: factor * gain for regime, gain in switching_gains(params).items()}


def recommended_boundary_layer(params: SlidingModeParams, period: float) -> float:
    """The width the discrete-time analysis recommends: the larger sampling step ``delta_s`` [m/s].

    The smallest layer inside which the sampled loop on ``s`` does not
    oscillate in either regime (per-period factor ``1 - delta/Phi >= 0`` for
    both gains). Narrower layers oscillate or chatter; wider ones cost
    precision in proportion to their width.
    """
    return max(sampling_step(params, period).values())


def sweep_widths(settings: BoundaryLayerSettings, params: SlidingModeParams, period: float,
                 paper_width: float) -> np.ndarray:
    """The log grid ``width_min .. width_max`` (``points_per_decade``) plus the paper's width and the
    recommended width of :func:`recommended_boundary_layer`, sorted [m/s]."""
    decades = np.log10(settings.width_max / settings.width_min)
    n = int(round(decades * settings.points_per_decade)) + 1
    grid = np.logspace(np.log10(settings.width_min), np.log10(settings.width_max), n)
    for extra in (positive("paper_width", paper_width), recommended_boundary_layer(params, period)):
        if np.min(np.abs(grid / extra - 1.0)) > 1e-9:
            grid = np.sort(np.append(grid, extra))
    return grid


# --------------------------------------------------------------------------------------------
# the metrics of a run
# --------------------------------------------------------------------------------------------

def after(array: np.ndarray, period: float, transient: float) -> np.ndarray:
    """The samples of ``array`` (last axis) from ``t = transient`` on."""
    start = int(np.ceil(transient / period - 1e-9))
    return array[..., start:]


def regime_velocity(result: SimulationResult, params: SlidingModeParams) -> np.ndarray:
    """The velocity the SMC decides its regime on (the measured one, or the reference's)."""
    return result.feedback_velocity if params.regime_velocity == "measured" else result.reference_velocity


def run_metrics(result: SimulationResult, params: SlidingModeParams, widths: np.ndarray, transient: float,
                chatter_frequency: float) -> pd.DataFrame:
    """Error, effort, chattering and error-bound measures of every run (``widths`` (B,), NaN: switching law)."""
    T = result.period
    table = metrics.summary(result, transient, chatter_frequency)
    lam = _scalar("bandwidth", params.bandwidth)
    e = np.abs(after(result.error, T, transient))
    s = np.abs(after(result.sliding_variable, T, transient))
    w = after(regime_velocity(result, params), T, transient)
    estimate, gain = params.estimate_and_band(w)
    sliding = np.abs(w) >= _scalar("presliding_velocity", params.presliding_velocity)
    mismatch = np.abs(after(result.friction, T, transient) - estimate)
    bound = widths[:, None] / lam
    has_layer = np.isfinite(widths)          # NaN width: the switching law, which has no bound
    with np.errstate(invalid="ignore", divide="ignore"):
        table["max_error_over_bound"] = np.max(e / bound, axis=1)
        table["fraction_error_outside_bound"] = np.where(has_layer, np.mean(e > bound, axis=1), np.nan)
        table["fraction_s_outside_layer"] = np.where(has_layer, np.mean(s > widths[:, None], axis=1), np.nan)
    table["fraction_band_violated"] = np.mean(mismatch > gain, axis=1)
    duration = (w.shape[1] - 1) * T
    table["regime_switch_rate_per_s"] = np.sum(np.diff(sliding.astype(int), axis=1) != 0, axis=1) / duration
    # the part of the control's total variation that the switched estimate f_hat alone contributes
    table["estimate_tv_N_per_s"] = np.sum(np.abs(np.diff(estimate, axis=1)), axis=1) / duration
    return table


def _simulate_runs(plant, params, reference, widths, settings, substeps, **options) -> pd.DataFrame:
    law = params if np.all(np.isnan(widths)) else dataclasses.replace(params, boundary_layer=widths)
    result = simulate(plant, SlidingMode(law), reference, substeps=substeps, record=RECORD, **options)
    table = run_metrics(result, params, widths, settings.transient, settings.chatter_frequency)
    table.insert(0, "boundary_layer_m_per_s", widths)
    return table


# --------------------------------------------------------------------------------------------
# the width sweep, the comparison at the paper's width, the error bound
# --------------------------------------------------------------------------------------------

def width_sweep(plant: Plant, params: SlidingModeParams, settings: BoundaryLayerSettings,
                reference: FilteredRandomParams, noise: NoiseParams, period: float, substeps: int,
                paper_width: float) -> pd.DataFrame:
    """The layer swept over :func:`sweep_widths` for every reference seed, per measurement condition.

    For each condition (true state; noisy quantised position with the Kalman velocity)
    ONE batched :func:`~frictionlib.simulate.simulate` call runs every (seed, width) pair
    (run ``b`` = seed ``b // W``, width ``b % W``), and one more runs the switching law on
    the same seeds. In the noisy condition every run of a seed uses that seed's measurement
    seed (``data/noise.json``, by seed index), so all widths see the same noise. Returns
    one row per run, SI units in the column names.
    """
    instance("params", params, SlidingModeParams)
    if params.boundary_layer is not None:
        raise ValueError("params must be the switching law (boundary_layer None); the sweep supplies the layer")
    widths = sweep_widths(settings, params, period, paper_width)
    names = list(settings.reference_seeds)
    n_seeds, n_widths = len(names), widths.size
    if len(noise.measurement_seeds) < n_seeds:
        raise ValueError(f"noise.json holds {len(noise.measurement_seeds)} measurement seeds, "
                         f"the sweep needs {n_seeds}")
    ref = filtered_random(reference, seeds=names, duration=settings.duration, period=period)
    seed_of_run = np.repeat(np.arange(n_seeds), n_widths)
    frames = []
    for condition in CONDITIONS:
        for controller, batch, index, phi in (
                ("switching", ref, np.arange(n_seeds), np.full(n_seeds, np.nan)),
                ("layer", ref.take(seed_of_run), seed_of_run, np.tile(widths, n_seeds))):
            options = {}
            if condition == "kalman":
                options["measurement"] = Measurement(noise.position_noise_std, noise.encoder_resolution,
                                                     seed=[int(noise.measurement_seeds[i]) for i in index])
                options["estimator"] = KalmanVelocity.from_noise(
                    noise, params.mass, unmodelled_force_state=settings.kalman_unmodelled_force_state)
            table = _simulate_runs(plant, params, batch, phi, settings, substeps, **options)
            table.insert(0, "seed", [names[i] for i in index])
            table.insert(0, "controller", controller)
            table.insert(0, "condition", condition)
            frames.append(table)
    runs = pd.concat(frames, ignore_index=True)
    runs.insert(4, "error_layer_m", runs["boundary_layer_m_per_s"] / _scalar("bandwidth", params.bandwidth))
    return runs


def paper_width_comparison(plant: Plant, params: SlidingModeParams, settings: BoundaryLayerSettings,
                           reference: FilteredRandomParams, period: float, substeps: int,
                           paper_width: float) -> pd.DataFrame:
    """The switching law, the paper's layer and the recommended layer on the ``comparison_seeds`` (true state).

    Two batched calls (the switching law; both layers together); one row per (law, seed), the laws in
    the order of :data:`LAWS`, the seeds in their order.
    """
    names = list(settings.comparison_seeds)
    n = len(names)
    ref = filtered_random(reference, seeds=names, duration=settings.duration, period=period)
    layers = np.repeat([positive("paper_width", paper_width), recommended_boundary_layer(params, period)], n)
    table = pd.concat([_simulate_runs(plant, params, ref, np.full(n, np.nan), settings, substeps),
                       _simulate_runs(plant, params, ref.take(np.tile(np.arange(n), 2)), layers, settings,
                                      substeps)], ignore_index=True)
    table.insert(0, "seed", names * len(LAWS))
    table.insert(0, "law", np.repeat(LAWS, n))
    return table


def bounded_disturbance(max_force: np.ndarray, n: int, period: float, bandwidth: float, seed: int) -> np.ndarray:
    """A band-limited force whose maximum magnitude is exactly ``max_force`` (one row per value) [N].

    One realisation of white noise through a Butterworth low-pass
    (:func:`~frictionlib.disturbances.gaussian_input_disturbance`), divided by
    its own maximum magnitude and multiplied by ``max_force``.
    """
    shape = gaussian_input_disturbance(1.0, n, period, [seed], bandwidth=bandwidth)[0]
    shape = shape / np.max(np.abs(shape))
    return np.asarray(max_force, dtype=float)[:, None] * shape[None, :]


def error_bound_check(params: SlidingModeParams, widths: np.ndarray, settings: BoundaryLayerSettings,
                      reference: FilteredRandomParams, period: float, substeps: int) -> pd.DataFrame:
    """``max |e| / (Phi/lambda)`` after the transient, per disturbance fraction and width, on a frictionless plant.

    ``CoulombViscous`` with ``Fc = 0`` and no viscous term, a controller with no
    friction estimate (``F_s = 0``, ``v1 = 0``: one gain ``K = f_p + m*eta``), driven by
    :func:`bounded_disturbance` with maximum ``fraction * K`` for each of
    ``bound_check_disturbance_fractions``; all (fraction, width) pairs in one batched call
    on the figure seed's reference. Continuous-time theory: with ``|d| <= D < K`` the layer
    keeps ``|s| <= Phi*D/K`` and so ``|e| <= Phi*D/(K*lambda)``; sampled, the same holds (up to
    terms of order ``(lambda*T)^2``) as long as the loop inside the layer does not oscillate,
    ``Phi >= delta_p``, and fails below ``delta_p/2``.
    """
    lam = _scalar("bandwidth", params.bandwidth)
    fractions = np.asarray(settings.bound_check_disturbance_fractions)
    ref = filtered_random(reference, seeds=[settings.figure_seed], duration=settings.bound_check_duration,
                          period=period)
    law = dataclasses.replace(params, static_friction=0.0, presliding_velocity=0.0, boundary_layer=None)
    K = switching_gains(law)["sliding"]
    phi = np.tile(widths, fractions.size)
    disturbance = bounded_disturbance(np.repeat(fractions * K, widths.size), ref.n_samples, ref.period,
                                      settings.bound_check_disturbance_bandwidth,
                                      settings.bound_check_disturbance_seed)
    frictionless = Plant(_scalar("mass", params.mass), CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0)))
    result = simulate(frictionless, SlidingMode(dataclasses.replace(law, boundary_layer=phi)), ref,
                      substeps=substeps, input_disturbance=disturbance, record=())
    e = np.abs(after(result.error, ref.period, settings.transient))
    return pd.DataFrame({"disturbance_fraction": np.repeat(fractions, widths.size),
                         "boundary_layer_m_per_s": phi, "max_error_over_bound": e.max(axis=1) * lam / phi})


def scorecard_rows(comparison: pd.DataFrame) -> list[tuple]:
    """The scorecard quantities at the paper's width (SI; means and paired ratios over the seeds, 95 % intervals)."""
    by = {law: comparison[comparison["law"] == law].sort_values("seed") for law in ("switching", "paper")}
    if list(by["switching"]["seed"]) != list(by["paper"]["seed"]):
        raise ValueError("the comparison must run both laws on the same seeds")
    sw, lay = by["switching"], by["paper"]
    return [("bl.rms", *interval(lay["rms_error_m"].to_numpy())),
            ("bl.max", *interval(lay["max_error_m"].to_numpy())),
            ("bl.ratio_rms", *paired_ratio(lay["rms_error_m"].to_numpy(), sw["rms_error_m"].to_numpy())),
            ("bl.ratio_max", *paired_ratio(lay["max_error_m"].to_numpy(), sw["max_error_m"].to_numpy())),
            ("bl.chattering_ratio", *paired_ratio(lay["control_tv_N_per_s"].to_numpy(),
                                                  sw["control_tv_N_per_s"].to_numpy()))]




@pipeline.step("boundary_layer", produces=[
    SWEEP, COMPARISON,
    BOUND,
    SCORECARD], needs=["tuning"])
def produce_boundary_layer(config) -> None:
    """The width sweep (true state, noisy + Kalman), the comparison at the paper's width, the error bound."""

    s = settings(config)
    params, plant = switching_smc(config), config.book_plant()
    period, substeps = config.setup.control_period, config.setup.substeps
    paper_width = paper_boundary_layer(params, paper_thickness(config))
    sweep = width_sweep(plant, params, s, config.reference, config.noise, period, substeps, paper_width)
    comparison = paper_width_comparison(plant, params, s, config.reference, period, substeps, paper_width)
    widths = sweep_widths(s, params, period, paper_width)
    config.results.write_csv(SWEEP, sweep)
    config.results.write_csv(COMPARISON, comparison)
    config.results.write_csv(BOUND, error_bound_check(params, widths, s, config.reference, period, substeps))
    config.results.write_csv(SCORECARD, quantity_table(scorecard_rows(comparison)))


# --------------------------------------------------------------------------------------------
# the paper's Figure 9: the chapter's live runs
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Figure9Result:
    """Switching and boundary-layer runs on one reference (the paper's Figure 9)."""

    params: SlidingModeParams
    boundary_layer: float
    switching: SimulationResult
    layer: SimulationResult
    transient: float


def figure9(config) -> Figure9Result:
    """The switching SMC and the SMC with the paper's layer (``Phi = lambda*0.02 mm``) on the figure seed."""
    s = settings(config)
    params, plant = switching_smc(config), config.book_plant()
    phi = paper_boundary_layer(params, paper_thickness(config))
    ref: Reference = filtered_random(config.reference, seeds=[s.figure_seed], duration=s.duration,
                                     period=config.setup.control_period)
    runs = [simulate(plant, SlidingMode(p), ref, substeps=config.setup.substeps)
            for p in (params, dataclasses.replace(params, boundary_layer=phi))]
    return Figure9Result(params, phi, runs[0], runs[1], s.transient)
