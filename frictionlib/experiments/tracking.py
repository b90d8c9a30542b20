"""Chapter 3: tuning the controllers, the paper's Figure 7 and Table 2.

The loop is the book's shared setup: a 1 kg mass on the asperity plant
(``data/plant_asperity.json``), a digital controller at ``T = 1 ms`` with a
zero-order hold, the plant integrated with ``substeps`` steps per period
(:func:`frictionlib.simulate.simulate`), the filtered random reference of
``data/reference_random.json``. Errors are measured after the reference's
``transient`` window (:mod:`frictionlib.metrics`).

Tuning (:func:`write_tuned_parameters` writes ``data/controllers_tuned.json``)
------------------------------------------------------------------------------
Objective: the mean, over the first ``n_tuning_seeds`` reference seeds, of
the RMS tracking error. Without noise that error keeps falling as the gains
rise, so "within stability" alone would put the optimum on the stability
boundary, a loop with no robustness at all. A candidate is therefore
*admissible* only with a stated robustness margin:

- with a D term: the sampled linear loop (the mass with only its viscous
  term, the zero-order hold and the plant integrator, :func:`sampled_loop_map`)
  must be stable (:func:`spectral_radius` < 1) with a sensitivity peak
  ``M_s = max |1/(1 + L(e^{jwT}))|`` of at most ``max_sensitivity`` (2), which
  guarantees a gain margin of at least 2 and a phase margin of at least 29 deg
  (:func:`sensitivity_peak`);
- pure P: that linear loop is unstable for every useful gain (the hold's
  phase lag beats the 0.4 N s/m of viscous damping above ~1 kN/m), so the P
  loop stays bounded only through the dry friction and ``M_s`` is undefined.
  Its margin is checked on the plant itself: the simulated loop with the gain
  multiplied by ``gain_margin`` (2) must not diverge on any tuning seed.

A run whose error exceeds ``divergence_limit`` counts as diverged
(:class:`DivergenceGuard`); diverged or inadmissible candidates score +inf.
P and P+FF: ``scipy.optimize.minimize_scalar`` (bounded) over ``log10 Kp``;
PD and PD+FF: Nelder-Mead over ``log10 (Kp, Kd)`` from the critically damped
PD whose double pole sits at the SMC's bandwidth ``lambda0 = 0.2/T``. The
feedforward is the inverse model ``m*xddot_d + f_GMS`` with the GMS identified
from the plant (``data/gms_identified.json``).

SMC variables (:func:`smc_variables`), from the plant's friction experiments
of :mod:`frictionlib.experiments.friction_phenomena`:

- ``v1``: the rule of the v1 chapter, the design law of ``data/v1_law.json``
  evaluated at each reference seed's equivalent sinusoid
  (:func:`frictionlib.uncertainty_band.design_v1`, method ``"rms"``); the
  largest value over the stored seeds, so one ``v1`` covers every run;
- ``F_s``, ``f_p``: over the reference's sliding speeds ``v1 <= |v| <= max|xdot_d|``
  the steady-sliding friction (:func:`~friction_phenomena.steady_sliding`)
  with its junction fluctuation, ``mean +- fluctuation_sigmas*std``, spans an
  interval; ``F_s`` is its centre and ``f_p`` its half-width, so
  ``|f - F_s| <= f_p`` over that range with the smallest ``f_p``;
- ``f_s``: the largest presliding friction, the quasi-static break-away
  capacity of the surface (:func:`~friction_phenomena.break_away_vs_rate`)
  plus the viscous force at ``v1``;
- ``lambda``: the least-error swept value inside the stated range
  ``lambda*T`` in ``[0.1, 0.3]`` (:func:`smc_bandwidth_sweep`,
  :func:`choose_bandwidth`); the error falls as ``lambda`` grows, so this is
  the top of the range, set by the sampling (the continuous-time reaching
  analysis needs ``lambda*T << 1``);
- ``eta``: a small margin, ``reaching_rate`` (default 0.1 m/s^2): ``m*eta`` adds
  0.1 N to the switching gain ``K = Delta_f + m*eta`` (half of ``f_p`` of about
  0.2 N in sliding, 7 % of ``f_s`` in presliding), and a 10 um error
  (``s = lambda*1e-5``) is recovered within ``|s|/eta`` = 30 ms at ``lambda = 300``.

One function per figure or table of the chapter; plot helpers end with
:func:`frictionlib.plotting.show` and return None.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import scipy.optimize
import scipy.stats

from .. import plotting, stability
from ..controllers import (PD, Controller, DivergenceGuard, PDParams, PFeedforward,  # noqa: F401 (moved to core)
                           PFeedforwardParams, SlidingMode, SlidingModeParams, load_parameters)
from ..friction.asperity import PLANT_FILE, AsperityModel, AsperityParams
from ..friction.base import FrictionModel
from ..friction.gms import GMS, GMSParams
from ..identification.gms_fit import IDENTIFIED_FILE
from ..metrics import control_effort, max_error, rms_error, total_variation_rate
from ..params import RESULTS_DIR, data_path
from ..references import CONTROL_PERIOD, FilteredRandomParams, Reference, filtered_random
from ..plant import period_map
from ..simulate import Plant, SimulationResult, simulate
from ..uncertainty_band import V1Law, design_v1
from ..validation import positive, positive_int
from . import friction_phenomena

#: the plant mass of the shared setup [kg]
PLANT_MASS = 1.0
#: plant steps per control period (h = T/10)
SUBSTEPS = 10
REFERENCE_FILE = "reference_random.json"
#: the v1 chapter's design law
V1_LAW_FILE = "v1_law.json"
TUNED_FILE = "controllers_tuned.json"
PAPER_FILE = "paper_results.json"
TABLE_FILE = "table2.csv"
MM = 1e3   # m -> mm for table columns and axis labels
UM = 1e6   # m -> um

#: the schemes of Table 2, in table order (keys of data/controllers_tuned.json)
SCHEMES = ("P", "PD", "P_feedforward", "PD_feedforward", "SMC")
LABELS = {"P": "P", "PD": "PD", "P_feedforward": "P+FF", "PD_feedforward": "PD+FF", "SMC": "SMC"}
#: our scheme -> the row of the paper's Table 2 it reproduces
PAPER_ROWS = {"P": "P", "P_feedforward": "P+FF", "SMC": "SMC"}


@dataclass(frozen=True)
class TuningProtocol:
    """How the controllers are tuned (defaults = the book's protocol; see the module docstring).

    n_tuning_seeds : the first seeds of ``data/reference_random.json`` used by the objective
    gain_margin : factor the pure-P gain must tolerate on the plant (2 = 6 dB)
    max_sensitivity : largest admissible sensitivity peak M_s of the sampled linear PD loop
    frequency_points : frequencies of the M_s evaluation (log-spaced up to the Nyquist frequency)
    divergence_limit : |x - x_d| [m] beyond which a run counts as diverged
    p_gain_bounds : search interval of the pure-P gain Kp [N/m]
    bandwidth0 : lambda0 [1/s] of the Nelder-Mead start ``Kp = m*lambda0^2, Kd = 2*m*lambda0``
    log_gain_tolerance : convergence tolerance on log10 of the gains
    max_evaluations : cap on the Nelder-Mead objective evaluations
    bandwidth_period_products : ``lambda*T`` values of the SMC bandwidth sweep
    bandwidth_period_range : the admissible ``lambda*T`` range (the sampling limit)
    reaching_rate : eta [m/s^2]
    reaching_rates : eta values of the sweep shown in the chapter
    fluctuation_sigmas : junction fluctuation (standard deviations) covered by ``f_p``
    speed_points : steady-sliding speeds per sign over the reference's speed range
    """

    n_tuning_seeds: int = 3
    gain_margin: float = 2.0
    max_sensitivity: float = 2.0
    frequency_points: int = 4000
    divergence_limit: float = 10e-3
    p_gain_bounds: tuple = (1e3, 3e5)
    bandwidth0: float = 200.0
    log_gain_tolerance: float = 0.005
    max_evaluations: int = 120
    bandwidth_period_products: tuple = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0)
    bandwidth_period_range: tuple = (0.1, 0.3)
    reaching_rate: float = 0.1
    reaching_rates: tuple = (0.02, 0.1, 0.5, 2.0, 10.0)
    fluctuation_sigmas: float = 3.0
    speed_points: int = 8

    def __post_init__(self):
        positive_int("n_tuning_seeds", self.n_tuning_seeds)
        if positive("gain_margin", self.gain_margin) < 1:
            raise ValueError(f"gain_margin must be >= 1, got {self.gain_margin}")
        if positive("max_sensitivity", self.max_sensitivity) <= 1:
            raise ValueError(f"max_sensitivity must be > 1, got {self.max_sensitivity}")
        positive_int("frequency_points", self.frequency_points)
        positive("divergence_limit", self.divergence_limit)
        lo, hi = self.p_gain_bounds
        if not 0 < lo < hi:
            raise ValueError(f"p_gain_bounds must satisfy 0 < low < high, got {self.p_gain_bounds}")
        positive("bandwidth0", self.bandwidth0)
        positive("reaching_rate", self.reaching_rate)
        lo, hi = self.bandwidth_period_range
        if not 0 < lo < hi < 2:
            raise ValueError(f"bandwidth_period_range must satisfy 0 < low < high < 2, got "
                             f"{self.bandwidth_period_range}")


# ---------------------------------------------------------------------------
# the loop's parts

def reference_params() -> FilteredRandomParams:
    """The reference parameters and seeds (``data/reference_random.json``)."""
    return FilteredRandomParams.load(REFERENCE_FILE)


def reference(seeds=None) -> Reference:
    """The paper's filtered random reference, one run per seed (default: every stored seed)."""
    return filtered_random(reference_params(), seeds=seeds)


def tuning_seeds(protocol: TuningProtocol | None = None) -> tuple:
    """The seeds the tuning objective averages over: the first ``n_tuning_seeds`` stored seeds."""
    protocol = protocol or TuningProtocol()
    seeds = reference_params().seeds
    if protocol.n_tuning_seeds > len(seeds):
        raise ValueError(f"n_tuning_seeds ({protocol.n_tuning_seeds}) exceeds the {len(seeds)} stored seeds")
    return seeds[:protocol.n_tuning_seeds]


def plant_parameters() -> AsperityParams:
    return AsperityParams.load(PLANT_FILE)


def plant() -> Plant:
    """The book's plant: the 1 kg mass on the asperity-level friction (one surface for every run)."""
    return Plant(PLANT_MASS, AsperityModel.plant())


def identified_gms(name: str = IDENTIFIED_FILE) -> GMS:
    """The feedforward's friction estimate: the GMS identified from the plant (``data/<name>``)."""
    path = data_path(name)
    if not path.exists():
        raise FileNotFoundError(
            f"{path} does not exist: identify the GMS first with "
            "frictionlib.identification.gms_fit.identify_gms_from_plant()")
    return GMS(GMSParams.load(name))


def load_tuned(key: str, name: str = TUNED_FILE):
    """A tuned parameter set of ``data/controllers_tuned.json`` (``P``, ``PD``, ``SMC``, ...)."""
    return load_parameters(key, name=name)


def build_controller(params, friction_estimate: FrictionModel | None = None) -> Controller:
    """The controller for a parameter set (feedforward: with ``friction_estimate``, default the identified GMS)."""
    if isinstance(params, PDParams):
        return PD(params)
    if isinstance(params, PFeedforwardParams):
        return PFeedforward(params, identified_gms() if friction_estimate is None else friction_estimate)
    if isinstance(params, SlidingModeParams):
        return SlidingMode(params)
    raise ValueError(f"params must be PDParams, PFeedforwardParams or SlidingModeParams, got "
                     f"{type(params).__name__}")


def run_guarded(controller: Controller, ref: Reference, limit: float, substeps: int = SUBSTEPS,
                loop_plant: Plant | None = None) -> tuple[SimulationResult, np.ndarray]:
    """Simulate on the plant behind a :class:`DivergenceGuard`; returns (result, diverged (B,))."""
    guard = DivergenceGuard(controller, limit)
    result = simulate(loop_plant or plant(), guard, ref, substeps=substeps)
    return result, guard.diverged.copy()


def error_measures(result: SimulationResult, diverged, transient: float) -> tuple[np.ndarray, np.ndarray]:
    """RMS and max error (B,) [m] after the transient; +inf for diverged runs."""
    rms = rms_error(result.error, result.period, transient)
    mx = max_error(result.error, result.period, transient)
    return np.where(diverged, np.inf, rms), np.where(diverged, np.inf, mx)


# ---------------------------------------------------------------------------
# stability of the sampled linear loop

def _book_loop(**loop) -> dict:
    """The book's linear loop (1 kg, the plant's viscous term, T, SUBSTEPS), overridden by ``loop``."""
    return {"mass": PLANT_MASS, "viscous": plant_parameters().sigma2, "period": CONTROL_PERIOD, "substeps": SUBSTEPS,
            **loop}


def sampled_loop_map(mass: float = PLANT_MASS, viscous: float | None = None, period: float = CONTROL_PERIOD,
                     substeps: int = SUBSTEPS) -> tuple[np.ndarray, np.ndarray]:
    """The plant integrator over one period with only the viscous friction: :func:`frictionlib.plant.period_map`."""
    return period_map(**_book_loop(mass=mass, period=period, substeps=substeps,
                                   **({} if viscous is None else {"viscous": viscous})))


def spectral_radius(proportional_gain, derivative_gain=0.0, **loop) -> np.ndarray:
    """:func:`frictionlib.stability.spectral_radius` on the book's loop."""
    return stability.spectral_radius(proportional_gain, derivative_gain, **_book_loop(**loop))


def sensitivity_peak(proportional_gain, derivative_gain=0.0, frequency_points: int = 4000, **loop) -> np.ndarray:
    """:func:`frictionlib.stability.sensitivity_peak` on the book's loop."""
    return stability.sensitivity_peak(proportional_gain, derivative_gain, frequency_points, **_book_loop(**loop))


def linear_margin_ok(proportional_gain, derivative_gain, max_sensitivity: float,
                     frequency_points: int = 4000) -> np.ndarray:
    """:func:`frictionlib.stability.linear_margin_ok` on the book's loop."""
    return stability.linear_margin_ok(proportional_gain, derivative_gain, max_sensitivity, frequency_points,
                                      **_book_loop())


# ---------------------------------------------------------------------------
# batched evaluation of gain candidates

def _feedback_params(kind: str, kp, kd):
    if kind == "feedback":
        return PDParams(kp, kd)
    if kind == "feedforward":
        return PFeedforwardParams(kp, kd, mass=PLANT_MASS)
    raise ValueError(f"kind must be 'feedback' or 'feedforward', got {kind!r}")


def evaluate_gains(kind: str, proportional_gain, derivative_gain, seeds, protocol: TuningProtocol | None = None,
                   friction_estimate: FrictionModel | None = None, substeps: int = SUBSTEPS) -> dict:
    """RMS and max error of every (gain pair, seed) in ONE batched simulation.

    ``kind``: ``"feedback"`` (P/PD) or ``"feedforward"`` (P/PD + inverse model
    with ``friction_estimate``, default the identified GMS). Gains are 1-D
    arrays of equal length G (or scalars). Returns ``rms``, ``max`` (G, S) [m]
    (+inf where diverged) and ``diverged`` (G, S).
    """
    protocol = protocol or TuningProtocol()
    kp, kd = np.broadcast_arrays(np.atleast_1d(np.asarray(proportional_gain, dtype=float)),
                                 np.atleast_1d(np.asarray(derivative_gain, dtype=float)))
    seeds = tuple(np.atleast_1d(seeds).tolist())
    n_gains, n_seeds = kp.size, len(seeds)
    ref = reference(seeds)
    batch_ref = ref.take(np.tile(np.arange(n_seeds), n_gains))
    params = _feedback_params(kind, np.repeat(kp, n_seeds), np.repeat(kd, n_seeds))
    controller = (PD(params) if kind == "feedback" else
                  PFeedforward(params, identified_gms() if friction_estimate is None else friction_estimate))
    result, diverged = run_guarded(controller, batch_ref, protocol.divergence_limit, substeps)
    rms, mx = error_measures(result, diverged, reference_params().transient)
    shape = (n_gains, n_seeds)
    return {"rms": rms.reshape(shape), "max": mx.reshape(shape), "diverged": diverged.reshape(shape)}


def _mean_or_inf(rms: np.ndarray) -> float:
    return float(np.inf) if not np.all(np.isfinite(rms)) else float(np.mean(rms))


# ---------------------------------------------------------------------------
# tuning

@dataclass(frozen=True)
class TuningResult:
    """Outcome of one gain optimisation.

    params : the tuned parameter set; objective : mean RMS error over the
    tuning seeds at the optimum [m]; evaluations : objective evaluations;
    history : (log10 gains..., objective) per evaluation; method : optimiser.
    """

    key: str
    params: object
    objective: float
    evaluations: int
    method: str
    history: np.ndarray = field(repr=False)


def tune_proportional(kind: str = "feedback", protocol: TuningProtocol | None = None,
                      friction_estimate: FrictionModel | None = None) -> TuningResult:
    """Pure P (``kind="feedback"``) or P + feedforward: bounded scalar search over ``log10 Kp``.

    Each evaluation simulates the gain and ``gain_margin`` times the gain on
    every tuning seed in one batch; +inf if any of those runs diverges.
    """
    protocol = protocol or TuningProtocol()
    seeds = tuning_seeds(protocol)
    history = []

    def objective(log_kp):
        kp = 10.0 ** log_kp
        ev = evaluate_gains(kind, [kp, protocol.gain_margin * kp], 0.0, seeds, protocol, friction_estimate)
        value = np.inf if ev["diverged"].any() else _mean_or_inf(ev["rms"][0])
        history.append((log_kp, value))
        return np.log10(value) if np.isfinite(value) else np.inf

    lo, hi = np.log10(protocol.p_gain_bounds)
    with np.errstate(invalid="ignore"):   # the parabolic step of Brent's method meets inf - inf beyond the margin
        res = scipy.optimize.minimize_scalar(objective, bounds=(lo, hi), method="bounded",
                                             options=dict(xatol=protocol.log_gain_tolerance))
    kp = float(10.0 ** res.x)
    key = "P" if kind == "feedback" else "P_feedforward"
    return TuningResult(key=key, params=_feedback_params(kind, kp, 0.0), objective=float(10.0 ** res.fun),
                        evaluations=int(res.nfev), method="scipy.optimize.minimize_scalar(bounded) over log10 Kp",
                        history=np.array(history))


def pd_start(protocol: TuningProtocol | None = None) -> tuple[float, float]:
    """Critically damped PD with the double pole at ``-lambda0``: ``Kp = m*lambda0^2``, ``Kd = 2*m*lambda0``."""
    lam = (protocol or TuningProtocol()).bandwidth0
    return PLANT_MASS * lam ** 2, 2.0 * PLANT_MASS * lam


def tune_pd(kind: str = "feedback", protocol: TuningProtocol | None = None,
            friction_estimate: FrictionModel | None = None) -> TuningResult:
    """PD or PD + feedforward: Nelder-Mead over ``log10 (Kp, Kd)``; candidates outside the margin score +inf."""
    protocol = protocol or TuningProtocol()
    seeds = tuning_seeds(protocol)
    history = []

    def objective(log_gains):
        kp, kd = 10.0 ** np.asarray(log_gains)
        if not linear_margin_ok(kp, kd, protocol.max_sensitivity, protocol.frequency_points):
            value = np.inf
        else:
            value = _mean_or_inf(evaluate_gains(kind, kp, kd, seeds, protocol, friction_estimate)["rms"])
        history.append((*log_gains, value))
        return np.log10(value) if np.isfinite(value) else np.inf

    x0 = np.log10(pd_start(protocol))
    simplex = np.array([x0, x0 + [0.3, 0.0], x0 + [0.0, 0.3]])
    res = scipy.optimize.minimize(objective, x0, method="Nelder-Mead",
                                  options=dict(initial_simplex=simplex, xatol=protocol.log_gain_tolerance,
                                               fatol=1e-3, maxfev=protocol.max_evaluations))
    kp, kd = (float(g) for g in 10.0 ** res.x)
    key = "PD" if kind == "feedback" else "PD_feedforward"
    return TuningResult(key=key, params=_feedback_params(kind, kp, kd), objective=float(10.0 ** res.fun),
                        evaluations=int(res.nfev), method="scipy.optimize.minimize(Nelder-Mead) over log10 (Kp, Kd)",
                        history=np.array(history))


# ---------------------------------------------------------------------------
# SMC variables from the friction data

@dataclass(frozen=True, eq=False)
class SMCVariables:
    """The SMC's friction estimate and uncertainty band derived from the plant (see the module docstring).

    static_friction F_s, sliding_uncertainty f_p, presliding_uncertainty f_s [N],
    presliding_velocity v1 [m/s]; designed_v1 (S,) the law's v1 per reference
    seed [m/s]; speed_range (v1, max|xdot_d|) [m/s]; steady : the
    steady-sliding experiment over that range; break_away : the break-away
    experiment that gives f_s; envelope_low/high : the steady-sliding envelope
    ``|F| -+ fluctuation_sigmas*std`` per speed [N].
    """

    static_friction: float
    sliding_uncertainty: float
    presliding_uncertainty: float
    presliding_velocity: float
    designed_v1: np.ndarray
    law: V1Law
    speed_range: tuple
    fluctuation_sigmas: float
    steady: friction_phenomena.SteadySliding
    break_away: friction_phenomena.BreakAway
    envelope_low: np.ndarray
    envelope_high: np.ndarray

    def table(self) -> pd.DataFrame:
        """The four variables with how each was obtained (speeds in mm/s)."""
        rows = [
            ("v1", f"v1 law ({self.law.kappa:.4g} f sqrt(A)) at the seeds' equivalent sinusoids, "
                   f"largest of {self.designed_v1.min() * MM:.3g} .. {self.designed_v1.max() * MM:.3g} mm/s",
             self.presliding_velocity * MM, "mm/s"),
            ("sliding speeds", "v1 .. max |xdot_d| over the reference seeds",
             f"{self.speed_range[0] * MM:.3g} .. {self.speed_range[1] * MM:.3g}", "mm/s"),
            ("F_s", "centre of the steady-sliding envelope over those speeds", self.static_friction, "N"),
            ("f_p", f"half-width of that envelope (mean +- {self.fluctuation_sigmas:g} std)",
             self.sliding_uncertainty, "N"),
            ("f_s", "quasi-static break-away capacity + sigma2*v1", self.presliding_uncertainty, "N"),
        ]
        return pd.DataFrame(rows, columns=["variable", "how", "value", "unit"])


def smc_variables(protocol: TuningProtocol | None = None, law_file: str = V1_LAW_FILE) -> SMCVariables:
    """``v1``, ``F_s``, ``f_p``, ``f_s`` from the v1 law and the plant's friction experiments (every stored seed)."""
    protocol = protocol or TuningProtocol()
    params = plant_parameters()
    ref = reference()
    law = V1Law.load(law_file)
    designed = design_v1(law, ref.position, ref.period, ref.velocity, ref.acceleration, method="rms")
    v1 = float(designed.max())
    window = ref.t >= reference_params().transient
    v_max = float(np.abs(ref.velocity[:, window]).max())
    mags = np.geomspace(v1, v_max, protocol.speed_points)
    steady = friction_phenomena.steady_sliding(params, speeds=np.concatenate([-mags[::-1], mags]))
    # fold both signs onto |F| (the model is odd in v), then the envelope with the junction fluctuation
    magnitude = np.abs(steady.force)
    low = magnitude - protocol.fluctuation_sigmas * steady.fluctuation
    high = magnitude + protocol.fluctuation_sigmas * steady.fluctuation
    break_away = friction_phenomena.break_away_vs_rate(params)
    return SMCVariables(static_friction=float(0.5 * (high.max() + low.min())),
                        sliding_uncertainty=float(0.5 * (high.max() - low.min())),
                        presliding_uncertainty=float(break_away.static_force + params.sigma2 * v1),
                        presliding_velocity=v1, designed_v1=designed, law=law, speed_range=(v1, v_max),
                        fluctuation_sigmas=protocol.fluctuation_sigmas, steady=steady, break_away=break_away,
                        envelope_low=low, envelope_high=high)


def smc_params(variables: SMCVariables, bandwidth, reaching_rate, boundary_layer=None) -> SlidingModeParams:
    """The SMC parameter set for the derived friction variables (bandwidth / eta may be (B,) arrays)."""
    return SlidingModeParams(mass=PLANT_MASS, bandwidth=bandwidth, reaching_rate=reaching_rate,
                             static_friction=variables.static_friction,
                             presliding_uncertainty=variables.presliding_uncertainty,
                             sliding_uncertainty=variables.sliding_uncertainty,
                             presliding_velocity=variables.presliding_velocity,
                             boundary_layer=boundary_layer, regime_velocity="measured")


@dataclass(frozen=True)
class SMCSweep:
    """RMS / max error of the SMC over a sweep of one variable (``values``), per tuning seed (G, S) [m]."""

    variable: str
    values: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    fixed: dict
    seeds: tuple

    @property
    def mean_rms(self) -> np.ndarray:
        return self.rms.mean(axis=1)


def _smc_sweep(variables: SMCVariables, name: str, values, fixed: dict, protocol: TuningProtocol) -> SMCSweep:
    seeds = tuning_seeds(protocol)
    values = np.asarray(values, dtype=float)
    n_seeds = len(seeds)
    ref = reference(seeds).take(np.tile(np.arange(n_seeds), values.size))
    kwargs = dict(fixed)
    kwargs[name] = np.repeat(values, n_seeds)
    controller = SlidingMode(smc_params(variables, **kwargs))
    result, diverged = run_guarded(controller, ref, protocol.divergence_limit)
    rms, mx = error_measures(result, diverged, reference_params().transient)
    shape = (values.size, n_seeds)
    return SMCSweep(variable=name, values=values, rms=rms.reshape(shape), max=mx.reshape(shape),
                    fixed=fixed, seeds=seeds)


def smc_bandwidth_sweep(variables: SMCVariables, protocol: TuningProtocol | None = None) -> SMCSweep:
    """SMC error vs ``lambda`` (``lambda*T`` from ``bandwidth_period_products``), ``eta`` fixed; one batch."""
    protocol = protocol or TuningProtocol()
    values = np.asarray(protocol.bandwidth_period_products) / CONTROL_PERIOD
    return _smc_sweep(variables, "bandwidth", values, {"reaching_rate": protocol.reaching_rate}, protocol)


def choose_bandwidth(sweep: SMCSweep, protocol: TuningProtocol | None = None) -> float:
    """The bandwidth of least mean RMS error among the swept values inside ``bandwidth_period_range``."""
    protocol = protocol or TuningProtocol()
    lo, hi = protocol.bandwidth_period_range
    products = sweep.values * CONTROL_PERIOD
    inside = (products >= lo - 1e-12) & (products <= hi + 1e-12)
    if not inside.any():
        raise ValueError("no swept bandwidth lies inside bandwidth_period_range")
    candidates = np.flatnonzero(inside)
    return float(sweep.values[candidates[np.argmin(sweep.mean_rms[candidates])]])


def smc_reaching_rate_sweep(variables: SMCVariables, bandwidth: float,
                            protocol: TuningProtocol | None = None) -> SMCSweep:
    """SMC error vs ``eta`` at the chosen ``lambda``; one batch (shown, the stated eta is kept)."""
    protocol = protocol or TuningProtocol()
    return _smc_sweep(variables, "reaching_rate", protocol.reaching_rates, {"bandwidth": bandwidth}, protocol)


# ---------------------------------------------------------------------------
# writing data/controllers_tuned.json

def _fmt(x: float) -> str:
    return f"{x:.4g}"


def write_tuned_parameters(protocol: TuningProtocol | None = None, name: str = TUNED_FILE,
                           schemes=SCHEMES) -> dict:
    """Tune every scheme (see the module docstring) and write ``data/<name>``; returns {key: TuningResult or params}.

    Takes several minutes (each objective evaluation is a batched 10 s
    simulation of the tuning seeds). ``schemes`` selects what is re-tuned;
    entries not re-tuned are kept from the existing file.
    """
    protocol = protocol or TuningProtocol()
    path = data_path(name)
    entries = json.loads(path.read_text()) if path.exists() else {}
    out = {}
    seeds = tuning_seeds(protocol)
    for key in schemes:
        if key == "P":
            res = tune_proportional("feedback", protocol)
        elif key == "P_feedforward":
            res = tune_proportional("feedforward", protocol)
        elif key == "PD":
            res = tune_pd("feedback", protocol)
        elif key == "PD_feedforward":
            res = tune_pd("feedforward", protocol)
        elif key == "SMC":
            continue
        else:
            raise ValueError(f"unknown scheme {key!r}; known: {SCHEMES}")
        out[key] = res
        kind = "PFeedforward" if isinstance(res.params, PFeedforwardParams) else "PD"
        margin = (f"the loop at {protocol.gain_margin:g} x Kp stays bounded" if res.params.derivative_gain == 0
                  else f"sampled linear loop stable with M_s <= {protocol.max_sensitivity:g}")
        entries[key] = {"type": kind,
                        "description": (f"{LABELS[key]} tuned by {res.method}: mean RMS error "
                                        f"{_fmt(res.objective * MM)} mm over reference seeds {list(seeds)} after "
                                        f"{res.evaluations} evaluations; {margin}"),
                        **res.params.to_dict()}
    if "SMC" in schemes:
        variables = smc_variables(protocol)
        sweep = smc_bandwidth_sweep(variables, protocol)
        bandwidth = choose_bandwidth(sweep, protocol)
        smc = smc_params(variables, bandwidth, protocol.reaching_rate)
        out["SMC"] = smc
        entries["SMC"] = {"type": "SlidingMode",
                          "description": (
                              "switching SMC: v1 from the v1 law (data/v1_law.json) at the reference seeds' "
                              "equivalent sinusoids (largest), "
                              "F_s and f_p the centre and half-width of the steady-sliding envelope over "
                              "v1..max|xdot_d|, f_s the break-away capacity + sigma2*v1, lambda the least-error "
                              f"lambda*T in {list(protocol.bandwidth_period_range)} of the sweep "
                              f"{list(protocol.bandwidth_period_products)}, eta stated; mean RMS error "
                              f"{_fmt(sweep.mean_rms[np.argmin(np.abs(sweep.values - bandwidth))] * MM)} mm over "
                              f"seeds {list(seeds)}"),
                          **smc.to_dict()}
        # chapter 6 starts from the paper's layer: |e| <= Phi/lambda = 0.02 mm
        layer = smc_params(variables, bandwidth, protocol.reaching_rate, boundary_layer=bandwidth * 0.02e-3)
        entries["SMC_boundary_layer"] = {
            "type": "SlidingMode",
            "description": ("the SMC above with sat(s/Phi), Phi = lambda*0.02 mm (the paper's 0.02 mm layer "
                            "read as |e| <= Phi/lambda); a starting value, chapter 6 chooses Phi"),
            **layer.to_dict()}
    header = {"description": (
        f"Tuned controller parameter sets (SI units), written by frictionlib.experiments.tracking."
        f"write_tuned_parameters() on the asperity plant with m = {PLANT_MASS:g} kg, T = {CONTROL_PERIOD:g} s, "
        f"{SUBSTEPS} plant steps per period. Objective: mean RMS error (after the reference transient) over "
        f"the reference seeds {list(seeds)}. Admissible PD gains: the sampled linear loop (mass, viscous term, "
        f"zero-order hold) is stable with a sensitivity peak M_s <= {protocol.max_sensitivity:g}; pure P (whose "
        f"linear loop is unstable): the plant loop at {protocol.gain_margin:g} x Kp does not diverge "
        f"(|e| < {protocol.divergence_limit * MM:g} mm). Load an entry with "
        "frictionlib.controllers.load_parameters(key, name='controllers_tuned.json'). Regenerate: "
        ".venv/bin/python -c 'from frictionlib.experiments import tracking; "
        "tracking.write_tuned_parameters()'")}
    ordered = {**header, **{k: entries[k] for k in (*SCHEMES, "SMC_boundary_layer") if k in entries},
               **{k: v for k, v in entries.items() if k not in header and k not in SCHEMES
                  and k != "SMC_boundary_layer"}}
    path.write_text(json.dumps(ordered, indent=2) + "\n")
    return out


# ---------------------------------------------------------------------------
# chapter figures and tables: the error-vs-gain curves

@dataclass(frozen=True)
class GainSweep:
    """Error-vs-gain lines through the tuned optima (:class:`SweepLine` each), run on the tuning ``seeds``."""

    lines: tuple
    seeds: tuple
    gain_margin: float


@dataclass(frozen=True)
class SweepLine:
    """Errors along one gain line: ``gains[varied] = factor * optimum``.

    key : tuned scheme; varied : "Kp" or "Kd"; factor, kp, kd : (G,);
    rms, max : (G, S) [m], +inf where a run diverged; admissible : (G,) the
    gain-margin test of the tuning; radius : (G,) spectral radius of the
    sampled linear loop at the gains themselves.
    """

    key: str
    varied: str
    factor: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    admissible: np.ndarray
    radius: np.ndarray

    @property
    def mean_rms(self) -> np.ndarray:
        return np.where(np.all(np.isfinite(self.rms), axis=1), self.rms.mean(axis=1), np.inf)

    @property
    def optimum_index(self) -> int:
        return int(np.argmin(np.abs(np.log(self.factor))))


def gain_sweeps(protocol: TuningProtocol | None = None, p_steps=(-4, 3), pd_steps=(-4, 2),
                name: str = TUNED_FILE) -> GainSweep:
    """Error-vs-gain curves through the tuned P, PD and P+FF: ONE batched simulation per controller type.

    Factors are powers ``r**k`` of ``r = sqrt(gain_margin)`` (k in the given
    inclusive ranges), so the pure-P margin run of point ``k`` (the gain times
    ``gain_margin``) is point ``k + 2`` of the same line; the line runs two
    points further up for that. P and P+FF: Kp times the factor; PD: Kp times
    the factor at the tuned Kd, and Kd times the factor at the tuned Kp. The
    feedback lines (P, PD) share one batch, P+FF is the other; every point
    runs the tuning seeds. (PD+FF is not swept: its tuned gains are the PD's,
    where the M_s limit binds, and the limit does not depend on the feedforward.)
    """
    protocol = protocol or TuningProtocol()
    seeds = tuning_seeds(protocol)
    ratio = np.sqrt(protocol.gain_margin)
    k_p = np.arange(p_steps[0], p_steps[1] + 3)          # +2 points for the margin runs of the top points
    k_pd = np.arange(pd_steps[0], pd_steps[1] + 1)
    lines = []
    for kind, keys in (("feedback", ("P", "PD")), ("feedforward", ("P_feedforward",))):
        specs = []
        for key in keys:
            opt = load_tuned(key, name)
            kp0, kd0 = opt.proportional_gain, opt.derivative_gain
            if kd0 == 0:
                f = ratio ** k_p.astype(float)
                specs.append((key, "Kp", f, f * kp0, np.zeros_like(f)))
            else:
                f = ratio ** k_pd.astype(float)
                specs.append((key, "Kp", f, f * kp0, np.full_like(f, kd0)))
                specs.append((key, "Kd", f, np.full_like(f, kp0), f * kd0))
        ev = evaluate_gains(kind, np.concatenate([sp[3] for sp in specs]), np.concatenate([sp[4] for sp in specs]),
                            seeds, protocol)
        start = 0
        for key, varied, factor, kp, kd in specs:
            rows = slice(start, start + factor.size)
            start += factor.size
            diverged = ev["diverged"][rows].any(axis=1)
            rms, mx = ev["rms"][rows], ev["max"][rows]
            if kd.max() == 0:
                # point k is admissible if neither it nor point k+2 (gain_margin x the gain) diverged
                admissible = ~diverged[:-2] & ~diverged[2:]
                factor, kp, kd, rms, mx = factor[:-2], kp[:-2], kd[:-2], rms[:-2], mx[:-2]
            else:
                admissible = (linear_margin_ok(kp, kd, protocol.max_sensitivity, protocol.frequency_points)
                              & ~diverged)
            lines.append(SweepLine(key=key, varied=varied, factor=factor, kp=kp, kd=kd, rms=rms, max=mx,
                                   admissible=admissible, radius=spectral_radius(kp, kd)))
    return GainSweep(lines=tuple(lines), seeds=seeds, gain_margin=protocol.gain_margin)


def sweep_table(sweep: GainSweep) -> pd.DataFrame:
    """Per sweep line: the tuned gains, their error, and the best admissible point of the line (its factor)."""
    rows = []
    for line in sweep.lines:
        i0 = line.optimum_index
        mean = line.mean_rms
        ok = np.flatnonzero(line.admissible & np.isfinite(mean))
        best = ok[np.argmin(mean[ok])] if ok.size else i0
        first_bad = line.factor[(~line.admissible) & (line.factor > 1)]
        rows.append({"scheme": LABELS[line.key], "varied": line.varied, "Kp (N/m)": line.kp[i0],
                     "Kd (N s/m)": line.kd[i0], "RMS at optimum (mm)": mean[i0] * MM,
                     "best admissible factor": line.factor[best],
                     "first inadmissible factor above": first_bad.min() if first_bad.size else np.nan,
                     "spectral radius at optimum": line.radius[i0]})
    return pd.DataFrame(rows)


def plot_gain_sweeps(sweep: GainSweep) -> None:
    """Mean RMS error vs gain factor per line: admissible points filled, outside the margin hollow, diverged x (top)."""
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    keys = [k for k in SCHEMES if any(line.key == k for line in sweep.lines)]
    fig, axes = plt.subplots(1, len(keys), figsize=(3.0 * len(keys), 3.6), squeeze=False)
    axes = axes[0]
    for ax, key in zip(axes, keys):
        lines = [line for line in sweep.lines if line.key == key]
        top = max(np.max(line.mean_rms[np.isfinite(line.mean_rms)]) for line in lines) * MM * 1.5
        handles = []
        for line, color in zip(lines, ("C0", "C1")):
            mean = line.mean_rms * MM
            finite = np.isfinite(mean)
            ax.plot(line.factor[finite], mean[finite], "-", color=color, lw=1.0, label=f"{line.varied} x factor")
            handles.append(Line2D([], [], color=color, lw=1.0, label=f"{line.varied} x factor"))
            ok = finite & line.admissible
            ax.plot(line.factor[ok], mean[ok], "o", color=color, ms=4, label=f"_{line.varied} admissible")
            out = finite & ~line.admissible
            ax.plot(line.factor[out], mean[out], "o", mfc="none", color=color, ms=5,
                    label=f"_{line.varied} outside the margin")
            if np.any(~finite):
                ax.plot(line.factor[~finite], np.full((~finite).sum(), top), "x", color=color, ms=6,
                        label=f"_{line.varied} diverged")
        ax.axvline(1.0, color="k", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_major_locator(FixedLocator([0.25, 0.5, 1.0, 2.0]))
        ax.xaxis.set_minor_locator(NullLocator())
        ax.xaxis.set_major_formatter(ScalarFormatter())
        i0 = lines[0].optimum_index
        ax.set_title(f"{LABELS[key]}: Kp = {lines[0].kp[i0]:.3g} N/m"
                     + (f", Kd = {lines[0].kd[i0]:.3g} N s/m" if lines[0].kd[i0] > 0 else ""), fontsize=8)
        ax.set_xlabel("gain / tuned gain")
        handles += [Line2D([], [], ls="none", marker="o", color="0.3", ms=4, label="admissible"),
                    Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", ms=5, label="outside the margin"),
                    Line2D([], [], ls="none", marker="x", color="0.3", ms=6, label="diverged (drawn at top)")]
        ax.legend(handles=handles, fontsize=6.5)
    axes[0].set_ylabel("mean RMS error over the tuning seeds (mm)")
    fig.tight_layout()
    plotting.show(fig)


def plot_smc_sweeps(tuning: "SMCTuning") -> None:
    """SMC mean RMS / max error vs lambda*T and vs eta; the chosen values marked, the lambda*T range shaded."""
    bandwidth, reaching = tuning.bandwidth, tuning.reaching
    chosen_bandwidth, chosen_rate, bandwidth_range = tuning.chosen_bandwidth, tuning.chosen_rate, tuning.bandwidth_range
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.0, 3.4))
    lt = bandwidth.values * CONTROL_PERIOD
    ax1.axvspan(*bandwidth_range, color="0.9", label="lambda*T range")
    ax1.loglog(lt, bandwidth.mean_rms * MM, "o-", color="C0", ms=4, label="RMS")
    ax1.loglog(lt, bandwidth.max.mean(axis=1) * MM, "s--", color="C3", ms=4, label="max")
    ax1.axvline(chosen_bandwidth * CONTROL_PERIOD, color="k", ls=":", lw=0.8)
    ax1.set_xlabel("lambda*T")
    ax1.set_ylabel("error, mean over seeds (mm)")
    ax1.set_title(f"SMC vs lambda (eta = {bandwidth.fixed['reaching_rate']:g} m/s^2)")
    ax1.legend()
    ax2.loglog(reaching.values, reaching.mean_rms * MM, "o-", color="C0", ms=4, label="RMS")
    ax2.loglog(reaching.values, reaching.max.mean(axis=1) * MM, "s--", color="C3", ms=4, label="max")
    ax2.axvline(chosen_rate, color="k", ls=":", lw=0.8)
    ax2.set_xlabel("eta (m/s^2)")
    ax2.set_title(f"SMC vs eta (lambda = {chosen_bandwidth:g} 1/s)")
    ax2.legend()
    fig.tight_layout()
    plotting.show(fig)


