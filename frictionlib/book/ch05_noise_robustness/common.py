"""Chapter 5's loop, settings and batched Monte Carlo, shared by its experiments.

The loop (:class:`NoiseLoop`, built once by :func:`noise_loop` from the book's
configuration and the derived inputs the caller reads from the result store):
the book's plant (``config.setup`` mass, ``config.plant`` surface), the
control period and plant sub-steps of ``config.setup``, the two schemes of the
paper's Table 3 with their tuned parameter sets (chapter 3) -- the
P+feedforward with the GMS identified from the plant (chapter 2) and the
switching SMC -- and the Monte Carlo *pairs*: pair ``i`` follows the filtered
random reference of ``reference_seeds[i]`` (``data/noise_robustness.json``,
generated with ``config.reference``) and draws its input disturbance from
``disturbance_seeds[i]`` and its position noise from ``measurement_seeds[i]``
(``data/noise.json``). The three seed lists are disjoint, so a reference never
shares its random numbers with a disturbance.

The disturbance level (:func:`nominal_control_force`)
-----------------------------------------------------
The paper adds a Gaussian force of "approximately 5% of the average reference
signal". The reference is a position and the disturbance a force, so the
phrase needs a reading. Ours: the standard deviation of the disturbance is
``disturbance_fraction`` (5 %) of the mean absolute *nominal control force*,
the force the references ask of the inverse model,
``u_ff = m*xddot_d + f_GMS(x_d)`` (the P+FF's feedforward), averaged over every
sample of every Monte Carlo reference; in N. One level for the whole chapter
(:attr:`NoiseLoop.disturbance_std`). White at the control rate (one
independent sample per period, held like the control) unless a bandwidth is
given (:func:`frictionlib.disturbances.gaussian_input_disturbance`).

Monte Carlo (:func:`run_blocks`, :func:`paired_ratios`, :func:`summarise`)
--------------------------------------------------------------------------
Every cell of a table (a scheme, a disturbance level and bandwidth, a gain, a
sensor, an estimator) is run once on each pair, with the *same* random numbers
in every cell (common random numbers: a level sweep scales one realisation per
pair). A ratio "disturbed over noise-free" is taken pair by pair, against the
noise-free run on the same reference, and averaged; its 95 % interval is the
Student-t interval of that mean (:mod:`frictionlib.stats`). A whole table is
one batched simulation: the schemes, gains and estimators of its cells run
side by side through the core's :class:`~frictionlib.controllers.StackedController`
and :class:`~frictionlib.estimators.StackedEstimator` (compiled), each behind
a :class:`~frictionlib.controllers.DivergenceGuard` (a run whose error
exceeds ``divergence_limit`` is stopped and counted as diverged; its errors
are +inf).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import stats
from frictionlib.book.loop import TrackingLoop
from frictionlib.book.schemes import labels
from frictionlib.controllers import Controller, DivergenceGuard, PFeedforward, PFeedforwardParams, SlidingMode, SlidingModeParams, StackedController
from frictionlib.disturbances import Measurement, NoiseParams, disturbance_std_from_nominal_force, gaussian_input_disturbance
from frictionlib.estimators import StackedEstimator, StateEstimator
from frictionlib.friction.gms import GMS, GMSParams
from frictionlib.metrics import _window, max_error, rms_error
from frictionlib.params import ParameterSet
from frictionlib.plant import Plant
from frictionlib.references import Reference
from frictionlib.validation import as_finite_array, fraction, instance, nonnegative_int, positive, positive_int, seeds
from frictionlib.book.display import format_float
from frictionlib.simulate import simulate
from frictionlib.units import MM, UM

__all__ = ["SECTION", "SCHEMES", "WHITE", "NoiseExperimentSettings", "NoiseLoop", "check_seeds",
           "noise_loop", "nominal_control_force", "setup_table", "switching_gains", "scaled_smc_parameters",
           "RunBlock", "run_blocks", "regime_misjudgement", "labels", "disturbance_cells", "paired_ratios",
           "summarise"]

#: the chapter's settings file (``data/noise_robustness.json``), read with ``config.section``
SECTION = "noise_robustness"
#: the schemes of the paper's Table 3: tuned parameter key -> label (the paper's row names)
SCHEMES = labels(("P_feedforward", "SMC"))
#: bandwidth of a disturbance white at the control rate
WHITE = np.inf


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
    """How the chapter's experiments are run (``data/noise_robustness.json``).

    reference_seeds : one filtered random reference per Monte Carlo pair (Table 3 runs every pair)
    sweep_pairs : the first pairs that the sweeps and the estimator comparison run on
    bandwidth_levels : levels (multiples of the chosen one) at which the bandwidths are swept
    gain_scales : factors on the SMC's switching gain ``K(v) = Delta_f(v) + m*eta``
        (``f_s``, ``f_p`` and ``eta`` together)
    gain_margin_bandwidth : low-pass cutoff of the gain-margin sweep's disturbance [Hz]
    gain_margin_levels : levels of the gain-margin sweep (multiples of the chosen level)
    sensor_scales : sensors of the estimator comparison, multiples of the stored position
        noise and encoder resolution (0 = exact position); 1 must be among them
    example_pair : the pair whose traces the figures show (one of the sweep pairs)
    barely_changed : an error "barely changes" when its ratio stays within this of 1

    The disturbance levels of the white sweep and the bandwidths are inputs of
    ``data/noise.json`` (``disturbance_level_multipliers``, ``disturbance_bandwidth_sweep``).
    """

    reference_seeds: tuple
    sweep_pairs: int = 10
    bandwidth_levels: tuple = (1.0, 4.0)
    gain_scales: tuple = (1.0, 2.0, 4.0)
    gain_margin_bandwidth: float = 20.0
    gain_margin_levels: tuple = (2.0, 4.0, 8.0, 16.0)
    sensor_scales: tuple = (0.0, 1.0, 10.0)
    example_pair: int = 0
    barely_changed: float = 0.10

    def __post_init__(self):
        refs = seeds("reference_seeds", self.reference_seeds)
        if len(refs) < 2:
            raise ValueError(f"reference_seeds must hold at least 2 seeds for an interval, got {len(refs)}")
        object.__setattr__(self, "reference_seeds", refs)
        n = positive_int("sweep_pairs", self.sweep_pairs)
        if not 2 <= n <= len(refs):
            raise ValueError(f"sweep_pairs must be in [2, {len(refs)}] (the reference seeds), got {n}")
        object.__setattr__(self, "sweep_pairs", n)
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
        example = nonnegative_int("example_pair", self.example_pair)
        if example >= n:
            raise ValueError(f"example_pair must be one of the sweep pairs [0, {n}), got {example}")
        object.__setattr__(self, "example_pair", example)
        object.__setattr__(self, "barely_changed", fraction("barely_changed", self.barely_changed))


# ---------------------------------------------------------------------------------------------
# the loop

@dataclass(frozen=True, eq=False)
class NoiseLoop:
    """The chapter's closed loop and Monte Carlo pairs (build it with :func:`noise_loop`).

    loop : the book's one closed loop (:class:`~frictionlib.book.loop.TrackingLoop`: plant, control
        period, plant steps per period, reference transient, divergence limit)
    references : (P, n) pair ``i``'s reference
    reference_seeds, disturbance_seeds, measurement_seeds : (P,) the seeds of the pairs
    params : ``{"P+FF": PFeedforwardParams, "SMC": SlidingModeParams}`` (the tuned sets)
    friction_estimate : the feedforward's GMS
    noise : the sensor, disturbance and Kalman constants (``data/noise.json``)
    settings : the chapter's settings
    disturbance_std : the chosen level [N]; nominal_force_mean : mean |u_ff| over every reference [N]
    """

    loop: TrackingLoop
    references: Reference
    reference_seeds: tuple
    disturbance_seeds: tuple
    measurement_seeds: tuple
    params: dict
    friction_estimate: GMSParams
    noise: NoiseParams
    settings: NoiseExperimentSettings
    disturbance_std: float
    nominal_force_mean: float

    @property
    def plant(self) -> Plant:
        return self.loop.plant

    @property
    def period(self) -> float:
        return self.loop.period

    @property
    def substeps(self) -> int:
        return self.loop.substeps

    @property
    def transient(self) -> float:
        return self.loop.transient

    @property
    def divergence_limit(self) -> float:
        return self.loop.divergence_limit

    @property
    def n_pairs(self) -> int:
        return len(self.reference_seeds)

    @property
    def n_samples(self) -> int:
        return self.references.n_samples

    def take(self, pairs) -> "NoiseLoop":
        """The same loop on the given pairs only (the chosen level is kept: it is the chapter's)."""
        idx = [int(p) for p in np.atleast_1d(pairs)]
        if not idx or any(not 0 <= p < self.n_pairs for p in idx):
            raise ValueError(f"pairs must be indices in [0, {self.n_pairs}), got {pairs!r}")
        pick = lambda values: tuple(values[p] for p in idx)  # noqa: E731
        return dataclasses.replace(self, references=self.references.take(idx),
                                   reference_seeds=pick(self.reference_seeds),
                                   disturbance_seeds=pick(self.disturbance_seeds),
                                   measurement_seeds=pick(self.measurement_seeds))

    def sweep_loop(self) -> "NoiseLoop":
        """The loop of the sweeps and the estimator comparison: the first ``sweep_pairs`` pairs."""
        return self.take(np.arange(min(self.settings.sweep_pairs, self.n_pairs)))

    def example_loop(self) -> "NoiseLoop":
        """The loop of the figures' traces: the example pair alone."""
        return self.take([self.settings.example_pair])

    def controller(self, scheme: str, params=None) -> Controller:
        """The controller of ``scheme`` ("P+FF" or "SMC"), with its tuned parameters unless ``params`` is given."""
        if scheme not in self.params:
            raise ValueError(f"scheme must be one of {tuple(self.params)}, got {scheme!r}")
        params = self.params[scheme] if params is None else params
        if isinstance(params, PFeedforwardParams):
            return PFeedforward(params, GMS(self.friction_estimate))
        return SlidingMode(instance("params", params, SlidingModeParams))

    def unit_disturbance(self, pairs, bandwidth: float = WHITE) -> np.ndarray:
        """Unit-std disturbance realisations of the given pairs, (len(pairs), n); ``bandwidth`` [Hz] or WHITE."""
        pair_seeds = [self.disturbance_seeds[int(p)] for p in np.atleast_1d(pairs)]
        band = None if np.isinf(bandwidth) else float(bandwidth)
        return gaussian_input_disturbance(1.0, self.n_samples, self.period, pair_seeds, bandwidth=band,
                                          order=self.noise.disturbance_filter_order)


def check_seeds(settings: NoiseExperimentSettings, noise: NoiseParams) -> None:
    """The pairs need a disturbance and a measurement seed per reference, and the three lists must be disjoint."""
    n = len(settings.reference_seeds)
    for name in ("disturbance_seeds", "measurement_seeds"):
        stored = getattr(noise, name)
        if len(stored) < n:
            raise ValueError(f"noise.json holds {len(stored)} {name}; the {n} reference_seeds of "
                             f"{SECTION}.json need one each")
        shared = set(stored) & set(settings.reference_seeds)
        if shared:
            raise ValueError(f"reference_seeds ({SECTION}.json) and {name} (noise.json) must not share seeds "
                             f"(a reference and a disturbance would draw the same random numbers): {sorted(shared)}")


def noise_loop(config, controllers: dict, gms: GMSParams, settings: NoiseExperimentSettings | None = None,
               ) -> NoiseLoop:
    """The chapter's loop from the configuration and the derived inputs.

    config : the book's :class:`~frictionlib.book.config.BookConfig` (setup, plant, reference
        parameters, noise, the chapter's settings section)
    controllers : the tuned parameter sets of chapter 3 (``config.results.tuned_controllers()``);
        the keys of :data:`SCHEMES` are used
    gms : the GMS identified from the plant (``config.results.identified_gms()``)
    settings : default ``config.section("noise_robustness", NoiseExperimentSettings)``
    """
    settings = settings or config.section(SECTION, NoiseExperimentSettings)
    instance("settings", settings, NoiseExperimentSettings)
    instance("gms", gms, GMSParams)
    missing = [key for key in SCHEMES if key not in controllers]
    if missing:
        raise KeyError(f"controllers lacks the parameter set(s) {missing} (the tuned sets of chapter 3)")
    params = {label: controllers[key] for key, label in SCHEMES.items()}
    instance("controllers['P_feedforward']", params["P+FF"], PFeedforwardParams)
    instance("controllers['SMC']", params["SMC"], SlidingModeParams)
    noise = config.noise
    check_seeds(settings, noise)
    n = len(settings.reference_seeds)
    tracking = TrackingLoop.from_config(config, GMS(gms))
    references = tracking.reference(list(settings.reference_seeds))
    loop = NoiseLoop(loop=tracking, references=references,
                     reference_seeds=settings.reference_seeds, disturbance_seeds=noise.disturbance_seeds[:n],
                     measurement_seeds=noise.measurement_seeds[:n], params=params, friction_estimate=gms,
                     noise=noise, settings=settings, disturbance_std=np.nan, nominal_force_mean=np.nan)
    force = nominal_control_force(loop)
    std = float(disturbance_std_from_nominal_force(noise.disturbance_fraction, force.reshape(1, -1))[0])
    return dataclasses.replace(loop, disturbance_std=std, nominal_force_mean=float(np.mean(np.abs(force))))


def nominal_control_force(loop: NoiseLoop) -> np.ndarray:
    """The force the references demand, ``u_ff = m*xddot_d + f_GMS(x_d)`` (the P+FF's feedforward), (P, n) [N]."""
    controller = loop.controller("P+FF")
    controller.reset(loop.n_pairs, loop.references)
    return controller.feedforward.copy()


def _seed_range(values) -> str:
    values = list(values)
    if values == list(range(values[0], values[0] + len(values))):
        return f"{values[0]} to {values[-1]}"
    return ", ".join(map(str, values))


def setup_table(loop: NoiseLoop) -> pd.DataFrame:
    """What the chapter's runs use: the tuned gains, the chosen level, the pairs and their seeds, the sensor."""

    pff, smc, noise = loop.params["P+FF"], loop.params["SMC"], loop.noise
    k_sliding, k_presliding = (float(np.max(k)) for k in switching_gains(smc))

    g = lambda x: format_float(float(np.max(x)))  # noqa: E731  (24950, not 2.495e+04)
    record = (loop.n_samples - 1) * loop.period
    rows = [
        ("P+FF: gains $K_p$, $K_d$", f"{g(pff.proportional_gain)}, {g(pff.derivative_gain)}", "N/m, N s/m"),
        ("SMC: $\\lambda$, $\\eta$", f"{g(smc.bandwidth)}, {g(smc.reaching_rate)}", "1/s, m/s²"),
        ("SMC: $F_s$, $v_1$", f"{g(smc.static_friction)}, {float(np.max(smc.presliding_velocity)) * MM:.3g}",
         "N, mm/s"),
        ("SMC: $K$ in sliding ($f_p + m\\eta$), in presliding ($f_s + m\\eta$)",
         f"{k_sliding:.3g}, {k_presliding:.3g}", "N"),
        ("Monte Carlo pairs: the paper's Table 3, the sweeps",
         f"{loop.n_pairs}, {min(loop.settings.sweep_pairs, loop.n_pairs)}", ""),
        ("reference seeds", _seed_range(loop.reference_seeds), ""),
        ("disturbance seeds", _seed_range(loop.disturbance_seeds), ""),
        ("measurement seeds", _seed_range(loop.measurement_seeds), ""),
        ("record, start left out", f"{record:g}, {loop.transient:g}", "s"),
        ("mean $|u_\\mathrm{ff}|$ over the references", f"{loop.nominal_force_mean:.4g}", "N"),
        (f"disturbance std ({100 * noise.disturbance_fraction:g} % of it)", f"{loop.disturbance_std:.4g}", "N"),
        ("encoder resolution, position noise std",
         f"{noise.encoder_resolution * UM:.3g}, {noise.position_noise_std * UM:.3g}", "µm"),
        ("Kalman filters: unmodelled force std, its correlation time",
         f"{noise.kalman_unmodelled_force_std:g}, {noise.kalman_force_correlation_time:g}", "N, s"),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value", "unit"]).astype(object)


def switching_gains(params: SlidingModeParams) -> tuple[np.ndarray, np.ndarray]:
    """``K`` in sliding (``f_p + m*eta``) and in presliding (``f_s + m*eta``) [N]."""
    eta = params.mass * params.reaching_rate
    return (np.asarray(params.sliding_uncertainty + eta, dtype=float),
            np.asarray(params.presliding_uncertainty + eta, dtype=float))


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


# ---------------------------------------------------------------------------------------------
# batches of runs

@dataclass(eq=False)
class RunBlock:
    """Runs sharing one controller (and estimator) inside a batch.

    controller : for ``len(labels)`` runs (scalar parameters or one row per run)
    labels : one row per run, with at least the column ``pair`` (the Monte Carlo pair it runs on);
        copied into the run table
    disturbance : (len(labels), n) input force [N]
    estimator : a StateEstimator for these runs, or None (the true state)
    """

    controller: Controller
    labels: pd.DataFrame
    disturbance: np.ndarray
    estimator: StateEstimator | None = None

    @property
    def size(self) -> int:
        return len(self.labels)


def run_blocks(loop: NoiseLoop, blocks, measurement: tuple[float, float] | None = None,
               record=()) -> tuple[object, pd.DataFrame]:
    """Simulate every block in ONE batched call; returns the result and one row of measures per run.

    ``measurement`` = (noise_std [m], resolution [m]) applied to every run with its
    pair's measurement seed; None = exact position. ``record``: the arrays to keep
    (:func:`frictionlib.simulate.simulate`). Measures after the transient:
    ``rms_error_m``, ``max_error_m`` (+inf if diverged), ``diverged``; with the
    velocities recorded also ``velocity_error_m_per_s`` (RMS of fed-back minus
    true velocity) and ``regime_misjudged`` (SMC runs; NaN otherwise).
    """

    blocks = list(blocks)
    if not blocks:
        raise ValueError("blocks must not be empty")
    for blk in blocks:
        if blk.disturbance.shape != (blk.size, loop.n_samples):
            raise ValueError(f"a block's disturbance has shape {blk.disturbance.shape}, "
                             f"expected ({blk.size}, {loop.n_samples})")
    sizes = [blk.size for blk in blocks]
    guards = [DivergenceGuard(blk.controller, loop.divergence_limit) for blk in blocks]
    controller = StackedController(guards, sizes)
    estimators = [blk.estimator for blk in blocks]
    if all(e is None for e in estimators):
        estimator = None
    elif any(e is None for e in estimators):
        raise ValueError("either every block has an estimator or none has (the true state needs its own batch)")
    else:
        estimator = StackedEstimator(estimators, sizes)
    labels = pd.concat([blk.labels for blk in blocks], ignore_index=True)
    pairs = labels["pair"].to_numpy(dtype=int)
    sensor = None
    if measurement is not None:
        sensor = Measurement(noise_std=measurement[0], resolution=measurement[1],
                             seed=[loop.measurement_seeds[p] for p in pairs])
    velocities = ("velocity", "feedback_velocity")
    result = simulate(loop.plant, controller, loop.references.take(pairs), substeps=loop.substeps,
                      estimator=estimator, input_disturbance=np.concatenate([b.disturbance for b in blocks]),
                      measurement=sensor, record=tuple(record))
    diverged = np.concatenate([g.diverged for g in guards])
    T, start = result.period, loop.transient
    runs = labels.copy()
    runs["rms_error_m"] = np.where(diverged, np.inf, rms_error(result.error, T, start))
    runs["max_error_m"] = np.where(diverged, np.inf, max_error(result.error, T, start))
    runs["diverged"] = diverged
    if all(name in record for name in velocities):
        runs["velocity_error_m_per_s"] = rms_error(result.feedback_velocity - result.velocity, T, start)
        misjudged = np.full(result.batch, np.nan)
        first = 0
        for blk in blocks:
            params = blk.controller.params
            if isinstance(params, SlidingModeParams):
                rows = slice(first, first + blk.size)
                regime = (result.feedback_velocity[rows] if params.regime_velocity == "measured"
                          else loop.references.take(pairs[rows]).velocity)
                misjudged[rows] = regime_misjudgement(regime, result.velocity[rows], params.presliding_velocity,
                                                      T, start)
            first += blk.size
        runs["regime_misjudged"] = misjudged
    return result, runs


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


def labels(n: int, **columns) -> pd.DataFrame:
    """A label table of ``n`` runs (scalars are repeated); text columns are plain objects."""
    out = pd.DataFrame({name: np.broadcast_to(np.asarray(value), (n,)).copy() for name, value in columns.items()})
    for name in out.columns:
        if not pd.api.types.is_numeric_dtype(out[name].dtype):
            out[name] = out[name].astype(object)
    return out


def disturbance_cells(loop: NoiseLoop, cells, **fixed) -> tuple[np.ndarray, pd.DataFrame]:
    """The runs of a sweep: every ``(level, bandwidth)`` cell on every pair, (R, n) [N], and their labels.

    A cell's disturbance on pair ``i`` is ``level * disturbance_std`` times pair ``i``'s
    unit realisation at that bandwidth, so every cell of one bandwidth scales the same
    realisations (common random numbers); level 0 is the noise-free run. Labels:
    ``fixed`` columns, then ``pair``, ``reference_seed``, ``disturbance_seed``,
    ``level``, ``bandwidth_Hz`` (inf = white) and ``std_N``.
    """
    pairs = np.arange(loop.n_pairs)
    unit: dict[float, np.ndarray] = {}
    parts, rows = [], []
    for level, bandwidth in cells:
        level, bandwidth = float(level), float(bandwidth)
        if level == 0:
            parts.append(np.zeros((loop.n_pairs, loop.n_samples)))
        else:
            if bandwidth not in unit:
                unit[bandwidth] = loop.unit_disturbance(pairs, bandwidth)
            parts.append(level * loop.disturbance_std * unit[bandwidth])
        rows.append(labels(loop.n_pairs, **fixed, pair=pairs, reference_seed=np.array(loop.reference_seeds),
                           disturbance_seed=np.array(loop.disturbance_seeds), level=level, bandwidth_Hz=bandwidth,
                           std_N=level * loop.disturbance_std))
    return np.concatenate(parts), pd.concat(rows, ignore_index=True)


def paired_ratios(runs: pd.DataFrame, group, baseline, measures=("rms", "max")) -> pd.DataFrame:
    """``<measure>_ratio`` of every run: its error over the error of the baseline run on the same pair.

    group : the columns that, with ``pair``, identify a run's baseline (e.g. ``["scheme"]``)
    baseline : boolean mask of the baseline runs (one per group and pair)
    """
    keys = list(group) + ["pair"]
    base = runs[baseline].set_index(keys)
    if not base.index.is_unique:
        raise ValueError(f"need exactly one baseline run per {keys}")
    index = pd.MultiIndex.from_frame(runs[keys])
    out = runs.copy()
    for measure in measures:
        reference = base[f"{measure}_error_m"].reindex(index).to_numpy()
        if np.any(np.isnan(reference)):
            raise ValueError(f"a run has no baseline run on its pair ({keys})")
        out[f"{measure}_ratio"] = out[f"{measure}_error_m"].to_numpy() / reference
    return out


def summarise(runs: pd.DataFrame, by, measures) -> pd.DataFrame:
    """Per group of ``by``: run counts and, for each measure, the mean with its 95 % interval.

    Columns ``<measure>``, ``<measure>_low``, ``<measure>_high`` (:func:`frictionlib.stats.mean_interval`;
    a diverged run makes the mean +inf and the interval NaN), ``n_runs``, ``n_diverged``.
    """
    rows = []
    for key, group in runs.groupby(list(by), sort=False, dropna=False):
        row = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        row["n_runs"] = len(group)
        row["n_diverged"] = int(group["diverged"].sum())
        for m in measures:
            values = group[m].to_numpy(dtype=float)
            if np.all(np.isnan(values)):
                row[m] = row[m + "_low"] = row[m + "_high"] = np.nan
                continue
            mean, half = stats.mean_interval(values)
            row[m], row[m + "_low"], row[m + "_high"] = float(mean), float(mean - half), float(mean + half)
        rows.append(row)
    return pd.DataFrame(rows)

