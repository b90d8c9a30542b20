"""Identify a GMS friction model from simulated experiments on any friction model.

The "plant" is any :class:`~frictionlib.friction.base.FrictionModel` (the
asperity-level model in the book; a GMS with known parameters in the tests).
Three experiments, all under prescribed motion (``plant.drive``), identify the
three groups of GMS parameters :cite:p:`albender2005gms`, in this order:

1. **steady sliding** at a range of constant speeds, one batched call: the
   mean force over the last part of each run is fitted with
   ``s(v) + sigma2*v`` by ``scipy.optimize.least_squares``, giving
   ``Fc, Fs, Vs, delta, sigma2``;
2. **virgin presliding curve** under a slow displacement ramp from rest: at
   constant speed a GMS's virgin curve is exactly piecewise linear,
   ``F(x) = sum_i k_i * min(x, b_i) + sigma2*v``, with break points
   ``b_i = alpha_i*|s(v)|/k_i``. Fitting slopes and break points gives the
   stiffnesses ``k_i`` and the weights ``alpha_i = k_i*b_i / sum_j k_j*b_j``;
3. **speed step** (up and down, one batched call): in sliding every GMS element
   relaxes toward its new level with time constant ``|s(v)|/C``; ``C`` is fitted
   by simulating the GMS identified so far on the same motion (a batched grid
   of ``C`` values, then ``least_squares`` on ``log C``).

The result keeps the data, the fitted parameters and, for each experiment and
for a presliding loop that is not used in the fit, the residual between the
plant and the identified GMS run through the same protocol.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import least_squares, nnls

from ..friction.base import FrictionModel
from ..friction.gms import GMS, GMSParams
from ..friction.stribeck import stribeck
from ..params import ParameterSet
from ..validation import as_finite_array, nonnegative, positive, positive_array, positive_int

__all__ = ["GMSExperimentSettings", "ExperimentData", "GMSFitResult", "run_experiments", "ramp_motion",
           "sliding_groups", "sliding_motion", "step_motion", "loop_motion", "steady_sliding_response",
           "step_response", "stribeck_model", "fit_steady_sliding", "maxwell_slip_curve", "fit_maxwell_slip",
           "fit_attraction", "residual_table", "identify_gms", "DEFAULT_N_ELEMENTS", "MAX_FIT_SAMPLES",
           "IDENTIFIED_FILE", "MIN_SAMPLES"]

#: the default number of GMS elements (the paper's feedforward uses "a few")
DEFAULT_N_ELEMENTS = 4
#: samples of the virgin curve used by the piecewise-linear fit (evenly spaced)
MAX_FIT_SAMPLES = 4000
#: the name of the identified GMS among the derived results (the pipeline step ``gms_identified`` writes it;
#: read it with ``config.results.identified_gms()``)
IDENTIFIED_FILE = "gms_identified.json"
#: the fewest samples any experiment of the protocol may have (a step ``h`` too long for it is refused)
MIN_SAMPLES = 100


@dataclass(frozen=True, eq=False)
class GMSExperimentSettings(ParameterSet):
    """Protocol of the identification experiments (SI units).

    Parameters
    ----------
    h
        step of the simulated experiments (s); the plant step of the book, 0.1 ms.
    ramp_speed, ramp_distance
        virgin curve, constant speed from rest (m/s, m).
    sliding_speeds
        steady-sliding speeds (m/s), non-zero.
    sliding_distance
        distance the slowest run of each decade of speed covers (m); the runs of one decade are one batched call
        of one duration.
    average_fraction
        last fraction of each steady-sliding run that is averaged.
    step_speeds
        the two speeds of the step experiment (m/s), same sign, different.
    step_settle_distance
        distance slid at the first speed before the step (m).
    step_duration
        recording time after the step (s).
    step_repeats, step_repeat_spacing
        each step is repeated at ``step_repeats`` places along the track, ``step_repeat_spacing`` (m) apart, and
        the responses are averaged (the asperity plant's force fluctuates with position).
    loop_amplitude, loop_frequency, loop_periods
        validation loop, a sinusoid whose amplitude decays linearly to 30 % (nested presliding loops), not
        fitted.
    """

    h: float = 1e-4
    ramp_speed: float = 1e-5
    ramp_distance: float = 40e-6
    sliding_speeds: np.ndarray = field(default_factory=lambda: np.logspace(np.log10(2e-5), -1, 12))
    sliding_distance: float = 2e-3
    average_fraction: float = 0.5
    step_speeds: np.ndarray = field(default_factory=lambda: np.array([3e-4, 3e-3]))
    step_settle_distance: float = 1e-3
    step_duration: float = 0.5
    step_repeats: int = 8
    step_repeat_spacing: float = 250e-6
    loop_amplitude: float = 15e-6
    loop_frequency: float = 1.0
    loop_periods: int = 3

    def __post_init__(self):
        for name in ("h", "ramp_speed", "ramp_distance", "sliding_distance", "step_settle_distance",
                     "step_duration", "loop_amplitude", "loop_frequency"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("loop_periods", "step_repeats"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
        object.__setattr__(self, "step_repeat_spacing", nonnegative("step_repeat_spacing", self.step_repeat_spacing))
        fraction = positive("average_fraction", self.average_fraction)
        if fraction > 1:
            raise ValueError(f"average_fraction must be in (0, 1], got {fraction}")
        object.__setattr__(self, "average_fraction", fraction)
        speeds = as_finite_array("sliding_speeds", self.sliding_speeds, ndim=1)
        if speeds.size < 5 or np.any(speeds == 0):
            raise ValueError("sliding_speeds needs at least 5 non-zero speeds (5 Stribeck parameters), "
                             f"got {speeds!r}")
        step = as_finite_array("step_speeds", self.step_speeds, ndim=1)
        if step.shape != (2,) or step[0] * step[1] <= 0 or step[0] == step[1]:
            raise ValueError(f"step_speeds must be two different speeds of one sign, got {step!r}")
        for name, arr in (("sliding_speeds", speeds), ("step_speeds", step)):
            arr = arr.copy()
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        self._check_resolution()

    def _check_resolution(self) -> None:
        """Every experiment must span at least :data:`MIN_SAMPLES` steps ``h`` (settings checked against each other)."""
        spans = {
            "ramp_distance / ramp_speed": self.ramp_distance / self.ramp_speed,
            "sliding_distance / the fastest sliding speed": self.sliding_distance / np.abs(self.sliding_speeds).max(),
            "step_duration": self.step_duration,
            "step_settle_distance / the fastest step speed": self.step_settle_distance / np.abs(self.step_speeds).max(),
            "1 / loop_frequency": 1.0 / self.loop_frequency,
        }
        for what, duration in spans.items():
            if duration < MIN_SAMPLES * self.h:
                raise ValueError(f"h = {self.h:g} s is too long for the protocol: {what} = {duration:g} s spans "
                                 f"fewer than {MIN_SAMPLES} steps (use h <= {duration / MIN_SAMPLES:g} s)")


@dataclass(frozen=True, eq=False)
class ExperimentData:
    """The responses of one friction model to the identification protocol.

    Parameters
    ----------
    virgin_x, virgin_force
        the ramp (m, N).
    sliding_speed, sliding_force, sliding_spread
        steady sliding (m/s; mean and standard deviation of the force over the averaged window, N).
    step_time, step_x, step_force
        time relative to the step (s, shape (n,)), the motion of the first up-step (row 0) and down-step (row 1)
        runs and the force averaged over the repeats of each.
    loop_time, loop_x, loop_force
        the validation presliding loop.
    """

    virgin_x: np.ndarray
    virgin_force: np.ndarray
    sliding_speed: np.ndarray
    sliding_force: np.ndarray
    sliding_spread: np.ndarray
    step_time: np.ndarray
    step_x: np.ndarray
    step_force: np.ndarray
    loop_time: np.ndarray
    loop_x: np.ndarray
    loop_force: np.ndarray

    @property
    def after_step(self) -> np.ndarray:
        """Mask of the samples from the step on."""
        return self.step_time >= 0.0


@dataclass(frozen=True, eq=False)
class GMSFitResult:
    """Identified GMS, the residual table and the data (plant and identified GMS on the same protocol)."""

    params: GMSParams
    residuals: pd.DataFrame
    plant_data: ExperimentData
    model_data: ExperimentData
    settings: GMSExperimentSettings
    breakpoints: np.ndarray  # virgin-curve break points b_i of the fit (m)


# ---------------------------------------------------------------- the experiments
def ramp_motion(settings: GMSExperimentSettings) -> np.ndarray:
    n = int(np.ceil(settings.ramp_distance / (settings.ramp_speed * settings.h)))
    return settings.ramp_speed * settings.h * np.arange(n + 1)


def sliding_groups(settings: GMSExperimentSettings) -> list[np.ndarray]:
    """Indices of ``sliding_speeds`` grouped by decade of speed (one batched run each)."""
    decade = np.floor(np.log10(np.abs(settings.sliding_speeds)) + 1e-9)
    return [np.flatnonzero(decade == d) for d in np.unique(decade)]


def sliding_motion(settings: GMSExperimentSettings, rows: np.ndarray) -> np.ndarray:
    """Constant-speed motion for the speeds ``sliding_speeds[rows]``, long enough for the slowest."""
    speeds = settings.sliding_speeds[rows]
    n = int(np.ceil(settings.sliding_distance / (np.abs(speeds).min() * settings.h)))
    return speeds[:, None] * settings.h * np.arange(n + 1)[None, :]


def step_motion(settings: GMSExperimentSettings) -> tuple[np.ndarray, np.ndarray]:
    """(time relative to the step, motion rows).

    Rows ``2*r`` step ``v0 -> v1`` and rows ``2*r + 1`` step ``v1 -> v0``, for
    repeat ``r``, which first slides ``step_settle_distance + r*step_repeat_spacing``.
    Shorter rows wait at rest first so every step happens at the same sample.
    """
    h = settings.h
    v0, v1 = settings.step_speeds
    n_post = int(np.ceil(settings.step_duration / h))
    pre = [int(np.ceil((settings.step_settle_distance + r * settings.step_repeat_spacing) / (abs(a) * h)))
           for r in range(settings.step_repeats) for a in (v0, v1)]
    n_pre = max(pre)
    rows = []
    for i, n_slide in enumerate(pre):
        a, b = (v0, v1) if i % 2 == 0 else (v1, v0)
        v = np.concatenate([np.zeros(n_pre - n_slide), np.full(n_slide, a), np.full(n_post, b)])
        rows.append(np.concatenate([[0.0], np.cumsum(v * h)]))
    time = h * (np.arange(n_pre + n_post + 1) - n_pre)
    return time, np.array(rows)


def loop_motion(settings: GMSExperimentSettings) -> tuple[np.ndarray, np.ndarray]:
    h = settings.h
    duration = settings.loop_periods / settings.loop_frequency
    t = h * np.arange(int(np.ceil(duration / h)) + 1)
    envelope = 1.0 - 0.7 * t / duration
    return t, settings.loop_amplitude * envelope * np.sin(2 * np.pi * settings.loop_frequency * t)


def _check_model(name: str, model) -> None:
    if not isinstance(model, FrictionModel):
        raise ValueError(f"{name} must be a FrictionModel, got {type(model).__name__}")
    if model.n_param_rows != 1:
        raise ValueError(f"{name} must hold one parameter row (one plant), got {model.n_param_rows}")


def steady_sliding_response(model: FrictionModel, settings: GMSExperimentSettings):
    """Mean and spread of the force over the last part of constant-speed runs (one batched call per decade)."""
    mean = np.empty(settings.sliding_speeds.size)
    spread = np.empty_like(mean)
    for rows in sliding_groups(settings):
        force = model.drive(sliding_motion(settings, rows), settings.h)
        start = int(np.floor(force.shape[1] * (1.0 - settings.average_fraction)))
        mean[rows] = force[:, start:].mean(axis=1)
        spread[rows] = force[:, start:].std(axis=1)
    return mean, spread


def step_response(model: FrictionModel, settings: GMSExperimentSettings):
    """(time, motion of the first up and down rows, force averaged over the repeats (2, n)).

    Only the window from shortly before the step (when every repeat is sliding)
    to the end is returned.
    """
    time, x = step_motion(settings)
    force = model.drive(x, settings.h)
    mean = np.stack([force[0::2].mean(axis=0), force[1::2].mean(axis=0)])
    shortest_slide = settings.step_settle_distance / np.abs(settings.step_speeds).max()
    keep = time >= -min(0.2 * settings.step_duration, shortest_slide)
    return time[keep], x[:2, keep], mean[:, keep]


def run_experiments(model: FrictionModel, settings: GMSExperimentSettings | None = None) -> ExperimentData:
    """Run the whole protocol on ``model`` (the plant, or an identified GMS for comparison)."""
    settings = settings or GMSExperimentSettings()
    _check_model("model", model)
    h = settings.h
    x_ramp = ramp_motion(settings)
    f_ramp = model.drive(x_ramp, h)
    f_slide, spread = steady_sliding_response(model, settings)
    step_time, x_step, f_step = step_response(model, settings)
    loop_time, x_loop = loop_motion(settings)
    f_loop = model.drive(x_loop, h)
    return ExperimentData(virgin_x=x_ramp, virgin_force=f_ramp, sliding_speed=settings.sliding_speeds.copy(),
                          sliding_force=f_slide, sliding_spread=spread, step_time=step_time, step_x=x_step,
                          step_force=f_step, loop_time=loop_time, loop_x=x_loop, loop_force=f_loop)


# ---------------------------------------------------------------- the fits
def stribeck_model(theta, v) -> np.ndarray:
    Fc, Fs, Vs, delta, sigma2 = theta
    return stribeck(v, Fc, Fs, Vs, delta) + sigma2 * v


def fit_steady_sliding(speed, force) -> dict:
    """Least-squares fit of ``s(v) + sigma2*v`` to steady-sliding data; returns Fc, Fs, Vs, delta, sigma2."""
    v = as_finite_array("speed", speed, ndim=1)
    f = as_finite_array("force", force, ndim=1)
    if v.shape != f.shape:
        raise ValueError(f"speed {v.shape} and force {f.shape} must have one shape")
    if v.size < 5 or np.any(v == 0):
        raise ValueError("speed needs at least 5 non-zero samples to fit 5 Stribeck parameters")
    if not np.any(f * np.sign(v) > 0):
        raise ValueError("force must have the sign of the speed at some speed: the steady-sliding data hold "
                         "no friction to fit (zero or reversed forces)")
    speed_abs, level = np.abs(v), f * np.sign(v)  # odd symmetry: fit the magnitude
    order = np.argsort(speed_abs)
    speed_abs, level = speed_abs[order], level[order]
    # starting point: viscous slope from the two fastest points, levels from the ends
    sigma2_0 = max((level[-1] - level[-2]) / (speed_abs[-1] - speed_abs[-2]), 0.0)
    fc_0 = max(level[-1] - sigma2_0 * speed_abs[-1], 1e-3 * np.abs(level).max())
    fs_0 = max(level[0], 1e-3 * np.abs(level).max())
    stribeck_part = level - sigma2_0 * speed_abs - fc_0
    target = np.exp(-1.0) * (fs_0 - fc_0)
    crossing = np.flatnonzero(np.sign(stribeck_part - target) != np.sign(stribeck_part[0] - target))
    vs_0 = speed_abs[crossing[0]] if crossing.size else np.sqrt(speed_abs[0] * speed_abs[-1])
    force_scale = np.abs(level).max()
    log_v_low, log_v_high = np.log(speed_abs[0]) - 10.0, np.log(speed_abs[-1]) + 10.0
    best = None
    for delta_0 in (0.7, 1.0, 2.0):
        theta0 = np.array([fc_0, fs_0, np.clip(np.log(vs_0), log_v_low, log_v_high), np.log(delta_0),
                           sigma2_0])

        def residual(p):
            theta = (p[0], p[1], np.exp(p[2]), np.exp(p[3]), p[4])
            return (stribeck_model(theta, speed_abs) - level) / force_scale

        lower = [1e-9 * force_scale, 1e-9 * force_scale, log_v_low, np.log(0.1), 0.0]
        upper = [np.inf, np.inf, log_v_high, np.log(10.0), np.inf]
        sol = least_squares(residual, np.clip(theta0, np.array(lower) + 1e-12, upper), bounds=(lower, upper),
                            x_scale=[force_scale, force_scale, 1.0, 1.0, force_scale / speed_abs.max()],
                            xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=5000)
        if best is None or sol.cost < best.cost:
            best = sol
    p = best.x
    return dict(Fc=float(p[0]), Fs=float(p[1]), Vs=float(np.exp(p[2])), delta=float(np.exp(p[3])),
                sigma2=float(p[4]))


def maxwell_slip_curve(x, stiffness, breakpoints) -> np.ndarray:
    """Rate-independent Maxwell-slip virgin curve ``sum_i k_i * min(x, b_i)``."""
    x = np.asarray(x, dtype=float)
    return (np.asarray(stiffness)[None, :] * np.minimum(x[:, None], np.asarray(breakpoints)[None, :])).sum(axis=1)


def fit_maxwell_slip(x, force, n_elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Fit ``F(x) = sum_i k_i*min(x, b_i)`` (a virgin curve from rest) with ``n_elements`` elements.

    Returns ``(k, b)``, sorted by break point. Starting points: break points
    where the tangent stiffness has fallen by equal steps, and evenly spaced
    ones; stiffnesses from non-negative least squares; then ``least_squares``
    on the logs of the stiffnesses and of the break-point increments.
    """
    n_elements = positive_int("n_elements", n_elements)
    x = as_finite_array("x", x, ndim=1)
    f = as_finite_array("force", force, ndim=1)
    if x.shape != f.shape:
        raise ValueError(f"x {x.shape} and force {f.shape} must have one shape")
    if x.size < 4 * n_elements or np.any(np.diff(x) <= 0) or x[0] < 0:
        raise ValueError(f"x must be increasing from >= 0 with at least {4 * n_elements} samples")
    scale = np.abs(f).max()
    if scale == 0:
        raise ValueError("force is zero along the whole virgin curve")
    # tangent stiffness on a coarse grid (robust to noise in the plant's curve)
    n_coarse = min(200, x.size // 2)
    idx = np.linspace(0, x.size - 1, n_coarse + 1).round().astype(int)
    tangent = np.maximum(np.diff(f[idx]) / np.diff(x[idx]), 0.0)
    tangent = np.minimum.accumulate(tangent)  # non-increasing, as for any Maxwell-slip curve
    x_mid = 0.5 * (x[idx[1:]] + x[idx[:-1]])
    starts = []
    if tangent[0] > 0:
        levels = tangent[0] * (1.0 - (np.arange(n_elements) + 0.5) / n_elements)
        b_quant = np.array([x_mid[min(np.searchsorted(-tangent, -lvl), x_mid.size - 1)] for lvl in levels])
        starts.append(b_quant)
    saturated = np.flatnonzero(f >= f.max() - 0.01 * scale)
    x_sat = x[saturated[0]] if saturated.size else x[-1]
    starts.append(x_sat * (np.arange(1, n_elements + 1) / n_elements))
    x_span = x[-1] - x[0]
    keep = np.unique(np.linspace(0, x.size - 1, min(x.size, MAX_FIT_SAMPLES)).round().astype(int))
    x_fit, f_fit = x[keep], f[keep]
    # box for the log-parameters (stiffness around scale/x_span, increments up to the span)
    log_k_ref, log_x_ref = np.log(scale / x_span), np.log(x_span)
    p_low = np.concatenate([np.full(n_elements, log_k_ref - 25.0), np.full(n_elements, log_x_ref - 25.0)])
    p_high = np.concatenate([np.full(n_elements, log_k_ref + 25.0), np.full(n_elements, log_x_ref + 2.0)])
    best = None
    for b0 in starts:
        b0 = np.maximum.accumulate(np.clip(b0, x[1], x[-1]))
        b0 = b0 + 1e-3 * x_span * np.arange(n_elements) / n_elements  # strictly increasing
        basis = np.minimum(x_fit[:, None], b0[None, :])
        k0, _ = nnls(basis, f_fit)
        k0 = np.maximum(k0, 1e-3 * max(k0.max(), scale / x_span))
        inc0 = np.diff(np.concatenate([[0.0], b0]))
        p0 = np.clip(np.concatenate([np.log(k0), np.log(np.maximum(inc0, 1e-6 * x_span))]), p_low, p_high)

        def residual(p):
            p = np.clip(p, p_low, p_high)  # Levenberg-Marquardt trial steps can be wild
            k, b = np.exp(p[:n_elements]), np.cumsum(np.exp(p[n_elements:]))
            return (maxwell_slip_curve(x_fit, k, b) - f_fit) / scale

        def jacobian(p):
            p = np.clip(p, p_low, p_high)
            k, inc = np.exp(p[:n_elements]), np.exp(p[n_elements:])
            b = np.cumsum(inc)
            d_logk = k[None, :] * np.minimum(x_fit[:, None], b[None, :])
            d_b = k[None, :] * (x_fit[:, None] > b[None, :])
            # b_j = sum_{m <= j} exp(q_m): dr/dq_m = exp(q_m) * sum_{j >= m} dr/db_j
            d_q = inc[None, :] * np.cumsum(d_b[:, ::-1], axis=1)[:, ::-1]
            return np.hstack([d_logk, d_q]) / scale

        sol = least_squares(residual, p0, jac=jacobian, method="lm", xtol=1e-13, ftol=1e-13, gtol=1e-13,
                            max_nfev=5000)
        if best is None or sol.cost < best.cost:
            best = sol
    p = np.clip(best.x, p_low, p_high)
    k, b = np.exp(p[:n_elements]), np.cumsum(np.exp(p[n_elements:]))
    return k, b


def fit_attraction(params_without_c: dict, step_x, target_force, fit_mask, h: float, c_grid=None) -> float:
    """Fit the GMS attraction parameter ``C`` to speed-step responses.

    ``step_x`` (R, n): the whole prescribed motion of each run, from rest;
    ``target_force`` (R, m): the measured force at the ``m`` samples where
    ``fit_mask`` (n,) is true (from the step on). The GMS with every other
    parameter fixed is simulated on the same motion: first a batched grid of
    ``C`` values (one row per value and run), then ``least_squares`` on
    ``log C`` from the best grid point.
    """
    step_x = as_finite_array("step_x", step_x, ndim=2)
    target_force = as_finite_array("target_force", target_force, ndim=2)
    fit_mask = np.asarray(fit_mask, dtype=bool)
    if fit_mask.shape != (step_x.shape[1],) or fit_mask.sum() < 2:
        raise ValueError("fit_mask must be a mask over the samples of step_x with at least 2 samples set")
    if target_force.shape != (step_x.shape[0], int(fit_mask.sum())):
        raise ValueError(f"target_force must have shape {(step_x.shape[0], int(fit_mask.sum()))} "
                         f"(runs, masked samples), got {target_force.shape}")
    c_grid = positive_array("c_grid", np.logspace(-1, 5, 25) if c_grid is None else c_grid, ndim=1)
    n_runs = step_x.shape[0]
    scale = np.ptp(target_force)
    scale = scale if scale > 0 else 1.0

    def responses(c_values):
        rows = [GMSParams(**params_without_c, C=float(c)) for c in c_values for _ in range(n_runs)]
        x = np.tile(step_x, (len(c_values), 1))
        return GMS(rows).drive(x, h).reshape(len(c_values), n_runs, -1)[:, :, fit_mask]

    grid_cost = ((responses(c_grid) - target_force[None]) ** 2).sum(axis=(1, 2))
    log_c0 = np.log(c_grid[int(np.argmin(grid_cost))])

    def residual(p):
        return ((responses([np.exp(p[0])])[0] - target_force) / scale).ravel()

    sol = least_squares(residual, [log_c0], diff_step=1e-4, xtol=1e-12, ftol=1e-12, gtol=1e-12,
                        bounds=([np.log(c_grid[0]) - 2.0], [np.log(c_grid[-1]) + 2.0]))
    return float(np.exp(sol.x[0]))


# ---------------------------------------------------------------- residuals and the whole identification
def _rms(a) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


def residual_table(plant: ExperimentData, model: ExperimentData) -> pd.DataFrame:
    """RMS residual (N) of each experiment; relative = RMS / peak-to-peak of the plant's force in it."""
    after = plant.after_step
    pairs = [
        ("virgin presliding curve", True, plant.virgin_force, model.virgin_force),
        ("steady sliding", True, plant.sliding_force, model.sliding_force),
        ("speed step", True, plant.step_force[:, after], model.step_force[:, after]),
        ("presliding loop (not fitted)", False, plant.loop_force, model.loop_force),
    ]
    rows = []
    for name, fitted, p, m in pairs:
        rms = _rms(np.asarray(m) - np.asarray(p))
        rows.append({"experiment": name, "fitted": fitted, "n_samples": int(np.size(p)), "rms_N": rms,
                     "relative": rms / float(np.ptp(p))})
    table = pd.DataFrame(rows)
    # object dtype: frictionlib.book.display.table tests every column with np.issubdtype,
    # which does not accept pandas' string dtype
    table["experiment"] = table["experiment"].astype(object)
    return table


def identify_gms(plant: FrictionModel, n_elements: int = DEFAULT_N_ELEMENTS,
                 settings: GMSExperimentSettings | None = None) -> GMSFitResult:
    """Identify an ``n_elements`` GMS from simulated experiments on ``plant``."""
    _check_model("plant", plant)
    n_elements = positive_int("n_elements", n_elements)
    settings = settings or GMSExperimentSettings()
    if not isinstance(settings, GMSExperimentSettings):
        raise ValueError(f"settings must be GMSExperimentSettings, got {type(settings).__name__}")
    data = run_experiments(plant, settings)

    stribeck = fit_steady_sliding(data.sliding_speed, data.sliding_force)
    # virgin curve: remove the viscous part at the ramp speed and keep the loading branch up to
    # break-away (the running maximum: a plant whose force later falls toward its sliding level
    # is held at its peak), then read slopes and break points off it
    loading = np.maximum.accumulate(data.virgin_force - stribeck["sigma2"] * settings.ramp_speed)
    k, b = fit_maxwell_slip(data.virgin_x, loading, n_elements)
    alpha = k * b / np.sum(k * b)
    alpha = alpha / alpha.sum()
    params_without_c = dict(k=k, alpha=alpha, **stribeck)
    # the step: simulate the whole motion of one up and one down run, compare from the step on
    step_time, step_x = step_motion(settings)
    C = fit_attraction(params_without_c, step_x[:2], data.step_force[:, data.after_step], step_time >= 0.0,
                       settings.h)
    params = GMSParams(**params_without_c, C=C)
    model_data = run_experiments(GMS(params), settings)
    return GMSFitResult(params=params, residuals=residual_table(data, model_data), plant_data=data,
                        model_data=model_data, settings=settings, breakpoints=b)