def plot_smc_variables(variables: SMCVariables) -> None:
    """Steady-sliding friction with its fluctuation envelope, the estimate F_s +- f_p and f_s, band |v| < v1."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    st = variables.steady
    pos = st.speed > 0
    v = st.speed[pos] * MM
    order = np.argsort(v)
    ax.semilogx(v[order], np.abs(st.force[pos])[order], "o-", color="k", ms=3, label="steady sliding |F| (v > 0)")
    neg = st.speed < 0
    ax.semilogx(-st.speed[neg] * MM, np.abs(st.force[neg]), "s", color="0.4", ms=3, mfc="none",
                label="steady sliding |F| (v < 0)")
    ax.fill_between(v[order], variables.envelope_low[pos][order], variables.envelope_high[pos][order],
                    color="C0", alpha=0.25, label=f"+-{variables.fluctuation_sigmas:g} std (junction noise)")
    lo_v, hi_v = variables.speed_range
    F, fp, fs = variables.static_friction, variables.sliding_uncertainty, variables.presliding_uncertainty
    ax.plot([lo_v * MM, hi_v * MM], [F, F], color="C3", lw=1.5, label=f"F_s = {F:.3g} N")
    ax.plot([lo_v * MM, hi_v * MM], [F - fp, F - fp], color="C3", ls="--", lw=1.0,
            label=f"F_s +- f_p, f_p = {fp:.3g} N")
    ax.plot([lo_v * MM, hi_v * MM], [F + fp, F + fp], color="C3", ls="--", lw=1.0, label="_upper")
    ax.axvline(variables.presliding_velocity * MM, color="C2", ls=":", lw=1.2,
               label=f"v1 = {variables.presliding_velocity * MM:.3g} mm/s")
    ax.axhline(fs, color="C1", ls="-.", lw=1.0, label=f"f_s = {fs:.3g} N")
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    ax.xaxis.set_major_locator(FixedLocator([2.0, 5.0, 10.0, 20.0, 30.0]))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.set_ylim(0.8, 1.6)
    ax.set_xlabel("sliding speed |v| (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.set_title("SMC variables from the plant's friction")
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    plotting.show(fig)


# ---------------------------------------------------------------------------
# the comparison: Figure 7 and Table 2

@dataclass(frozen=True, eq=False)
class SchemeComparison:
    """Every scheme on every reference seed (one batched simulation per scheme).

    schemes : keys in table order; seeds; substeps; transient [s];
    rms, max : (n_schemes, S) tracking error after the transient [m];
    control_rms [N], control_tv [N/s] : (n_schemes, S);
    t (n,), reference (n,) and errors (n_schemes, n) of ``figure_seed`` for Figure 7;
    diverged : (n_schemes, S); smc_band : :func:`band_statistics` of the SMC runs (None without SMC).
    """

    schemes: tuple
    seeds: tuple
    substeps: int
    transient: float
    rms: np.ndarray
    max: np.ndarray
    control_rms: np.ndarray
    control_tv: np.ndarray
    diverged: np.ndarray
    figure_seed: int
    t: np.ndarray
    reference: np.ndarray
    errors: np.ndarray
    smc_band: pd.DataFrame | None = None


def compare_schemes(substeps: int = SUBSTEPS, schemes=SCHEMES, name: str = TUNED_FILE,
                    protocol: TuningProtocol | None = None) -> SchemeComparison:
    """Run each tuned scheme (``data/<name>``) on all reference seeds; keep seed 0's traces for Figure 7."""
    protocol = protocol or TuningProtocol()
    seeds = reference_params().seeds
    ref = reference(seeds)
    transient = reference_params().transient
    T = ref.period
    out = {k: [] for k in ("rms", "max", "control_rms", "control_tv", "diverged", "errors")}
    smc_band = None
    for key in schemes:
        params = load_tuned(key, name)
        result, diverged = run_guarded(build_controller(params), ref, protocol.divergence_limit, substeps)
        if isinstance(params, SlidingModeParams):
            smc_band = band_statistics(params, result.friction, result.feedback_velocity,
                                       int(np.ceil(transient / T - 1e-9)))
        rms, mx = error_measures(result, diverged, transient)
        out["rms"].append(rms)
        out["max"].append(mx)
        out["control_rms"].append(control_effort(result.control, T, transient))
        out["control_tv"].append(total_variation_rate(result.control, T, transient))
        out["diverged"].append(diverged)
        out["errors"].append(result.error[0])
    return SchemeComparison(schemes=tuple(schemes), seeds=tuple(seeds), substeps=int(substeps),
                            transient=transient, figure_seed=int(seeds[0]), t=ref.t, reference=ref.position[0],
                            smc_band=smc_band, **{k: np.array(v) for k, v in out.items()})


