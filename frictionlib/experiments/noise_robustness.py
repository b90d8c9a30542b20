"""Chapter 5: robustness to an input disturbance and to measurement noise (issue 6).

The loop is the book's shared setup (:mod:`frictionlib.experiments.tracking`):
the 1 kg mass on the asperity plant, a digital controller at ``T = 1 ms``
with a zero-order hold, the filtered random reference of
``data/reference_random.json`` (its first seed, the paper's single
reference), errors after the reference's ``transient``. The two schemes of
the paper's Table 3 are the P+feedforward (the inverse model with the GMS
identified from the plant) and the switching SMC; their parameters come
from :func:`controller_parameters` (the tuned sets of chapter 3 when they
exist).

The disturbance (:func:`chosen_disturbance_std`)
-----------------------------------------------
The paper adds a Gaussian force to the control input of "approximately 5%
of the average reference signal". The reference is a position, the
disturbance a force, so the phrase needs a reading. Ours: the standard
deviation of the disturbance is ``disturbance_fraction`` (5 %) of the mean
absolute *nominal control force*, the force the reference demands of the
inverse model, ``u_ff = m*xddot_d + f_GMS(x_d)`` (the P+FF's feedforward),
averaged over the whole record; in N. White at the control rate (one
independent sample per period, held like the control) unless a bandwidth is
given (:func:`frictionlib.disturbances.gaussian_input_disturbance`). The
sweeps multiply that level by ``level`` (0 to 64) and low-pass filter it, so
no conclusion rests on the reading.

Monte Carlo
-----------
Run ``b`` of a cell uses disturbance seed ``b`` and measurement seed ``b``
of ``data/noise.json`` (the first ``n_seeds`` of each list), so all cells
share their random numbers (common random numbers: a level sweep scales one
realisation, and the estimators see the same noise). The noise-free runs
have no random input and are run once (their value is exact). Every
disturbed cell is the mean over the seeds with a Student-t 95 % confidence
interval (:func:`mean_confidence_interval`); the ratio noisy/noise-free is
per run, its interval that of the mean ratio. Each table is one batched
simulation (the estimator table one per sensor, since a batch shares its
measurement): the schemes and estimators of a table run side by side in one
call through :class:`StackedController` / :class:`StackedEstimator`, each
behind a :class:`~frictionlib.experiments.tracking.DivergenceGuard` (a run
whose error exceeds ``divergence_limit`` is stopped and counted as
diverged; its error is +inf).

Functions, one per table or figure (plot helpers end with
:func:`frictionlib.plotting.show` and return None):

- :func:`table3` -> the paper's Table 3 and Figure 8 (:func:`plot_figure8`);
- :func:`disturbance_sweep` -> error vs level and bandwidth
  (:func:`plot_disturbance_sweep`), and where the paper's claim holds
  (:meth:`DisturbanceSweep.claim_table`);
- :func:`gain_margin_sweep` -> the SMC's switching gain ``K`` against the
  disturbance size (:func:`plot_gain_margin`);
- :func:`estimator_comparison` -> velocity sources under measurement noise
  and quantisation (:func:`plot_velocity_estimates`).
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import pandas as pd
import scipy.stats

from .. import plotting
from ..controllers import (CONTROLLERS_FILE, Controller, PFeedforward, SlidingMode,
                           SlidingModeParams, load_parameters)
from ..disturbances import NoiseParams, disturbance_std_from_nominal_force, gaussian_input_disturbance
from ..controllers.stacked import StackedController, run_bounds as _bounds  # noqa: F401 (moved to the core)
from ..estimators import BackwardDifference, KalmanVelocity, StackedEstimator, StateEstimator  # noqa: F401
from ..metrics import _window, rms_error
from ..params import RESULTS_DIR, ParameterSet, data_path
from ..references import CONTROL_PERIOD, Reference, filtered_random
from ..simulate import Measurement, SimulationResult, simulate
from ..validation import as_finite_array, positive, positive_int
from . import tracking

NOISE_FILE = "noise.json"
PAPER_FILE = "paper_results.json"
#: the paper's Table 3 (disturbed) and Table 2 (noise-free) in PAPER_FILE
PAPER_KEY = "table3"
PAPER_NOISE_FREE_KEY = "table2"
#: the schemes of Table 3: parameter key -> label (the paper's row names)
SCHEMES = {"P_feedforward": "P+FF", "SMC": "SMC"}
MM = 1e3    # m -> mm (table columns)
UM = 1e6    # m -> um (axis labels)
WHITE = np.inf  # bandwidth label of a disturbance white at the control rate
#: a "barely changed" error: the ratio noisy/noise-free within this of 1
BARELY_CHANGED = 0.10


# ---------------------------------------------------------------------------------------------
# parameters

def controller_file() -> str:
    """The controller parameter file in use: ``controllers_tuned.json`` if it exists, else ``controllers.json``."""
    return tracking.TUNED_FILE if data_path(tracking.TUNED_FILE).exists() else CONTROLLERS_FILE


def controller_parameters(key: str):
    """The parameter set ``key`` from :func:`controller_file` (the one loader of this chapter)."""
    return load_parameters(key, name=controller_file())


def noise_parameters() -> NoiseParams:
    """Measurement imperfections, disturbance defaults and seeds (``data/noise.json``)."""
    return NoiseParams.load(NOISE_FILE)


def _levels(name: str, values, allow_zero: bool = True) -> tuple:
    arr = np.atleast_1d(as_finite_array(name, values))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty list, got {values!r}")
    if np.any(arr < 0) or (not allow_zero and np.any(arr == 0)):
        raise ValueError(f"{name} must hold values {'>=' if allow_zero else '>'} 0, got {values!r}")
    if len(set(arr.tolist())) != arr.size:
        raise ValueError(f"{name} must not repeat values, got {values!r}")
    return tuple(float(x) for x in arr)


@dataclass(frozen=True)
class NoiseExperimentSettings(ParameterSet):
    """How the chapter's experiments are run (defaults = the chapter).

    n_seeds : Monte Carlo runs per disturbed cell (the first ``n_seeds`` disturbance and
        measurement seeds of ``data/noise.json``)
    table_duration : record of Table 3 and Figure 8 [s]; None = the reference file's
        duration (10 s, the record of the paper's Table 2)
    sweep_duration : record of the sweeps [s] (shorter, to keep the chapter fast)
    estimator_duration : record of the estimator comparison [s]
    levels : disturbance levels of the white sweep, multiples of the chosen level;
        None = ``disturbance_level_multipliers`` of ``data/noise.json``
    bandwidths : low-pass cutoffs of the bandwidth sweep [Hz]; None = ``disturbance_bandwidth_sweep``
    bandwidth_levels : levels at which the bandwidths are swept
    gain_scales : factors on the SMC's switching gain ``K(v) = Delta_f(v) + m*eta`` (on
        ``f_s``, ``f_p`` and ``eta`` together)
    gain_margin_bandwidth : low-pass cutoff of the gain-margin sweep's disturbance [Hz]
    gain_margin_levels : levels of the gain-margin sweep (multiples of the chosen level)
    sensor_scales : sensors of the estimator comparison, multiples of the stored position
        noise and encoder resolution (0 = exact position); 1 must be among them
    example_run : the Monte Carlo run whose traces the figures show
    confidence : level of the confidence intervals
    divergence_limit : |x - x_d| [m] beyond which a run counts as diverged
    """

    n_seeds: int = 20
    table_duration: float | None = None
    sweep_duration: float = 3.0
    estimator_duration: float = 3.0
    levels: tuple | None = None
    bandwidths: tuple | None = None
    bandwidth_levels: tuple = (1.0, 4.0)
    gain_scales: tuple = (1.0, 2.0, 4.0)
    gain_margin_bandwidth: float = 20.0
    gain_margin_levels: tuple = (2.0, 4.0, 8.0, 16.0)
    sensor_scales: tuple = (0.0, 1.0, 10.0)
    example_run: int = 0
    confidence: float = 0.95
    divergence_limit: float = 10e-3

    def __post_init__(self):
        n = positive_int("n_seeds", self.n_seeds)
        if n < 2:
            raise ValueError(f"n_seeds must be >= 2 for a confidence interval, got {n}")
        if self.table_duration is not None:
            object.__setattr__(self, "table_duration", positive("table_duration", self.table_duration))
        object.__setattr__(self, "sweep_duration", positive("sweep_duration", self.sweep_duration))
        object.__setattr__(self, "estimator_duration", positive("estimator_duration", self.estimator_duration))
        if self.levels is not None:
            object.__setattr__(self, "levels", _levels("levels", self.levels))
        if self.bandwidths is not None:
            object.__setattr__(self, "bandwidths", _levels("bandwidths", self.bandwidths, allow_zero=False))
        object.__setattr__(self, "bandwidth_levels",
                           _levels("bandwidth_levels", self.bandwidth_levels, allow_zero=False))
        object.__setattr__(self, "gain_scales", _levels("gain_scales", self.gain_scales, allow_zero=False))
        object.__setattr__(self, "gain_margin_bandwidth",
                           positive("gain_margin_bandwidth", self.gain_margin_bandwidth))
        object.__setattr__(self, "gain_margin_levels",
                           _levels("gain_margin_levels", self.gain_margin_levels, allow_zero=False))
        object.__setattr__(self, "sensor_scales", _levels("sensor_scales", self.sensor_scales))
        if 1.0 not in self.sensor_scales:
            raise ValueError(f"sensor_scales must include 1 (the stored sensor), got {self.sensor_scales}")
        if not isinstance(self.example_run, (int, np.integer)) or not 0 <= self.example_run < n:
            raise ValueError(f"example_run must be an int in [0, n_seeds), got {self.example_run!r}")
        confidence = positive("confidence", self.confidence)
        if confidence >= 1:
            raise ValueError(f"confidence must be in (0, 1), got {confidence}")
        object.__setattr__(self, "divergence_limit", positive("divergence_limit", self.divergence_limit))


def seed_sets(settings: NoiseExperimentSettings, noise: NoiseParams | None = None) -> tuple[tuple, tuple]:
    """(disturbance seeds, measurement seeds): the first ``n_seeds`` of each list of ``data/noise.json``."""
    noise = noise or noise_parameters()
    n = settings.n_seeds
    if n > min(len(noise.disturbance_seeds), len(noise.measurement_seeds)):
        raise ValueError(f"n_seeds ({n}) exceeds the seeds stored in {NOISE_FILE} "
                         f"({len(noise.disturbance_seeds)} / {len(noise.measurement_seeds)})")
    return tuple(noise.disturbance_seeds[:n]), tuple(noise.measurement_seeds[:n])


def loop_reference(duration: float | None = None) -> Reference:
    """The paper's single reference (first seed of ``data/reference_random.json``), one run.

    With ``duration`` shorter than the stored record, the first ``duration``
    seconds of that same reference (not a shorter reference scaled to its own
    RMS), so a short run is the start of a full one.
    """
    params = tracking.reference_params()
    full = filtered_random(params, seeds=[params.seeds[0]])
    if duration is None:
        return full
    n = int(round(positive("duration", duration) / full.period)) + 1
    if n > full.n_samples:
        raise ValueError(f"duration must be at most the stored record ({params.duration} s), got {duration}")
    return Reference(full.t[:n], full.position[:, :n], full.velocity[:, :n], full.acceleration[:, :n])


def transient() -> float:
    """Start window left out of every error measure [s] (the reference file's ``transient``)."""
    return tracking.reference_params().transient


def nominal_control_force(ref: Reference | None = None) -> np.ndarray:
    """The force the reference demands, ``u_ff = m*xddot_d + f_GMS(x_d)`` (the P+FF's feedforward), (n,) [N]."""
    ref = ref or loop_reference()
    controller = PFeedforward(controller_parameters("P_feedforward"), tracking.identified_gms())
    controller.reset(1, ref.take(0))
    return controller.feedforward[0].copy()


def chosen_disturbance_std(noise: NoiseParams | None = None) -> float:
    """Our reading of "5 % of the average reference signal": ``fraction * mean |u_ff|`` over the record [N]."""
    noise = noise or noise_parameters()
    return float(disturbance_std_from_nominal_force(noise.disturbance_fraction, nominal_control_force())[0])


def disturbance_readings(noise: NoiseParams | None = None) -> pd.DataFrame:
    """Other readings of "5 % of the average reference signal" as a force std [N], and their multiple of ours.

    Each takes ``disturbance_fraction`` of a different "signal" over the
    paper's reference: ours (mean ``|u_ff|``), the RMS or peak of ``u_ff``,
    the inertial force alone, the SMC's friction estimate ``F_s``, and the
    position reference turned into a force through the P+FF's gain.
    """
    noise = noise or noise_parameters()
    ref = loop_reference()
    force = nominal_control_force(ref)
    pff, smc = controller_parameters("P_feedforward"), controller_parameters("SMC")
    fraction = noise.disturbance_fraction
    readings = [
        ("mean |u_ff| (ours)", np.mean(np.abs(force))),
        ("RMS of u_ff", np.sqrt(np.mean(force ** 2))),
        ("max |u_ff|", np.max(np.abs(force))),
        ("mean |m xddot_d| (inertia only)", np.mean(np.abs(np.max(pff.mass) * ref.acceleration[0]))),
        ("SMC friction estimate F_s", float(np.max(smc.static_friction))),
        ("Kp x mean |x_d| (position reference through the P gain)",
         float(np.max(pff.proportional_gain)) * np.mean(np.abs(ref.position[0]))),
    ]
    ours = fraction * readings[0][1]
    return pd.DataFrame({"reading of the 'average reference signal'": [r[0] for r in readings],
                         "signal (N)": [float(r[1]) for r in readings],
                         "disturbance std (N)": [fraction * float(r[1]) for r in readings],
                         "x our level": [fraction * float(r[1]) / ours for r in readings]}).astype(
        {"reading of the 'average reference signal'": object})


def _seed_range(seeds) -> str:
    seeds = list(seeds)
    contiguous = seeds == list(range(seeds[0], seeds[0] + len(seeds)))
    return f"{seeds[0]}..{seeds[-1]} ({len(seeds)})" if contiguous else ", ".join(map(str, seeds))


def setup_table(settings: NoiseExperimentSettings | None = None) -> pd.DataFrame:
    """What the chapter's runs use: parameter file, gains, the chosen level, records, seeds, sensor, Kalman rule."""
    settings = settings or NoiseExperimentSettings()
    noise = noise_parameters()
    dist, meas = seed_sets(settings, noise)
    pff, smc = controller_parameters("P_feedforward"), controller_parameters("SMC")
    k_slide, k_pre = switching_gains(smc)
    ref_params = tracking.reference_params()
    force = nominal_control_force()
    rows = [
        ("controller parameters", controller_file(), "file in data/"),
        ("P+FF gain Kp (Kd)", f"{float(np.max(pff.proportional_gain)):.4g} ({float(np.max(pff.derivative_gain)):.3g})",
         "N/m (N s/m)"),
        ("SMC lambda, eta", f"{float(np.max(smc.bandwidth)):.4g}, {float(np.max(smc.reaching_rate)):.3g}",
         "1/s, m/s^2"),
        ("SMC K = f_p + m eta (sliding), f_s + m eta (presliding)", f"{float(k_slide):.3g}, {float(k_pre):.3g}", "N"),
        ("SMC v1", f"{float(np.max(smc.presliding_velocity)) * MM:.3g}", "mm/s"),
        ("reference", f"seed {ref_params.seeds[0]} of {tracking.REFERENCE_FILE}", ""),
        ("records: Table 3 / sweeps / estimators", f"{settings.table_duration or ref_params.duration:g} / "
         f"{settings.sweep_duration:g} / {settings.estimator_duration:g}, first {ref_params.transient:g} left out",
         "s"),
        ("mean |u_ff| over the reference", f"{np.mean(np.abs(force)):.4g}", "N"),
        ("chosen disturbance std (5 % of it)", f"{noise.disturbance_fraction * np.mean(np.abs(force)):.4g}", "N"),
        ("disturbance seeds", _seed_range(dist), NOISE_FILE),
        ("measurement seeds", _seed_range(meas), NOISE_FILE),
        ("encoder resolution, position noise std",
         f"{noise.encoder_resolution * UM:.3g}, {noise.position_noise_std * UM:.3g}", "um"),
        ("Kalman R = noise^2 + resolution^2/12", f"{noise.measurement_variance:.3g}", "m^2"),
        ("Kalman unmodelled force std, force correlation time",
         f"{noise.kalman_unmodelled_force_std:g}, {noise.kalman_force_correlation_time:g}", "N, s"),
        ("confidence intervals", f"Student t, {settings.confidence:.0%}, {settings.n_seeds} runs per cell", ""),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value", "unit"]).astype(object)


def scaled_smc_parameters(params: SlidingModeParams, gain_scale) -> SlidingModeParams:
    """The SMC with its switching gain ``K(v) = Delta_f(v) + m*eta`` multiplied by ``gain_scale`` (scalar or (B,)).

    ``f_s``, ``f_p`` and ``eta`` are scaled together; the friction estimate
    ``F_s``, ``v1``, ``lambda`` and the layer are kept.
    """
    scale = as_finite_array("gain_scale", gain_scale)
    if np.any(scale <= 0) or scale.ndim > 1:
        raise ValueError(f"gain_scale must be > 0, a scalar or (B,), got {gain_scale!r}")
    return dataclasses.replace(params, presliding_uncertainty=params.presliding_uncertainty * scale,
                               sliding_uncertainty=params.sliding_uncertainty * scale,
                               reaching_rate=params.reaching_rate * scale)


def switching_gains(params: SlidingModeParams) -> tuple[np.ndarray, np.ndarray]:
    """``K`` in sliding (``f_p + m*eta``) and in presliding (``f_s + m*eta``) [N]."""
    eta = params.mass * params.reaching_rate
    return (np.asarray(params.sliding_uncertainty + eta, dtype=float),
            np.asarray(params.presliding_uncertainty + eta, dtype=float))


# ---------------------------------------------------------------------------------------------
# statistics and measures

def mean_confidence_interval(values, confidence: float = 0.95, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and the half-width of its Student-t ``confidence`` interval along ``axis``.

    ``half = t_{(1+c)/2, n-1} * s / sqrt(n)`` with ``s`` the sample standard
    deviation (ddof 1). Needs ``n >= 2``. An infinite value (a diverged run)
    makes the mean +inf and the half-width NaN.
    """
    x = np.asarray(values, dtype=float)
    if np.any(np.isnan(x)):
        raise ValueError("values must not contain NaN")
    confidence = positive("confidence", confidence)
    if confidence >= 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    n = x.shape[axis]
    if n < 2:
        raise ValueError(f"need at least 2 values along axis {axis} for a confidence interval, got {n}")
    finite = np.all(np.isfinite(x), axis=axis)
    with np.errstate(invalid="ignore"):
        mean = np.mean(x, axis=axis)
        spread = np.std(np.where(np.isfinite(x), x, 0.0), axis=axis, ddof=1)
    half = scipy.stats.t.ppf(0.5 * (1.0 + confidence), n - 1) * spread / np.sqrt(n)
    return mean, np.where(finite, half, np.nan)


def regime_misjudgement(regime_velocity, true_velocity, presliding_velocity, period: float,
                        transient: float = 0.0):
    """Fraction of control samples where the SMC's regime is misjudged, per run (B,).

    The controller is in sliding when ``|w| >= v1`` (``w`` the velocity it
    decides the regime with); the regime is misjudged where that differs from
    ``|v| >= v1`` with the true velocity ``v``. Samples before ``transient``
    are left out (as in :mod:`frictionlib.metrics`). ``presliding_velocity``
    is ``v1`` [m/s], a scalar or one per run.
    """
    w, _ = _window("regime_velocity", regime_velocity, period, transient)
    v, _ = _window("true_velocity", true_velocity, period, transient)
    if w.shape != v.shape:
        raise ValueError(f"regime_velocity {np.shape(regime_velocity)} and true_velocity "
                         f"{np.shape(true_velocity)} must have one shape")
    v1 = as_finite_array("presliding_velocity", presliding_velocity)
    if np.any(v1 < 0):
        raise ValueError(f"presliding_velocity must be >= 0, got {presliding_velocity!r}")
    if v1.ndim == 1 and w.ndim == 2:
        v1 = v1[:, None]
    return np.mean((np.abs(w) >= v1) != (np.abs(v) >= v1), axis=-1)


# ---------------------------------------------------------------------------------------------
# batches of several controllers / estimators

@dataclass(eq=False)
class RunBlock:
    """A group of runs sharing one controller (and estimator) inside a batch.

    controller : for ``len(labels)`` runs (scalar parameters or one row per run)
    disturbance : (n_runs, n) input force [N]
    labels : one row per run (scheme, level, seed, ...) copied into the run table
    estimator : a StateEstimator for these runs or None (true state)
    measurement_seeds : one measurement seed per run (when the batch has a measurement)
    """

    controller: Controller
    disturbance: np.ndarray
    labels: pd.DataFrame
    estimator: StateEstimator | None = None
    measurement_seeds: tuple | None = None

    @property
    def size(self) -> int:
        return len(self.labels)


def run_blocks(blocks, ref: Reference, settings: NoiseExperimentSettings,
               measurement: tuple[float, float] | None = None) -> tuple[SimulationResult, pd.DataFrame]:
    """Simulate every block in ONE batched call; returns the result and one row of measures per run.

    ``measurement`` = (noise_std [m], resolution [m]) applied to every run, with
    each block's ``measurement_seeds``; None = exact position. Measures after
    the transient: ``rms_error_m``, ``max_error_m`` (+inf if diverged),
    ``velocity_error_m_per_s`` (RMS of feedback minus true velocity),
    ``regime_misjudged`` (SMC blocks; NaN otherwise), ``diverged``.
    """
    blocks = list(blocks)
    for blk in blocks:
        if blk.disturbance.shape != (blk.size, ref.n_samples):
            raise ValueError(f"a block's disturbance has shape {blk.disturbance.shape}, "
                             f"expected ({blk.size}, {ref.n_samples})")
    sizes = [blk.size for blk in blocks]
    guards = [tracking.DivergenceGuard(blk.controller, settings.divergence_limit) for blk in blocks]
    controller = StackedController(guards, sizes)
    estimators = [blk.estimator for blk in blocks]
    if all(e is None for e in estimators):
        estimator = None
    elif any(e is None for e in estimators):
        raise ValueError("either every block has an estimator or none has (the true state needs its own batch)")
    else:
        estimator = StackedEstimator(estimators, sizes)
    sensor = None
    if measurement is not None:
        seeds = []
        for blk in blocks:
            if blk.measurement_seeds is None or len(blk.measurement_seeds) != blk.size:
                raise ValueError("with a measurement every block needs one measurement seed per run")
            seeds.extend(int(s) for s in blk.measurement_seeds)
        sensor = Measurement(noise_std=measurement[0], resolution=measurement[1], seed=seeds)
    result = simulate(tracking.plant(), controller, ref.broadcast(sum(sizes)), substeps=tracking.SUBSTEPS,
                      estimator=estimator, input_disturbance=np.concatenate([b.disturbance for b in blocks]),
                      measurement=sensor)
    diverged = np.concatenate([g.diverged for g in guards])
    T, start = result.period, transient()
    rms, mx = tracking.error_measures(result, diverged, start)
    misjudged = np.full(result.batch, np.nan)
    for blk, (a, b) in zip(blocks, _bounds(sizes)):
        params = blk.controller.params
        if isinstance(params, SlidingModeParams):
            regime = (result.feedback_velocity[a:b] if params.regime_velocity == "measured"
                      else result.reference_velocity[a:b])
            misjudged[a:b] = regime_misjudgement(regime, result.velocity[a:b], params.presliding_velocity, T, start)
    runs = pd.concat([blk.labels for blk in blocks], ignore_index=True)
    runs["rms_error_m"] = rms
    runs["max_error_m"] = mx
    runs["velocity_error_m_per_s"] = rms_error(result.feedback_velocity - result.velocity, T, start)
    runs["regime_misjudged"] = misjudged
    runs["diverged"] = diverged
    return result, runs


def _labels(n: int, **columns) -> pd.DataFrame:
    out = pd.DataFrame({name: np.broadcast_to(np.asarray(value), (n,)).copy() for name, value in columns.items()})
    for name in out.columns:
        if not pd.api.types.is_numeric_dtype(out[name].dtype):
            out[name] = out[name].astype(object)   # display.table and CSVs handle object strings
    return out


NO_SEED = -1   # seed label of a run without random input (the noise-free runs)


def summarise(runs: pd.DataFrame, by, confidence: float, measures=("rms_error_m", "max_error_m")) -> pd.DataFrame:
    """Mean and confidence half-width (``<measure>_ci``) of ``measures`` per group of ``by``, plus run counts."""
    rows = []
    for key, group in runs.groupby(list(by), sort=False, dropna=False):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        row["n_runs"] = len(group)
        row["n_diverged"] = int(group["diverged"].sum())
        for m in measures:
            values = group[m].to_numpy(dtype=float)
            if len(values) == 1:             # a noise-free run: exact, no interval
                row[m], row[m + "_ci"] = float(values[0]), 0.0
            elif np.all(np.isnan(values)):
                row[m], row[m + "_ci"] = np.nan, np.nan
            else:
                mean, half = mean_confidence_interval(values, confidence)
                row[m], row[m + "_ci"] = float(mean), float(half)
        rows.append(row)
    return pd.DataFrame(rows)


def _add_ratios(runs: pd.DataFrame, group: list, baseline: pd.Series) -> pd.DataFrame:
    """Per-run ratio of rms / max error to the noise-free run of the same ``group``."""
    noise_free = runs[baseline].set_index(group)
    if not noise_free.index.is_unique:
        raise ValueError(f"need exactly one noise-free run per {group}")
    key = pd.MultiIndex.from_frame(runs[group]) if len(group) > 1 else pd.Index(runs[group[0]])
    runs = runs.copy()
    for measure in ("rms", "max"):
        runs[f"{measure}_ratio"] = (runs[f"{measure}_error_m"].to_numpy()
                                    / noise_free[f"{measure}_error_m"].reindex(key).to_numpy())
    return runs


def _write_csv(df: pd.DataFrame, name: str) -> None:
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    df.to_csv(RESULTS_DIR / name, index=False, float_format="%.6g")


def _white_disturbance(std, n: int, seeds, bandwidth: float = WHITE, order: int | None = None) -> np.ndarray:
    if np.isinf(bandwidth):
        return gaussian_input_disturbance(std, n, CONTROL_PERIOD, seeds)
    return gaussian_input_disturbance(std, n, CONTROL_PERIOD, seeds, bandwidth=bandwidth,
                                      **({} if order is None else {"order": order}))


def disturbance_grid(std: float, n: int, seeds, cells) -> tuple[np.ndarray, pd.DataFrame]:
    """The input disturbances of a sweep: for each ``(level, bandwidth)`` cell one run per seed, (R, n) [N].

    A level-0 cell is one run of zeros (no random input, seed label ``NO_SEED``).
    Every cell of one bandwidth scales the same unit realisation (common random
    numbers). Returns the disturbances and the labels ``level``,
    ``bandwidth_Hz`` (inf = white), ``std_N``, ``seed``.
    """
    seeds = tuple(seeds)
    unit = {}
    rows, parts = [], []
    for level, bandwidth in cells:
        if level == 0:
            parts.append(np.zeros((1, n)))
            rows.append(_labels(1, level=0.0, bandwidth_Hz=bandwidth, std_N=0.0, seed=NO_SEED))
            continue
        if bandwidth not in unit:
            unit[bandwidth] = _white_disturbance(1.0, n, seeds, bandwidth)
        parts.append(level * std * unit[bandwidth])
        rows.append(_labels(len(seeds), level=float(level), bandwidth_Hz=bandwidth, std_N=level * std,
                            seed=np.array(seeds)))
    return np.concatenate(parts), pd.concat(rows, ignore_index=True)


def _scheme_controller(key: str, params=None) -> Controller:
    return tracking.build_controller(params if params is not None else controller_parameters(key))


# ---------------------------------------------------------------------------------------------
# paper values

def paper_values() -> pd.DataFrame:
    """The paper's disturbed (Table 3) and noise-free (Table 2, if stored) errors per scheme [mm]."""
    with open(data_path(PAPER_FILE)) as fh:
        entries = json.load(fh)
    if PAPER_KEY not in entries:
        raise ValueError(f"{PAPER_FILE} has no entry {PAPER_KEY!r}")
    noise_free = entries.get(PAPER_NOISE_FREE_KEY, {})
    noise_free = noise_free.get("rows", noise_free) if isinstance(noise_free, dict) else {}
    rows = []
    for label in SCHEMES.values():
        disturbed = entries[PAPER_KEY][label]
        clean = noise_free.get(label, {}) if isinstance(noise_free.get(label, {}), dict) else {}
        rows.append({"scheme": label,
                     "rms_mm": float(disturbed["rms_error_mm"]), "max_mm": float(disturbed["max_error_mm"]),
                     "noise_free_rms_mm": float(clean.get("rms_error_mm", np.nan)),
                     "noise_free_max_mm": float(clean.get("max_error_mm", np.nan))})
    out = pd.DataFrame(rows).set_index("scheme")
    out["rms_ratio"] = out["rms_mm"] / out["noise_free_rms_mm"]
    out["max_ratio"] = out["max_mm"] / out["noise_free_max_mm"]
    return out


# ---------------------------------------------------------------------------------------------
# Table 3 and Figure 8

@dataclass(frozen=True, eq=False)
class Table3Result:
    """Table 3 (ours beside the paper's) and the traces of Figure 8.

    table : rows (scheme, measure), our noise-free and disturbed errors [mm] with the
        confidence half-width, the ratio disturbed/noise-free with its half-width, the paper's values
    runs : one row per run (the Monte Carlo values)
    disturbance_std : the chosen level [N]; nominal_force_mean : mean |u_ff| [N]
    t, error_noise_free, error_disturbed : (n,), {scheme: (n,)} [m] of the example run
    """

    table: pd.DataFrame
    runs: pd.DataFrame
    disturbance_std: float
    nominal_force_mean: float
    seeds: tuple
    controller_file: str
    t: np.ndarray
    error_noise_free: dict
    error_disturbed: dict
    example_seed: int


def table3(settings: NoiseExperimentSettings | None = None, write: bool = True) -> Table3Result:
    """Both schemes, noise-free and with the chosen white disturbance, in one batch; writes ``table3.csv``."""
    settings = settings or NoiseExperimentSettings()
    noise = noise_parameters()
    seeds, _ = seed_sets(settings, noise)
    ref = loop_reference(settings.table_duration)
    std = chosen_disturbance_std(noise)
    force = nominal_control_force(loop_reference())
    n = ref.n_samples
    blocks = []
    for key, label in SCHEMES.items():
        disturbance, labels = disturbance_grid(std, n, seeds, [(0.0, WHITE), (1.0, WHITE)])
        labels.insert(0, "scheme", label)
        blocks.append(RunBlock(_scheme_controller(key), disturbance, labels.astype({"scheme": object})))
    result, runs = run_blocks(blocks, ref, settings)
    runs = _add_ratios(runs, ["scheme"], runs["level"] == 0)
    cells = summarise(runs, ["scheme", "level"], settings.confidence,
                      ("rms_error_m", "max_error_m", "rms_ratio", "max_ratio"))
    paper = paper_values()
    rows = []
    for label in SCHEMES.values():
        clean = cells[(cells.scheme == label) & (cells.level == 0)].iloc[0]
        noisy = cells[(cells.scheme == label) & (cells.level == 1)].iloc[0]
        for measure, name in (("rms", "RMS"), ("max", "max")):
            rows.append({
                "scheme": label, "measure": name,
                "noise-free (mm)": clean[f"{measure}_error_m"] * MM,
                "disturbed (mm)": noisy[f"{measure}_error_m"] * MM,
                "+- 95% CI (mm)": noisy[f"{measure}_error_m_ci"] * MM,
                "ratio": noisy[f"{measure}_ratio"],
                "ratio +- 95% CI": noisy[f"{measure}_ratio_ci"],
                "paper noise-free (mm)": paper.loc[label, f"noise_free_{measure}_mm"],
                "paper disturbed (mm)": paper.loc[label, f"{measure}_mm"],
                "paper ratio": paper.loc[label, f"{measure}_ratio"],
            })
    table = pd.DataFrame(rows).astype({"scheme": object, "measure": object})
    if write:
        _write_csv(table, "table3.csv")
        _write_csv(runs, "table3_runs.csv")
    example = seeds[settings.example_run]
    err_clean, err_noisy = {}, {}
    for label in SCHEMES.values():
        i_clean = runs.index[(runs.scheme == label) & (runs.level == 0)][0]
        i_noisy = runs.index[(runs.scheme == label) & (runs.seed == example)][0]
        err_clean[label] = result.error[i_clean].copy()
        err_noisy[label] = result.error[i_noisy].copy()
    return Table3Result(table=table, runs=runs, disturbance_std=std, nominal_force_mean=float(np.mean(np.abs(force))),
                        seeds=seeds, controller_file=controller_file(), t=ref.t.copy(),
                        error_noise_free=err_clean, error_disturbed=err_noisy, example_seed=example)


def plot_figure8(result: Table3Result) -> None:
    """The paper's Figure 8: tracking error of each scheme with the disturbance (example run) and without."""
    fig, axes = plt.subplots(1, len(SCHEMES), figsize=(9.0, 3.6), sharey=True)
    start = transient()
    keep = result.t >= start
    for ax, label in zip(axes, SCHEMES.values()):
        ax.plot(result.t[keep], result.error_disturbed[label][keep] * UM, color="C3", lw=0.6,
                label=f"with disturbance (seed {result.example_seed})")
        ax.plot(result.t[keep], result.error_noise_free[label][keep] * UM, color="k", lw=0.6, alpha=0.7,
                label="noise-free")
        ax.set_title(label)
        ax.set_xlabel("time (s)")
    axes[0].set_ylabel("tracking error (um)")
    axes[0].legend(loc="lower left")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------------------------
# sweeps of the disturbance level and bandwidth

@dataclass(frozen=True, eq=False)
class DisturbanceSweep:
    """Error of both schemes over disturbance levels (white) and bandwidths (at ``bandwidth_levels``).

    summary : one row per (scheme, bandwidth_Hz, level): std_N, errors [m] and
        ratios to the noise-free run with confidence half-widths, run counts
    runs : one row per run
    disturbance_std : the chosen level [N]
    """

    summary: pd.DataFrame
    runs: pd.DataFrame
    disturbance_std: float
    settings: NoiseExperimentSettings

    def claim_table(self, paper_ratio: float | None = None) -> pd.DataFrame:
        """Per disturbed cell: P+FF's and SMC's RMS ratio and whether the paper's claim holds there.

        The claim: P+FF's RMS grows by at least ``paper_ratio`` (default the
        paper's Table 3 over Table 2, if stored) while SMC's ratio
        does not exceed ``1 + BARELY_CHANGED``. Judged on the interval: "yes" if the whole
        interval satisfies it, "no" if none of it does, else "within CI".
        """
        if paper_ratio is None:
            paper_ratio = float(paper_values().loc["P+FF", "rms_ratio"])
        s = self.summary[self.summary.level > 0]
        pff = s[s.scheme == "P+FF"].set_index(["bandwidth_Hz", "level"])
        smc = s[s.scheme == "SMC"].set_index(["bandwidth_Hz", "level"])
        out = pd.DataFrame({"disturbance std (N)": pff["std_N"],
                            "P+FF ratio": pff["rms_ratio"], "P+FF +-": pff["rms_ratio_ci"],
                            "SMC ratio": smc["rms_ratio"], "SMC +-": smc["rms_ratio_ci"]})

        def verdict(holds_everywhere, holds_somewhere):
            return np.where(holds_everywhere, "yes", np.where(holds_somewhere, "within CI", "no"))

        low, high = pff["rms_ratio"] - pff["rms_ratio_ci"], pff["rms_ratio"] + pff["rms_ratio_ci"]
        out["P+FF grows by the paper's ratio"] = verdict(low >= paper_ratio, high >= paper_ratio)
        low, high = smc["rms_ratio"] - smc["rms_ratio_ci"], smc["rms_ratio"] + smc["rms_ratio_ci"]
        out["SMC barely changes"] = verdict(high <= 1 + BARELY_CHANGED, low <= 1 + BARELY_CHANGED)
        grows, flat = out["P+FF grows by the paper's ratio"], out["SMC barely changes"]
        out["claim holds"] = np.where((grows == "yes") & (flat == "yes"), "yes",
                                      np.where((grows == "no") | (flat == "no"), "no", "within CI"))
        out = out.reset_index()
        out.insert(0, "bandwidth", [_bandwidth_label(b) for b in out.pop("bandwidth_Hz")])
        for col in out.columns:
            if not pd.api.types.is_numeric_dtype(out[col].dtype):
                out[col] = out[col].astype(object)
        return out


def _plain_log_ticks(axis, subs=(1.0, 2.0, 5.0)) -> None:
    """Plain numbers (1, 2, 5, 10 ...) instead of powers of ten on a log axis."""
    axis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=subs))
    axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _bandwidth_label(bandwidth: float) -> str:
    return "white" if np.isinf(bandwidth) else f"{bandwidth:g} Hz"


def sweep_cells(settings: NoiseExperimentSettings, noise: NoiseParams) -> list[tuple[float, float]]:
    """(level, bandwidth) cells of :func:`disturbance_sweep`: every level white, every bandwidth at ``bandwidth_levels``."""
    levels = settings.levels if settings.levels is not None else noise.disturbance_level_multipliers
    bandwidths = settings.bandwidths if settings.bandwidths is not None else noise.disturbance_bandwidth_sweep
    cells = [(0.0, WHITE)] + [(float(lv), WHITE) for lv in levels if lv > 0]
    cells += [(float(lv), float(b)) for b in bandwidths for lv in settings.bandwidth_levels]
    return list(dict.fromkeys(cells))


def disturbance_sweep(settings: NoiseExperimentSettings | None = None, write: bool = True) -> DisturbanceSweep:
    """P+FF and SMC over the level and bandwidth cells of :func:`sweep_cells`, one batch; writes ``disturbance_sweep.csv``."""
    settings = settings or NoiseExperimentSettings()
    noise = noise_parameters()
    seeds, _ = seed_sets(settings, noise)
    ref = loop_reference(settings.sweep_duration)
    std = chosen_disturbance_std(noise)
    blocks = []
    for key, label in SCHEMES.items():
        disturbance, labels = disturbance_grid(std, ref.n_samples, seeds, sweep_cells(settings, noise))
        labels.insert(0, "scheme", label)
        blocks.append(RunBlock(_scheme_controller(key), disturbance, labels.astype({"scheme": object})))
    _, runs = run_blocks(blocks, ref, settings)
    runs = _add_ratios(runs, ["scheme"], runs["level"] == 0)
    summary = summarise(runs, ["scheme", "bandwidth_Hz", "level", "std_N"], settings.confidence,
                        ("rms_error_m", "max_error_m", "rms_ratio", "max_ratio"))
    if write:
        _write_csv(summary, "disturbance_sweep.csv")
    return DisturbanceSweep(summary=summary, runs=runs, disturbance_std=std, settings=settings)


def plot_disturbance_sweep(sweep: DisturbanceSweep) -> None:
    """RMS ratio (disturbed / noise-free) vs disturbance level (white) and vs bandwidth, both schemes."""
    s = sweep.summary[sweep.summary.level > 0]
    paper = paper_values()
    fig, (ax_level, ax_band) = plt.subplots(1, 2, figsize=(10.0, 3.9))
    colors = {"P+FF": "C0", "SMC": "C3"}
    for label in SCHEMES.values():
        white = s[(s.scheme == label) & np.isinf(s.bandwidth_Hz)].sort_values("level")
        ax_level.errorbar(white.level, white.rms_ratio, yerr=white.rms_ratio_ci, color=colors[label],
                          marker="o", ms=3, capsize=2, label=f"{label} (ours)")
        if np.isfinite(paper.loc[label, "rms_ratio"]):
            ax_level.plot([1.0], [paper.loc[label, "rms_ratio"]], marker="*", ms=11, ls="none",
                          color=colors[label], markeredgecolor="k", label=f"{label} (paper, 5 %)")
        for i, level in enumerate(sweep.settings.bandwidth_levels):
            band = s[(s.scheme == label) & (s.level == level)].copy()
            band["x"] = np.where(np.isinf(band.bandwidth_Hz), 0.5 / CONTROL_PERIOD, band.bandwidth_Hz)
            band = band.sort_values("x")
            ax_band.errorbar(band.x, band.rms_ratio, yerr=band.rms_ratio_ci, color=colors[label],
                             marker="os^v"[i % 4], ms=4, capsize=2, ls=["-", "--", ":", "-."][i % 4],
                             label=f"{label}, {level:g} x level")
    ax_level.axhline(1.0, color="0.5", lw=0.8)
    ax_level.set_xscale("log", base=2)
    ax_level.set_yscale("log")
    ax_level.set_xlabel(f"disturbance level (x {sweep.disturbance_std * 1e3:.3g} mN std), white")
    ax_level.set_ylabel("RMS error ratio (disturbed / noise-free)")
    ax_level.set_title("level sweep")
    ax_level.legend(fontsize=7)
    ax_band.axhline(1.0, color="0.5", lw=0.8)
    ax_band.set_xscale("log")
    ax_band.set_yscale("log")
    ax_band.set_xlabel("disturbance bandwidth (Hz); 500 = white at the control rate")
    ax_band.set_title("bandwidth sweep")
    ax_band.legend(fontsize=7)
    _plain_log_ticks(ax_level.yaxis)
    _plain_log_ticks(ax_band.yaxis, subs=(1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0))
    _plain_log_ticks(ax_band.xaxis)
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------------------------
# the SMC's switching gain against the disturbance

@dataclass(frozen=True, eq=False)
class GainMarginSweep:
    """SMC error over switching-gain scales and disturbance levels (band-limited disturbance).

    summary : one row per (gain_scale, level): K in sliding / presliding [N], the
        disturbance std [N] and std/K, errors [m] and ratios with half-widths
    runs : one row per run
    """

    summary: pd.DataFrame
    runs: pd.DataFrame
    disturbance_std: float
    bandwidth: float

    def onset(self, threshold: float = 1.5) -> pd.DataFrame:
        """Per gain scale: the largest swept std whose mean RMS ratio stays <= ``threshold`` and the smallest above it.

        Both in N and relative to ``K`` in sliding (NaN where no swept level is on that side).
        """
        rows = []
        for scale, group in self.summary[self.summary.level > 0].groupby("gain_scale", sort=True):
            group = group.sort_values("level")
            held, broken = group[group.rms_ratio <= threshold], group[group.rms_ratio > threshold]
            rows.append({"gain scale": scale, "K sliding (N)": group.K_sliding_N.iloc[0],
                         "K presliding (N)": group.K_presliding_N.iloc[0],
                         "held up to std (N)": held.std_N.max() if len(held) else np.nan,
                         "held: std / K": held.std_over_K.max() if len(held) else np.nan,
                         "exceeded from std (N)": broken.std_N.min() if len(broken) else np.nan,
                         "exceeded: std / K": broken.std_over_K.min() if len(broken) else np.nan})
        return pd.DataFrame(rows)


def gain_margin_sweep(settings: NoiseExperimentSettings | None = None, write: bool = True) -> GainMarginSweep:
    """SMC with its gain ``K`` scaled by ``gain_scales`` vs band-limited disturbance levels; one batch.

    Writes ``gain_margin.csv``.
    """
    settings = settings or NoiseExperimentSettings()
    noise = noise_parameters()
    seeds, _ = seed_sets(settings, noise)
    ref = loop_reference(settings.sweep_duration)
    std = chosen_disturbance_std(noise)
    bandwidth = settings.gain_margin_bandwidth
    cells = [(0.0, bandwidth)] + [(lv, bandwidth) for lv in settings.gain_margin_levels]
    base = controller_parameters("SMC")
    parts, labels = [], []
    for scale in settings.gain_scales:
        disturbance, lab = disturbance_grid(std, ref.n_samples, seeds, cells)
        lab.insert(0, "gain_scale", scale)
        parts.append(disturbance)
        labels.append(lab)
    labels = pd.concat(labels, ignore_index=True)
    params = scaled_smc_parameters(base, labels.gain_scale.to_numpy())
    block = RunBlock(SlidingMode(params), np.concatenate(parts), labels)
    _, runs = run_blocks([block], ref, settings)
    k_sliding, k_presliding = switching_gains(params)
    runs["K_sliding_N"] = np.broadcast_to(k_sliding, (len(runs),))
    runs["K_presliding_N"] = np.broadcast_to(k_presliding, (len(runs),))
    runs = _add_ratios(runs, ["gain_scale"], runs["level"] == 0)
    summary = summarise(runs, ["gain_scale", "level", "std_N", "K_sliding_N", "K_presliding_N"],
                        settings.confidence, ("rms_error_m", "max_error_m", "rms_ratio", "max_ratio"))
    summary.insert(5, "std_over_K", summary.std_N / summary.K_sliding_N)
    if write:
        _write_csv(summary, "gain_margin.csv")
    return GainMarginSweep(summary=summary, runs=runs, disturbance_std=std, bandwidth=bandwidth)


def plot_gain_margin(sweep: GainMarginSweep) -> None:
    """SMC RMS ratio vs disturbance std, one curve per gain scale: left in N, right relative to K (sliding)."""
    s = sweep.summary[sweep.summary.level > 0]
    fig, (ax_abs, ax_rel) = plt.subplots(1, 2, figsize=(10.0, 3.9), sharey=True)
    for i, (scale, group) in enumerate(s.groupby("gain_scale", sort=True)):
        group = group.sort_values("level")
        k = group.K_sliding_N.iloc[0]
        label = f"K x {scale:g} (K sliding {k:.3g} N)"
        ax_abs.errorbar(group.std_N, group.rms_ratio, yerr=group.rms_ratio_ci, color=f"C{i}", marker="o", ms=3,
                        capsize=2, label=label)
        ax_abs.axvline(k, color=f"C{i}", ls=":", lw=0.9)
        ax_rel.errorbar(group.std_over_K, group.rms_ratio, yerr=group.rms_ratio_ci, color=f"C{i}", marker="o",
                        ms=3, capsize=2, label=label)
    for ax in (ax_abs, ax_rel):
        ax.axhline(1.0 + BARELY_CHANGED, color="0.5", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax_abs.set_xlabel(f"disturbance std (N), {sweep.bandwidth:g} Hz low-pass; dotted: K in sliding")
    ax_abs.set_ylabel("SMC RMS error ratio (disturbed / noise-free)")
    ax_abs.legend(fontsize=7)
    ax_rel.set_xlabel("disturbance std / K in sliding")
    ax_rel.set_title("relative to the switching gain")
    for ax in (ax_abs, ax_rel):
        _plain_log_ticks(ax.xaxis)
        _plain_log_ticks(ax.yaxis)
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------------------------
# velocity sources under measurement noise

#: velocity sources of the comparison, in table order
VELOCITY_SOURCES = ("true state", "backward difference", "Kalman (x, v)", "Kalman (x, v, force)")


def make_estimator(source: str, noise: NoiseParams, mass: float = tracking.PLANT_MASS) -> StateEstimator | None:
    """The estimator of a velocity source (None for the true state); Kalman noise rules from ``noise``."""
    if source == "true state":
        return None
    if source == "backward difference":
        return BackwardDifference()
    if source == "Kalman (x, v)":
        return KalmanVelocity.from_noise(noise, mass, unmodelled_force_state=False)
    if source == "Kalman (x, v, force)":
        return KalmanVelocity.from_noise(noise, mass, unmodelled_force_state=True)
    raise ValueError(f"source must be one of {VELOCITY_SOURCES}, got {source!r}")


def sensor_label(scale: float, noise: NoiseParams) -> str:
    """Label of a sensor ``scale`` times the stored noise and resolution (0 = exact position)."""
    if scale == 0:
        return "exact position"
    return (f"x{scale:g} ({scale * noise.position_noise_std * UM:.3g} um noise, "
            f"{scale * noise.encoder_resolution * UM:.3g} um counts)")


@dataclass(frozen=True, eq=False)
class EstimatorComparison:
    """Tracking and velocity-estimate error per scheme, sensor and velocity source.

    table : one row per (scheme, sensor, source), means with 95 % half-widths
    runs : one row per run
    t, true_velocity, feedback_velocity : traces of the SMC's example run per source with
        the stored sensor (scale 1) [s, m/s]
    presliding_velocity : the SMC's v1 [m/s]; reference_velocity : xdot_d (n,) [m/s]
    """

    table: pd.DataFrame
    runs: pd.DataFrame
    t: np.ndarray
    reference_velocity: np.ndarray
    true_velocity: dict
    feedback_velocity: dict
    presliding_velocity: float
    disturbance_std: float
    sensor_scales: tuple


def estimator_comparison(settings: NoiseExperimentSettings | None = None,
                         write: bool = True) -> EstimatorComparison:
    """Both schemes with each velocity source and sensor, the chosen white disturbance on; writes ``estimators.csv``.

    Sensors: ``sensor_scales`` times ``data/noise.json``'s position noise and
    encoder resolution (0 = the exact position, which isolates what the
    estimator itself does); the Kalman filters use the matching ``R``, but
    not below the stored sensor's (see the comment in the code). One
    batch per sensor (the measurement is shared by a batch) plus the
    true-state bound (exact position and velocity). Every run ``b`` sees the
    same disturbance and measurement seed ``b``.
    """
    settings = settings or NoiseExperimentSettings()
    noise = noise_parameters()
    seeds, mseeds = seed_sets(settings, noise)
    ref = loop_reference(settings.estimator_duration)
    std = chosen_disturbance_std(noise)
    disturbance = _white_disturbance(std, ref.n_samples, seeds)
    sensors = [(None, "true state")] + [(scale, sensor_label(scale, noise)) for scale in settings.sensor_scales]
    parts, example = [], {}
    for scale, sensor in sensors:
        sensor_noise = noise if scale is None else dataclasses.replace(
            noise, position_noise_std=scale * noise.position_noise_std,
            encoder_resolution=scale * noise.encoder_resolution)
        # the filters' R: the sensor's, but never below the stored sensor's. With R = 0 the
        # Kalman filter of the mass becomes a differentiator with its pole near z = -1 and
        # the SMC loop diverges (seen with the exact position)
        filter_noise = sensor_noise if scale is None or scale >= 1 else noise
        sources = VELOCITY_SOURCES[:1] if scale is None else VELOCITY_SOURCES[1:]
        blocks = []
        for key, label in SCHEMES.items():
            for source in sources:
                labels = _labels(len(seeds), scheme=label, sensor=sensor, source=source, seed=np.array(seeds),
                                 measurement_seed=NO_SEED if scale is None else np.array(mseeds))
                blocks.append(RunBlock(_scheme_controller(key), disturbance.copy(), labels,
                                       make_estimator(source, filter_noise), mseeds))
        measurement = None if scale is None else (sensor_noise.position_noise_std, sensor_noise.encoder_resolution)
        result, runs = run_blocks(blocks, ref, settings, measurement=measurement)
        parts.append(runs)
        if scale == 1.0 or scale is None:
            for source in sources:
                i = runs.index[(runs.scheme == "SMC") & (runs.source == source)
                               & (runs.seed == seeds[settings.example_run])][0]
                example[source] = (result.velocity[i].copy(), result.feedback_velocity[i].copy())
    runs = pd.concat(parts, ignore_index=True)
    bound = runs[runs.source == "true state"].set_index(["scheme", "seed"])["rms_error_m"]
    runs["rms_ratio_to_true_state"] = (runs["rms_error_m"].to_numpy()
                                       / bound.loc[list(zip(runs.scheme, runs.seed))].to_numpy())
    cells = summarise(runs, ["scheme", "sensor", "source"], settings.confidence,
                      ("velocity_error_m_per_s", "regime_misjudged", "rms_error_m", "max_error_m",
                       "rms_ratio_to_true_state"))
    order = {label: i for i, label in enumerate(SCHEMES.values())}
    sensor_order = {label: i for i, (_, label) in enumerate(sensors)}
    source_order = {source: i for i, source in enumerate(VELOCITY_SOURCES)}
    cells = cells.iloc[np.lexsort((cells.source.map(source_order), cells.sensor.map(sensor_order),
                                   cells.scheme.map(order)))].reset_index(drop=True)
    table = pd.DataFrame({
        "scheme": cells.scheme.astype(object), "sensor": cells.sensor.astype(object),
        "velocity source": cells.source.astype(object),
        "velocity error RMS (mm/s)": cells.velocity_error_m_per_s * MM,
        "+- (mm/s)": cells.velocity_error_m_per_s_ci * MM,
        "regime misjudged (%)": cells.regime_misjudged * 100, "+- (%)": cells.regime_misjudged_ci * 100,
        "RMS error (mm)": cells.rms_error_m * MM, "+- (mm)": cells.rms_error_m_ci * MM,
        "max error (mm)": cells.max_error_m * MM, "max +- (mm)": cells.max_error_m_ci * MM,
        "RMS / true state": cells.rms_ratio_to_true_state, "ratio +-": cells.rms_ratio_to_true_state_ci,
    })
    if write:
        _write_csv(table, "estimators.csv")
    smc_params = controller_parameters("SMC")
    return EstimatorComparison(table=table, runs=runs, t=ref.t.copy(), reference_velocity=ref.velocity[0].copy(),
                               true_velocity={k: v[0] for k, v in example.items()},
                               feedback_velocity={k: v[1] for k, v in example.items()},
                               presliding_velocity=float(np.max(smc_params.presliding_velocity)),
                               disturbance_std=std, sensor_scales=settings.sensor_scales)


def plot_velocity_estimates(comparison: EstimatorComparison, window: float = 0.12) -> None:
    """The SMC's velocity estimates around the first reference reversal after the transient, one panel per source.

    Each panel shows that run's true velocity, its estimate and (crosses) the
    samples whose regime the estimate misjudges; dotted lines: ``+-v1``.
    """
    t = comparison.t
    ref = comparison.reference_velocity
    start = np.searchsorted(t, transient())
    crossings = np.flatnonzero(np.sign(ref[start:-1]) * np.sign(ref[start + 1:]) < 0) + start
    centre = t[crossings[0]] if crossings.size else t[start] + window
    keep = (t >= centre - window / 2) & (t <= centre + window / 2)
    v1 = comparison.presliding_velocity
    sources = [s for s in VELOCITY_SOURCES if s != "true state"]
    fig, axes = plt.subplots(len(sources), 1, figsize=(8.0, 2.0 + 1.7 * len(sources)), sharex=True, sharey=True)
    for i, (ax, source) in enumerate(zip(axes, sources)):
        truth, estimate = comparison.true_velocity[source][keep], comparison.feedback_velocity[source][keep]
        misjudged = (np.abs(estimate) >= v1) != (np.abs(truth) >= v1)
        ax.plot(t[keep], ref[keep] * MM, color="0.6", lw=0.9, ls="--", label="reference")
        ax.plot(t[keep], truth * MM, color="k", lw=1.1, label="true velocity")
        ax.plot(t[keep], estimate * MM, color=f"C{i}", lw=0.8, label="estimate")
        ax.plot(t[keep][misjudged], estimate[misjudged] * MM, "x", color="C3", ms=4, label="regime misjudged")
        for sign in (-1, 1):
            ax.axhline(sign * v1 * MM, color="0.4", ls=":", lw=0.9)
        ax.set_title(source)
        ax.set_ylabel("velocity (mm/s)")
    axes[0].legend(fontsize=7, loc="upper right", ncol=2)
    axes[-1].set_xlabel(f"time (s); SMC loop, stored sensor, dotted: +-v1 = {v1 * MM:.3g} mm/s")
    fig.tight_layout()
    plotting.show(fig)
