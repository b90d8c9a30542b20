"""Tuning the controllers of chapter 3 (the pipeline step ``tuning``).

Objective: the mean, over the first ``n_tuning_seeds`` design references, of
the RMS tracking error after the transient. Without noise that error keeps
falling as the gains rise, so "within stability" alone would put the optimum
on the stability boundary, a loop with no robustness at all. A candidate is
therefore *admissible* only with a stated robustness margin:

- with a D term: the sampled linear loop (the mass with only its viscous
  term, the zero-order hold and the plant integrator,
  :mod:`frictionlib.stability`) must be stable with a sensitivity peak
  ``M_s = max |1/(1 + L(e^{jwT}))|`` of at most ``max_sensitivity`` (2), which
  guarantees a gain margin of at least 2 and a phase margin of at least 29 deg;
- pure P: that linear loop is unstable for every useful gain (the hold's
  phase lag beats the viscous damping above ~1 kN/m), so the P loop stays
  bounded only through the dry friction and ``M_s`` is undefined. Its margin
  is checked on the plant itself: the loop with the gain multiplied by
  ``gain_margin`` (2) must not diverge on any tuning seed; the two gains run
  in the same batch.

Diverged or inadmissible candidates score +inf. P and P+FF:
``scipy.optimize.minimize_scalar`` (bounded) over ``log10 Kp``; PD and PD+FF:
Nelder-Mead over ``log10 (Kp, Kd)`` from the critically damped PD whose
double pole sits at ``bandwidth0``. The SMC: ``lambda`` from a sweep of
``lambda*T`` (:func:`.smc_design.choose_bandwidth`), ``eta`` stated, and a
sweep of ``eta`` to show what it does. The five searches are independent, so
they run side by side (:func:`frictionlib.lockstep.run_lockstep`): every
round of evaluations is one batched simulation. Afterwards the error along
lines through each tuned optimum (:func:`gain_lines`) is one more batch.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.optimize

from frictionlib import stability
from frictionlib.controllers import PD, Controller, PDParams, PFeedforward, PFeedforwardParams, SlidingMode, StackedController
from frictionlib.controllers.stacked import run_bounds
from frictionlib.params import ParameterSet
from frictionlib.validation import positive, positive_int
from frictionlib.book.loop import SETTINGS, TrackingLoop
from frictionlib.book.schemes import label
from frictionlib.book.ch03_smc_tuning.smc_design import SMCVariables, choose_bandwidth
from frictionlib.lockstep import run_lockstep

__all__ = ["GAIN_SCHEMES", "ADMISSIBLE", "MARGIN_DIVERGED", "DIVERGED", "OUTSIDE_MARGIN", "TuningProtocol",
           "Evaluation", "CandidateRuns", "phase_margin_bound", "TuningResult", "tune_proportional",
           "pd_start", "tune_pd", "SMCSweep", "SMCTuning", "tune_smc", "tune_all", "gain_lines",
           "trace_table", "smc_sweep_table", "tuned_entries"]

#: the scheme keys of the gain searches and the kind of loop each tunes
GAIN_SCHEMES = {"P": "feedback", "P_feedforward": "feedforward", "PD": "feedback", "PD_feedforward": "feedforward"}
#: status words of the tuning trace
ADMISSIBLE, MARGIN_DIVERGED, DIVERGED, OUTSIDE_MARGIN = ("admissible", "margin run diverged", "diverged",
                                                         "outside the margin")


def _pair(name: str, value, integer: bool = False) -> tuple:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if integer:
        return int(lo), int(hi)
    return float(lo), float(hi)


@dataclass(frozen=True)
class TuningProtocol(ParameterSet):
    """How the controllers are tuned (``data/tracking.json``, entry ``tuning``; see the module docstring).

    n_tuning_seeds : the first design seeds the objective averages over
    gain_margin : factor the pure-P gain must tolerate on the plant (2 = 6 dB)
    max_sensitivity : largest admissible sensitivity peak M_s of the sampled linear PD loop
    frequency_points : frequencies of the M_s evaluation (log-spaced up to the Nyquist frequency)
    p_gain_bounds : search interval of the pure-P gain Kp [N/m]
    bandwidth0 : lambda0 [1/s] of the Nelder-Mead start ``Kp = m*lambda0^2, Kd = 2*m*lambda0``
    log_gain_tolerance : convergence tolerance on log10 of the gains
    max_evaluations : cap on the Nelder-Mead objective evaluations
    bandwidth_period_products : ``lambda*T`` values of the SMC bandwidth sweep
    bandwidth_period_range : the admissible ``lambda*T`` range (the sampling limit)
    reaching_rate : eta [m/s^2]; reaching_rates : eta values of the sweep shown
    fluctuation_sigmas : junction fluctuation (standard deviations) covered by ``f_p``
    speed_points : steady-sliding speeds per sign over the reference's speed range
    p_line_steps, pd_line_steps : the error lines through the optimum run over
        ``sqrt(gain_margin)**k`` times the tuned gain, k in these inclusive ranges
    layer_error_bound : the starting boundary layer ``Phi = lambda*layer_error_bound`` [m]
    """

    n_tuning_seeds: int
    gain_margin: float
    max_sensitivity: float
    frequency_points: int
    p_gain_bounds: tuple
    bandwidth0: float
    log_gain_tolerance: float
    max_evaluations: int
    bandwidth_period_products: tuple
    bandwidth_period_range: tuple
    reaching_rate: float
    reaching_rates: tuple
    fluctuation_sigmas: float
    speed_points: int
    p_line_steps: tuple
    pd_line_steps: tuple
    layer_error_bound: float

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        set_("n_tuning_seeds", positive_int("n_tuning_seeds", self.n_tuning_seeds))
        if positive("gain_margin", self.gain_margin) < 1:
            raise ValueError(f"gain_margin must be >= 1, got {self.gain_margin}")
        if positive("max_sensitivity", self.max_sensitivity) <= 1:
            raise ValueError(f"max_sensitivity must be > 1, got {self.max_sensitivity}")
        set_("frequency_points", positive_int("frequency_points", self.frequency_points))
        lo, hi = _pair("p_gain_bounds", self.p_gain_bounds)
        if not 0 < lo < hi:
            raise ValueError(f"p_gain_bounds must satisfy 0 < low < high, got {self.p_gain_bounds}")
        set_("p_gain_bounds", (lo, hi))
        positive("bandwidth0", self.bandwidth0)
        positive("log_gain_tolerance", self.log_gain_tolerance)
        set_("max_evaluations", positive_int("max_evaluations", self.max_evaluations))
        products = tuple(positive(f"bandwidth_period_products[{i}]", v)
                         for i, v in enumerate(self.bandwidth_period_products))
        if not products:
            raise ValueError("bandwidth_period_products must not be empty")
        set_("bandwidth_period_products", products)
        lo, hi = _pair("bandwidth_period_range", self.bandwidth_period_range)
        if not 0 < lo < hi < 2:
            raise ValueError(f"bandwidth_period_range must satisfy 0 < low < high < 2, got "
                             f"{self.bandwidth_period_range}")
        set_("bandwidth_period_range", (lo, hi))
        positive("reaching_rate", self.reaching_rate)
        rates = tuple(positive(f"reaching_rates[{i}]", v) for i, v in enumerate(self.reaching_rates))
        if not rates:
            raise ValueError("reaching_rates must not be empty")
        set_("reaching_rates", rates)
        positive("fluctuation_sigmas", self.fluctuation_sigmas)
        set_("speed_points", positive_int("speed_points", self.speed_points))
        for name in ("p_line_steps", "pd_line_steps"):
            lo, hi = _pair(name, getattr(self, name), integer=True)
            if not lo < 0 < hi:
                raise ValueError(f"{name} must run from below 0 to above 0, got {getattr(self, name)}")
            set_(name, (lo, hi))
        positive("layer_error_bound", self.layer_error_bound)

    @classmethod
    def from_config(cls, config) -> "TuningProtocol":
        return config.section(SETTINGS, cls, key="tuning")


# ---------------------------------------------------------------------------------------------
# batched evaluation of candidates on the tuning references

@dataclass(frozen=True)
class Evaluation:
    """RMS and maximum error (G, S) [m] (+inf where diverged) and the divergence flags of G candidates on S seeds."""

    rms: np.ndarray
    max: np.ndarray
    diverged: np.ndarray


class CandidateRuns:
    """The tuning references of ``loop`` (``seeds``) and the batched evaluation of candidate controllers on them.

    A candidate controller holds one parameter row per run, gain-major: G
    candidates give G*S runs, candidate ``g`` on seed ``s`` at row ``g*S + s``.
    """

    def __init__(self, loop: TrackingLoop, seeds):
        self.loop = loop
        self.seeds = tuple(int(s) for s in seeds)
        self.reference = loop.reference(self.seeds)

    @property
    def n_seeds(self) -> int:
        return len(self.seeds)

    def _repeat(self, values) -> np.ndarray:
        return np.repeat(np.atleast_1d(np.asarray(values, dtype=float)), self.n_seeds)

    def feedback(self, kind: str, proportional_gain, derivative_gain) -> Controller:
        """P/PD (``kind="feedback"``) or P/PD + inverse model (``"feedforward"``) candidates, one per gain pair."""
        kp, kd = np.broadcast_arrays(np.atleast_1d(np.asarray(proportional_gain, dtype=float)),
                                     np.atleast_1d(np.asarray(derivative_gain, dtype=float)))
        if kind == "feedback":
            return PD(PDParams(self._repeat(kp), self._repeat(kd)))
        if kind == "feedforward":
            return PFeedforward(PFeedforwardParams(self._repeat(kp), self._repeat(kd), mass=self.loop.mass),
                                self.loop.friction_estimate)
        raise ValueError(f"kind must be 'feedback' or 'feedforward', got {kind!r}")

    def smc(self, variables: SMCVariables, bandwidth, reaching_rate) -> Controller:
        """SMC candidates, one per (bandwidth, reaching rate) pair."""
        bw, eta = np.broadcast_arrays(np.atleast_1d(np.asarray(bandwidth, dtype=float)),
                                      np.atleast_1d(np.asarray(reaching_rate, dtype=float)))
        return SlidingMode(variables.params(self.loop.mass, self._repeat(bw), self._repeat(eta)))

    def evaluate(self, requests: Mapping[str, Controller]) -> dict[str, Evaluation]:
        """Every request's candidates in ONE batched, guarded simulation."""
        names = list(requests)
        controllers = [requests[n] for n in names]
        sizes = [c.n_param_rows for c in controllers]
        for n, size in zip(names, sizes):
            if size % self.n_seeds:
                raise ValueError(f"request {n!r} holds {size} runs, not a multiple of the {self.n_seeds} seeds")
        controller = controllers[0] if len(controllers) == 1 else StackedController(controllers, sizes)
        total = int(sum(sizes))
        reference = self.reference.take(np.tile(np.arange(self.n_seeds), total // self.n_seeds))
        result, diverged = self.loop.run(controller, reference)
        rms, mx = self.loop.errors(result, diverged)
        out = {}
        for n, (a, b) in zip(names, run_bounds(sizes)):
            shape = ((b - a) // self.n_seeds, self.n_seeds)
            out[n] = Evaluation(rms[a:b].reshape(shape), mx[a:b].reshape(shape), diverged[a:b].reshape(shape))
        return out


def phase_margin_bound(max_sensitivity: float) -> float:
    """The phase margin [deg] a sensitivity peak of at most ``max_sensitivity`` guarantees: ``2 asin(1/(2 M_s))``.

    (The Nyquist curve stays outside the circle of radius ``1/M_s`` about -1;
    the gain margin it guarantees is ``M_s/(M_s - 1)``.)
    """
    ms = positive("max_sensitivity", max_sensitivity)
    if ms <= 1:
        raise ValueError(f"max_sensitivity must be > 1, got {max_sensitivity}")
    return float(np.degrees(2.0 * np.arcsin(1.0 / (2.0 * ms))))


def _mean_or_inf(rms: np.ndarray) -> float:
    return float(np.inf) if not np.all(np.isfinite(rms)) else float(np.mean(rms))


# ---------------------------------------------------------------------------------------------
# the searches (each a task of the lockstep run: ``ask(controller) -> Evaluation``)

@dataclass(frozen=True)
class TuningResult:
    """Outcome of one gain search.

    key : the scheme; params : the tuned parameter set; objective : mean RMS
    error over the tuning seeds at the optimum [m]; evaluations : objective
    evaluations; method : the optimiser; trace : one row per evaluation
    (``proportional_gain, derivative_gain, mean_rms, status``).
    """

    key: str
    params: object
    objective: float
    evaluations: int
    method: str
    trace: pd.DataFrame = field(repr=False)


def _trace(rows) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["proportional_gain", "derivative_gain", "mean_rms", "status"])


def tune_proportional(key: str, runs: CandidateRuns, protocol: TuningProtocol, ask) -> TuningResult:
    """Pure P or P + feedforward: bounded scalar search over ``log10 Kp``.

    Each evaluation runs the gain and ``gain_margin`` times the gain on every
    tuning seed in one batch; +inf if any of those runs diverges.
    """
    kind = GAIN_SCHEMES[key]
    rows = []

    def objective(log_kp):
        kp = 10.0 ** float(log_kp)
        ev = ask(runs.feedback(kind, [kp, protocol.gain_margin * kp], 0.0))
        own, margin = ev.diverged[0].any(), ev.diverged[1].any()
        value = np.inf if (own or margin) else _mean_or_inf(ev.rms[0])
        rows.append((kp, 0.0, value, DIVERGED if own else MARGIN_DIVERGED if margin else ADMISSIBLE))
        return np.log10(value) if np.isfinite(value) else np.inf

    lo, hi = np.log10(protocol.p_gain_bounds)
    with np.errstate(invalid="ignore"):   # the parabolic step of Brent's method meets inf - inf beyond the margin
        res = scipy.optimize.minimize_scalar(objective, bounds=(lo, hi), method="bounded",
                                             options=dict(xatol=protocol.log_gain_tolerance))
    kp = float(10.0 ** res.x)
    params = (PDParams(kp, 0.0) if kind == "feedback" else PFeedforwardParams(kp, 0.0, mass=runs.loop.mass))
    return TuningResult(key=key, params=params, objective=float(10.0 ** res.fun), evaluations=int(res.nfev),
                        method="scipy.optimize.minimize_scalar (bounded) over log10 Kp", trace=_trace(rows))


def pd_start(mass: float, bandwidth0: float) -> tuple[float, float]:
    """Critically damped PD with the double pole at ``-lambda0``: ``Kp = m*lambda0^2``, ``Kd = 2*m*lambda0``."""
    return mass * bandwidth0 ** 2, 2.0 * mass * bandwidth0


def tune_pd(key: str, runs: CandidateRuns, protocol: TuningProtocol, ask) -> TuningResult:
    """PD or PD + feedforward: Nelder-Mead over ``log10 (Kp, Kd)``; candidates outside the margin score +inf
    without a simulation."""
    kind = GAIN_SCHEMES[key]
    loop = runs.loop.linear_loop
    rows = []

    def objective(log_gains):
        kp, kd = (float(g) for g in 10.0 ** np.asarray(log_gains))
        if not stability.linear_margin_ok(kp, kd, protocol.max_sensitivity, protocol.frequency_points, **loop):
            value, status = np.inf, OUTSIDE_MARGIN
        else:
            ev = ask(runs.feedback(kind, kp, kd))
            value = _mean_or_inf(ev.rms)
            status = DIVERGED if ev.diverged.any() else ADMISSIBLE
        rows.append((kp, kd, value, status))
        return np.log10(value) if np.isfinite(value) else np.inf

    x0 = np.log10(pd_start(runs.loop.mass, protocol.bandwidth0))
    simplex = np.array([x0, x0 + [0.3, 0.0], x0 + [0.0, 0.3]])
    res = scipy.optimize.minimize(objective, x0, method="Nelder-Mead",
                                  options=dict(initial_simplex=simplex, xatol=protocol.log_gain_tolerance,
                                               fatol=1e-3, maxfev=protocol.max_evaluations))
    kp, kd = (float(g) for g in 10.0 ** res.x)
    params = PDParams(kp, kd) if kind == "feedback" else PFeedforwardParams(kp, kd, mass=runs.loop.mass)
    return TuningResult(key=key, params=params, objective=float(10.0 ** res.fun), evaluations=int(res.nfev),
                        method="scipy.optimize.minimize (Nelder-Mead) over log10 (Kp, Kd)", trace=_trace(rows))


@dataclass(frozen=True)
class SMCSweep:
    """RMS / max error of the SMC over a sweep of one variable (``values``), per tuning seed (G, S) [m]."""

    variable: str
    values: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    fixed: float

    @property
    def mean_rms(self) -> np.ndarray:
        return self.rms.mean(axis=1)

    @property
    def mean_max(self) -> np.ndarray:
        return self.max.mean(axis=1)


@dataclass(frozen=True)
class SMCTuning:
    """The SMC's bandwidth and reaching-rate sweeps, the chosen values and the parameter set."""

    variables: SMCVariables
    bandwidth: SMCSweep
    reaching: SMCSweep
    chosen_bandwidth: float
    chosen_rate: float
    params: object


def tune_smc(variables: SMCVariables, runs: CandidateRuns, protocol: TuningProtocol, ask) -> SMCTuning:
    """The ``lambda`` sweep (and the choice it gives), then the ``eta`` sweep at that ``lambda``: two batches."""
    period = runs.loop.period
    values = np.asarray(protocol.bandwidth_period_products) / period
    ev = ask(runs.smc(variables, values, protocol.reaching_rate))
    bandwidth = SMCSweep("bandwidth", values, ev.rms, ev.max, protocol.reaching_rate)
    chosen = choose_bandwidth(values, bandwidth.mean_rms, period, protocol.bandwidth_period_range)
    rates = np.asarray(protocol.reaching_rates)
    ev = ask(runs.smc(variables, chosen, rates))
    reaching = SMCSweep("reaching_rate", rates, ev.rms, ev.max, chosen)
    return SMCTuning(variables=variables, bandwidth=bandwidth, reaching=reaching, chosen_bandwidth=chosen,
                     chosen_rate=protocol.reaching_rate,
                     params=variables.params(runs.loop.mass, chosen, protocol.reaching_rate))


def tune_all(runs: CandidateRuns, variables: SMCVariables, protocol: TuningProtocol) -> dict:
    """Every search of the module docstring, side by side: ``{key: TuningResult}`` and ``"SMC": SMCTuning``."""

    tasks = {}
    for key in GAIN_SCHEMES:
        search = tune_proportional if key in ("P", "P_feedforward") else tune_pd
        tasks[key] = (lambda search, key: lambda ask: search(key, runs, protocol, ask))(search, key)
    tasks["SMC"] = lambda ask: tune_smc(variables, runs, protocol, ask)
    return run_lockstep(tasks, runs.evaluate)


# ---------------------------------------------------------------------------------------------
# the error along lines through the optimum

def gain_lines(runs: CandidateRuns, tuned: Mapping, protocol: TuningProtocol) -> pd.DataFrame:
    """Errors along lines through the tuned P, PD and P+FF: ONE batched simulation.

    Factors are powers ``r**k`` of ``r = sqrt(gain_margin)`` (k in the
    protocol's inclusive ranges), so the pure-P margin run of point ``k`` (the
    gain times ``gain_margin``) is point ``k + 2`` of the same line; the P lines
    run two points further up for that. P and P+FF: Kp times the factor; PD:
    Kp times the factor at the tuned Kd, and Kd times the factor at the tuned
    Kp. (PD+FF is not swept: its tuned gains are the PD's, where the M_s limit
    binds, and the limit does not depend on the feedforward.)

    Returns one row per point and seed: ``scheme, varied, factor,
    proportional_gain, derivative_gain, seed, rms, max, diverged`` and the
    point's ``admissible`` (the tuning's margin test) and ``spectral_radius``.
    """
    ratio = np.sqrt(protocol.gain_margin)
    specs, requests = [], {}
    for key in ("P", "PD", "P_feedforward"):
        kp0, kd0 = tuned[key].proportional_gain, tuned[key].derivative_gain
        if kd0 == 0:
            lo, hi = protocol.p_line_steps
            f = ratio ** np.arange(lo, hi + 3, dtype=float)      # +2 points: the margin runs of the top points
            specs.append((key, "Kp", f, f * kp0, np.zeros_like(f)))
        else:
            lo, hi = protocol.pd_line_steps
            f = ratio ** np.arange(lo, hi + 1, dtype=float)
            specs.append((key, "Kp", f, f * kp0, np.full_like(f, kd0)))
            specs.append((key, "Kd", f, np.full_like(f, kp0), f * kd0))
    for i, (key, varied, f, kp, kd) in enumerate(specs):
        requests[f"{i}"] = runs.feedback(GAIN_SCHEMES[key], kp, kd)
    evaluations = runs.evaluate(requests)
    frames = []
    for i, (key, varied, f, kp, kd) in enumerate(specs):
        ev = evaluations[f"{i}"]
        point_diverged = ev.diverged.any(axis=1)
        rms, mx, diverged = ev.rms, ev.max, ev.diverged
        if np.all(kd == 0):
            # point k is admissible if neither it nor point k+2 (gain_margin x the gain) diverged
            admissible = ~point_diverged[:-2] & ~point_diverged[2:]
            f, kp, kd, rms, mx, diverged = f[:-2], kp[:-2], kd[:-2], rms[:-2], mx[:-2], diverged[:-2]
        else:
            admissible = (stability.linear_margin_ok(kp, kd, protocol.max_sensitivity, protocol.frequency_points,
                                                     **runs.loop.linear_loop) & ~point_diverged)
        radius = stability.spectral_radius(kp, kd, **runs.loop.linear_loop)
        n = runs.n_seeds
        frames.append(pd.DataFrame({
            "scheme": key, "varied": varied, "factor": np.repeat(f, n), "proportional_gain": np.repeat(kp, n),
            "derivative_gain": np.repeat(kd, n), "seed": np.tile(runs.seeds, f.size), "rms": rms.ravel(),
            "max": mx.ravel(), "diverged": diverged.ravel(), "admissible": np.repeat(admissible, n),
            "spectral_radius": np.repeat(radius, n)}))
    return pd.concat(frames, ignore_index=True)


# ---------------------------------------------------------------------------------------------
# the products

def trace_table(results: Mapping) -> pd.DataFrame:
    """Every objective evaluation of the four gain searches, in order (``evaluation`` counts from 1)."""
    frames = []
    for key in GAIN_SCHEMES:
        t = results[key].trace.copy()
        t.insert(0, "evaluation", np.arange(1, len(t) + 1))
        t.insert(0, "scheme", key)
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


def smc_sweep_table(tuning: SMCTuning, seeds) -> pd.DataFrame:
    """The SMC's two sweeps, one row per value and seed: ``swept, bandwidth, reaching_rate, seed, rms, max``."""
    frames = []
    for sweep in (tuning.bandwidth, tuning.reaching):
        g, s = sweep.rms.shape
        values = np.repeat(sweep.values, s)
        fixed = np.full(g * s, sweep.fixed)
        bandwidth, rate = (values, fixed) if sweep.variable == "bandwidth" else (fixed, values)
        frames.append(pd.DataFrame({"swept": sweep.variable, "bandwidth": bandwidth, "reaching_rate": rate,
                                    "seed": np.tile(seeds, g), "rms": sweep.rms.ravel(), "max": sweep.max.ravel()}))
    return pd.concat(frames, ignore_index=True)


def tuned_entries(results: Mapping, protocol: TuningProtocol, loop: TrackingLoop, seeds,
                  plant: str = "asperity") -> dict:
    """``controllers_tuned.json``: the registry's JSON (name -> {"type": ..., params}) with how each was found
    (``plant``: the name of the plant the loop runs on, for the description)."""
    fmt = lambda x: f"{x:.4g}"  # noqa: E731
    entries = {"description": (
        f"Tuned controller parameter sets (SI units), written by the pipeline step 'tuning' "
        f"(frictionlib.book.ch03_smc_tuning.tuning) on the {plant} plant with m = {loop.mass:g} kg, "
        f"T = {loop.period:g} s, {loop.substeps} plant steps per period. Objective: mean RMS error (after the "
        f"reference transient) over the reference seeds {list(seeds)}. Admissible PD gains: the sampled linear "
        f"loop (mass, viscous term, zero-order hold) is stable with a sensitivity peak M_s <= "
        f"{protocol.max_sensitivity:g}; pure P (whose linear loop is unstable): the plant loop at "
        f"{protocol.gain_margin:g} x Kp does not diverge (|e| < {loop.divergence_limit * 1e3:g} mm). Read with "
        "config.results.tuned(key); regenerate with `make results`.")}
    for key in ("P", "PD", "P_feedforward", "PD_feedforward"):
        res = results[key]
        margin = (f"the loop at {protocol.gain_margin:g} x Kp stays bounded" if res.params.derivative_gain == 0
                  else f"sampled linear loop stable with M_s <= {protocol.max_sensitivity:g}")
        kind = "PFeedforward" if isinstance(res.params, PFeedforwardParams) else "PD"
        entries[key] = {"type": kind,
                        "description": (f"{label(key)} tuned by {res.method}: mean RMS error "
                                        f"{fmt(res.objective * 1e3)} mm over reference seeds {list(seeds)} after "
                                        f"{res.evaluations} evaluations; {margin}"),
                        **res.params.to_dict()}
    smc: SMCTuning = results["SMC"]
    at = int(np.argmin(np.abs(smc.bandwidth.values - smc.chosen_bandwidth)))
    entries["SMC"] = {"type": "SlidingMode", "description": (
        "switching SMC: v1 from the v1 law (v1_law.json) at the design references' equivalent sinusoids "
        "(largest), F_s and f_p the centre and half-width of the steady-sliding envelope over v1..max|xdot_d|, "
        "f_s the break-away capacity + sigma2*v1, lambda the least-error lambda*T in "
        f"{list(protocol.bandwidth_period_range)} of the sweep {list(protocol.bandwidth_period_products)}, eta "
        f"stated; mean RMS error {fmt(smc.bandwidth.mean_rms[at] * 1e3)} mm over seeds {list(seeds)}"),
        **smc.params.to_dict()}
    layer = smc.variables.params(loop.mass, smc.chosen_bandwidth, protocol.reaching_rate,
                                 boundary_layer=smc.chosen_bandwidth * protocol.layer_error_bound)
    entries["SMC_boundary_layer"] = {"type": "SlidingMode", "description": (
        f"the SMC above with sat(s/Phi), Phi = lambda*{protocol.layer_error_bound * 1e3:g} mm (the paper's "
        f"{protocol.layer_error_bound * 1e3:g} mm layer read as |e| <= Phi/lambda); a starting value, chapter 6 "
        "chooses Phi"), **layer.to_dict()}
    return entries