def paper_results(name: str = PAPER_FILE) -> dict:
    """The paper's published numbers (``data/paper_results.json``)."""
    with open(data_path(name)) as fh:
        return json.load(fh)


def _ci_half_width(samples: np.ndarray, level: float = 0.95) -> np.ndarray:
    """Half-width of the t-interval of the mean over the last axis."""
    n = samples.shape[-1]
    return scipy.stats.t.ppf(0.5 + level / 2, n - 1) * samples.std(axis=-1, ddof=1) / np.sqrt(n)


def table2(comparison: SchemeComparison, write: bool = True, name: str = TABLE_FILE) -> pd.DataFrame:
    """The paper's Table 2, ours beside theirs: RMS and max error (mm) and the ratios to the SMC.

    Ours: mean over the reference seeds with the 95 % t-interval half-width
    of the mean (columns ``... CI``); the ratios are per-seed ratios (same
    reference for both schemes) averaged over the seeds. The paper's columns
    come from ``data/paper_results.json``. Written to ``data/results/<name>``.
    """
    paper = paper_results()["table2"]
    schemes = list(comparison.schemes)
    smc = schemes.index("SMC")
    rms, mx = comparison.rms * MM, comparison.max * MM
    rows = []
    for i, key in enumerate(schemes):
        ratio_rms, ratio_max = rms[i] / rms[smc], mx[i] / mx[smc]
        row = {"scheme": LABELS[key], "RMS (mm)": rms[i].mean(), "RMS CI (mm)": _ci_half_width(rms[i]),
               "max (mm)": mx[i].mean(), "max CI (mm)": _ci_half_width(mx[i]),
               "RMS / SMC": ratio_rms.mean(), "RMS / SMC CI": _ci_half_width(ratio_rms),
               "max / SMC": ratio_max.mean()}
        p = paper.get(PAPER_ROWS.get(key, ""), None)
        psmc = paper["SMC"]
        row.update({"paper RMS (mm)": p["rms_error_mm"] if p else np.nan,
                    "paper max (mm)": p["max_error_mm"] if p else np.nan,
                    "paper RMS / SMC": p["rms_error_mm"] / psmc["rms_error_mm"] if p else np.nan,
                    "paper max / SMC": p["max_error_mm"] / psmc["max_error_mm"] if p else np.nan})
        rows.append(row)
    df = pd.DataFrame(rows)
    if write:
        RESULTS_DIR.mkdir(parents=True, exist_ok=True)
        out = df.copy()
        out.insert(1, "seeds", len(comparison.seeds))
        out.insert(2, "substeps", comparison.substeps)
        out.to_csv(RESULTS_DIR / name, index=False, float_format="%.6g")
    return df


#: significant figures of the printed Table 2 (the seed spread is 1-10 % of the means)
TABLE_SIG_FIGS = 2
#: the paper prints three significant figures
PAPER_SIG_FIGS = 3


def format_table2(table: pd.DataFrame, sig: int = TABLE_SIG_FIGS, paper_sig: int = PAPER_SIG_FIGS) -> pd.DataFrame:
    """Table 2 for display: our columns to ``sig`` significant figures, the paper's to ``paper_sig``."""
    from ..display import round_sig

    out = table.copy()
    for col in out.columns:
        if pd.api.types.is_float_dtype(out[col].dtype):
            out[col] = round_sig(out[col].to_numpy(), paper_sig if col.startswith("paper") else sig)
    return out


def step_size_check(coarse: SchemeComparison, fine: SchemeComparison, sig: int = TABLE_SIG_FIGS) -> pd.DataFrame:
    """Table 2's mean RMS and max error at two plant steps, as printed (``sig`` figures), and their change.

    ``within printed precision`` is True where the change is smaller than one
    unit of the last printed digit of the coarse value; ``relative change``
    is the unrounded ``(fine - coarse)/coarse``.
    """
    from ..display import round_sig

    if coarse.schemes != fine.schemes or coarse.seeds != fine.seeds:
        raise ValueError("the two comparisons must hold the same schemes and seeds")
    rows = []
    for i, key in enumerate(coarse.schemes):
        for measure in ("rms", "max"):
            a = getattr(coarse, measure)[i].mean() * MM
            b = getattr(fine, measure)[i].mean() * MM
            unit = 10.0 ** (np.floor(np.log10(abs(a))) - sig + 1)
            rows.append({"scheme": LABELS[key], "measure": f"{measure} (mm)",
                         f"substeps {coarse.substeps}": round_sig(a, sig),
                         f"substeps {fine.substeps}": round_sig(b, sig),
                         "printed unit (mm)": unit, "relative change": (b - a) / a,
                         "within printed precision": bool(abs(b - a) < unit)})
    return pd.DataFrame(rows)


def control_table(comparison: SchemeComparison) -> pd.DataFrame:
    """Control effort and chattering per scheme (means over the seeds): RMS force and total variation rate."""
    return pd.DataFrame({"scheme": [LABELS[k] for k in comparison.schemes],
                         "control RMS (N)": comparison.control_rms.mean(axis=1),
                         "control total variation (kN/s)": comparison.control_tv.mean(axis=1) / 1e3})


def plot_figure7(comparison: SchemeComparison) -> None:
    """The paper's Figure 7: the reference (top left) and the error of each scheme, first seed."""
    fig, axes = plt.subplots(3, 2, figsize=(8.0, 7.0), sharex=True)
    axes = axes.ravel()
    t = comparison.t
    axes[0].plot(t, comparison.reference * MM, color="k", lw=0.8)
    axes[0].set_title(f"reference, seed {comparison.figure_seed}")
    axes[0].set_ylabel("x_d (mm)")
    order = [k for k in comparison.schemes]
    for ax, key in zip(axes[1:], order):
        i = comparison.schemes.index(key)
        ax.plot(t, comparison.errors[i] * UM, lw=0.6, color="C0")
        ax.axvline(comparison.transient, color="k", ls=":", lw=0.8)
        ax.set_title(f"{LABELS[key]}: RMS {comparison.rms[i, 0] * MM:.3g} mm, max {comparison.max[i, 0] * MM:.3g} mm",
                     fontsize=8)
        ax.set_ylabel("error x - x_d (um)")
    for ax in axes[len(order) + 1:]:
        ax.set_visible(False)
    for ax in axes[-2:]:
        ax.set_xlabel("time (s)")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# is the feedforward really used? is the plant inside the SMC's band?

@dataclass(frozen=True)
class FeedforwardCheck:
    """PD+FF with three friction estimates on the same seeds: RMS / max error (E, S) [m]."""

    estimates: tuple
    seeds: tuple
    gains: tuple
    rms: np.ndarray
    max: np.ndarray

    def table(self) -> pd.DataFrame:
        base = self.estimates.index("identified GMS")
        return pd.DataFrame({"friction estimate": list(self.estimates),
                             "RMS (mm)": self.rms.mean(axis=1) * MM, "max (mm)": self.max.mean(axis=1) * MM,
                             "RMS / identified GMS": self.rms.mean(axis=1) / self.rms[base].mean()})


def feedforward_check(key: str = "PD_feedforward", seeds=None, name: str = TUNED_FILE,
                      protocol: TuningProtocol | None = None) -> FeedforwardCheck:
    """The tuned feedforward gains with the plant's own model, the identified GMS, and no friction estimate.

    The plant's own model as the estimate (the asperity model with the
    plant's seed, no mismatch) must track far better than the identified GMS
    if the feedforward is really used. One batched simulation per estimate.
    """
    protocol = protocol or TuningProtocol()
    seeds = tuning_seeds(protocol) if seeds is None else tuple(np.atleast_1d(seeds).tolist())
    params = load_tuned(key, name)
    if not isinstance(params, PFeedforwardParams):
        raise ValueError(f"{key} is not a feedforward parameter set")
    ref = reference(seeds)
    estimates = {"plant's own model": AsperityModel.plant(), "identified GMS": identified_gms(),
                 "none (inertia only)": None}
    rms, mx = [], []
    for estimate in estimates.values():
        result, diverged = run_guarded(PFeedforward(params, estimate), ref, protocol.divergence_limit)
        r, m = error_measures(result, diverged, reference_params().transient)
        rms.append(r)
        mx.append(m)
    return FeedforwardCheck(estimates=tuple(estimates), seeds=seeds,
                            gains=(params.proportional_gain, params.derivative_gain),
                            rms=np.array(rms), max=np.array(mx))


def band_statistics(params: SlidingModeParams, friction, velocity, transient_samples: int = 0) -> pd.DataFrame:
    """How often the plant's friction leaves the SMC's assumed band ``|f - f_hat(v)| <= Delta_f(v)``.

    ``friction``, ``velocity``: (B, n) plant friction and the velocity the
    controller used, at the control instants; the first ``transient_samples``
    are left out. One row per regime (presliding ``|v| < v1``, sliding):
    share of samples in the regime, share of them outside the band, and the
    largest excess ``|f - f_hat| - Delta_f`` [N].
    """
    f = np.asarray(friction, dtype=float)[:, transient_samples:]
    v = np.asarray(velocity, dtype=float)[:, transient_samples:]
    sliding = np.abs(v) >= params.presliding_velocity
    estimate = np.where(sliding, params.static_friction * np.sign(v), 0.0)
    band = np.where(sliding, params.sliding_uncertainty, params.presliding_uncertainty)
    excess = np.abs(f - estimate) - band
    rows = []
    for name, mask in (("presliding |v| < v1", ~sliding), ("sliding |v| >= v1", sliding)):
        n = mask.sum()
        rows.append({"regime": name, "share of time": n / mask.size,
                     "outside the band": (excess[mask] > 0).sum() / n if n else np.nan,
                     "largest excess (N)": excess[mask].max() if n else np.nan})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------
# small tables for the chapter

def pure_p_linear_stability(proportional_gains=(100.0, 300.0, 1e3, 3e3, 1e4, 3e4, 1e5)) -> pd.DataFrame:
    """The sampled linear P loop (mass + 0.4 N s/m, zero-order hold): spectral radius and growth rate per gain.

    ``growth rate = ln(radius)/T`` [1/s]: > 0 means an oscillation that grows
    as ``exp(rate*t)`` until the dry friction limits it.
    """
    kp = np.asarray(proportional_gains, dtype=float)
    radius = spectral_radius(kp, 0.0)
    return pd.DataFrame({"Kp (N/m)": kp, "spectral radius": radius,
                         "growth rate (1/s)": np.log(radius) / CONTROL_PERIOD,
                         "natural frequency (Hz)": np.sqrt(kp / PLANT_MASS) / (2 * np.pi)})


def tuned_parameter_table(name: str = TUNED_FILE, protocol: TuningProtocol | None = None) -> pd.DataFrame:
    """The tuned sets of ``data/<name>`` side by side, with the linear loop's spectral radius and M_s."""
    protocol = protocol or TuningProtocol()
    rows = []
    for key in SCHEMES:
        p = load_tuned(key, name)
        row = {"scheme": LABELS[key]}
        if isinstance(p, SlidingModeParams):
            row.update({"lambda (1/s)": p.bandwidth, "lambda*T": p.bandwidth * CONTROL_PERIOD,
                        "eta (m/s^2)": p.reaching_rate})
        else:
            radius = float(spectral_radius(p.proportional_gain, p.derivative_gain))
            row.update({"Kp (N/m)": p.proportional_gain, "Kd (N s/m)": p.derivative_gain,
                        "spectral radius": radius,
                        "M_s": (float(sensitivity_peak(p.proportional_gain, p.derivative_gain,
                                                       protocol.frequency_points))
                                if radius < 1 else np.nan)})
        rows.append(row)
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class SMCTuning:
    """The SMC's bandwidth and reaching-rate sweeps and the chosen values."""

    variables: SMCVariables
    bandwidth: SMCSweep
    reaching: SMCSweep
    chosen_bandwidth: float
    chosen_rate: float
    bandwidth_range: tuple


def smc_tuning(variables: SMCVariables, protocol: TuningProtocol | None = None) -> SMCTuning:
    """The lambda sweep (and the choice it gives) and the eta sweep at that lambda: two batched calls."""
    protocol = protocol or TuningProtocol()
    bandwidth = smc_bandwidth_sweep(variables, protocol)
    chosen = choose_bandwidth(bandwidth, protocol)
    reaching = smc_reaching_rate_sweep(variables, chosen, protocol)
    return SMCTuning(variables=variables, bandwidth=bandwidth, reaching=reaching, chosen_bandwidth=chosen,
                     chosen_rate=protocol.reaching_rate, bandwidth_range=protocol.bandwidth_period_range)


def smc_sweep_table(tuning: SMCTuning) -> pd.DataFrame:
    """Mean RMS and max error (mm) of the two SMC sweeps."""
    rows = []
    for sweep, name in ((tuning.bandwidth, "lambda*T"), (tuning.reaching, "eta (m/s^2)")):
        values = sweep.values * CONTROL_PERIOD if sweep.variable == "bandwidth" else sweep.values
        for v, r, m in zip(values, sweep.mean_rms, sweep.max.mean(axis=1)):
            rows.append({"swept": name, "value": v, "RMS (mm)": r * MM, "max (mm)": m * MM})
    return pd.DataFrame(rows)
