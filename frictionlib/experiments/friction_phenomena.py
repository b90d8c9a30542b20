"""Friction phenomena of the asperity-level plant (chapter 2).

One function per figure. Each returns a small frozen dataclass with the data
behind the figure and the numbers the chapter and the tests quote; a matching
``plot_*`` helper draws it and ends with :func:`frictionlib.plotting.show`.

All experiments use the plant parameters of ``data/plant_asperity.json``
unless given others. Populations beyond the plant's own come from
:func:`population_seeds` (the plant seed plus 0, 1, 2, ...), so every random
number still derives from the stored seed.

Two ways of moving the contact are used:

- prescribed motion (``model.drive``), for curves that are functions of the
  displacement or of a prescribed speed; the asperity model depends on time
  only through contact ageing, so a step can be chosen per run to keep the
  displacement per step fixed;
- the 1 kg mass under a force (:func:`frictionlib.plant.advance` for the
  break-away ramps, :func:`frictionlib.plant.simulate_open_loop` for the
  step-size study) or pulled through a spring (:func:`simulate_spring_drive`,
  stick-slip), with the plant integrator's scheme (semi-implicit Euler,
  friction lagged one step).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import plotting
from ..friction.asperity import PLANT_FILE, AsperityModel, AsperityParams
from ..friction.base import FrictionModel
from ..plant import _spring_drive, advance, simulate_open_loop, simulate_spring_drive  # noqa: F401 (moved to plant)
from ..validation import as_finite_array, positive, positive_int

UM = 1e6   # m -> um for axis labels
MM = 1e3   # m -> mm (or m/s -> mm/s)


def plant_params(params: AsperityParams | None = None) -> AsperityParams:
    """The plant parameters (``data/plant_asperity.json``) unless ``params`` is given."""
    return AsperityParams.load(PLANT_FILE) if params is None else params


_PARAMETER_TABLE = {
    "n_junctions": ("N", "-", "number of junction slots"),
    "stiffness_total": ("K", "N/m", "expected sum of junction stiffnesses"),
    "stiffness_cv": ("cv_k", "-", "variation coefficient of k_i (lognormal)"),
    "yield_deflection_min": ("D_min", "m", "smallest fresh elastic limit (uniform)"),
    "yield_deflection_max": ("D_max", "m", "largest fresh elastic limit"),
    "strength_gain": ("beta", "-", "strength gained by a fully aged contact"),
    "aging_time": ("tau", "s", "age at half the gain"),
    "contact_size": ("L", "m", "mean net plastic slip to rupture"),
    "contact_size_spread": ("s_L", "-", "L_i uniform in L (1 +- s_L)"),
    "gap_mean": ("G", "m", "mean travel to re-formation (exponential)"),
    "sigma2": ("sigma2", "N s/m", "viscous coefficient"),
    "initial_age": ("a_0", "s", "age of the virgin contacts"),
    "seed": ("seed", "-", "seed of the junction population"),
}


def parameter_table(params: AsperityParams | None = None):
    """The plant parameters as a table: symbol, value (text, 4 significant figures), unit, meaning."""
    params = plant_params(params)
    rows = [{"parameter": name, "symbol": sym, "value": f"{float(getattr(params, name)):.4g}", "unit": unit,
             "meaning": meaning} for name, (sym, unit, meaning) in _PARAMETER_TABLE.items()]
    table = pd.DataFrame(rows).set_index("parameter")
    # plain object columns for the text (display.table inspects numpy dtypes)
    return table.astype(object)


def population_seeds(params: AsperityParams, n: int) -> np.ndarray:
    """``n`` population seeds derived from the stored seed: ``seed, seed+1, ...``."""
    return params.seed + np.arange(positive_int("n", n))


def piecewise_path(corners, step: float) -> np.ndarray:
    """Positions along straight segments through ``corners`` (m), about ``step`` apart.

    Every corner is a sample, so reversal points are hit exactly.
    """
    corners = as_finite_array("corners", corners, ndim=1)
    step = positive("step", step)
    parts = [corners[:1]]
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(1, int(np.ceil(abs(b - a) / step - 1e-9)))
        parts.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(parts)


# ---------------------------------------------------------------------------
# 1. presliding hysteresis with non-local memory

@dataclass(frozen=True)
class PreslidingMemory:
    """Prescribed presliding path with a minor loop, and the checks of non-local memory.

    ``x``/``force``: the path ``corners`` and its friction force; ``corner_index``:
    sample index of every corner. ``reference_x``/``reference_force``: the same
    population driven along the big loop only (no minor loop).
    ``minor_loop_closure``: force change between leaving and re-reaching the
    minor loop's start (N). ``wiping_out_error``: largest force difference
    between the branch after the minor loop and the reference branch at the
    same displacements (N). ``virgin_return_error``: largest difference between
    the curve after the big loop closes and the virgin curve (N).
    ``virgin_stiffness``: ``sum_i k_i`` (N/m).
    """

    corners: np.ndarray
    x: np.ndarray
    force: np.ndarray
    corner_index: np.ndarray
    reference_x: np.ndarray
    reference_force: np.ndarray
    minor_loop_closure: float
    wiping_out_error: float
    virgin_return_error: float
    virgin_stiffness: float
    static_force: float

    def table(self) -> pd.DataFrame:
        """One row: virgin stiffness, static capacity and the three memory checks."""
        return pd.DataFrame({
            "virgin stiffness sum k_i (N/m)": [self.virgin_stiffness],
            "static capacity (N)": [self.static_force],
            "minor loop closure (N)": [self.minor_loop_closure],
            "wiping-out error (N)": [self.wiping_out_error],
            "return to virgin curve (N)": [self.virgin_return_error],
        })


def presliding_memory(params: AsperityParams | None = None,
                      corners=(0.0, 22e-6, -10e-6, 12e-6, -10e-6, -22e-6, 22e-6, 28e-6),
                      step: float = 0.02e-6, speed: float = 1e-3) -> PreslidingMemory:
    """Virgin curve, reversal, a minor loop that closes, then the branch it left.

    Default path (um): 0 -> 22 (virgin) -> -10 -> 12 -> -10 (minor loop closes)
    -> -22 (should follow the branch 22 -> -22 as if the minor loop had not
    happened) -> 22 (big loop closes) -> 28 (back on the virgin curve). The
    minor loop spans 22 um, much more than twice the smallest elastic limit, so
    some junctions yield in it and it is a true hysteresis loop. The
    path is driven at ``speed`` with ``step`` per sample; the contacts start
    with the plant's dwell age, so ageing during the loop is negligible.
    """
    params = plant_params(params)
    corners = as_finite_array("corners", corners, ndim=1)
    if corners.size != 8 or corners[0] != 0.0:
        raise ValueError("corners must hold 8 positions starting at 0: "
                         "0, top, low, minor top, low, bottom, top, beyond")
    x = piecewise_path(corners, step)
    # corners are visited in order: find them sequentially
    idx = [0]
    for c in corners[1:]:
        start = idx[-1] + 1
        idx.append(start + int(np.flatnonzero(np.isclose(x[start:], c, atol=1e-15, rtol=0))[0]))
    corner_index = np.array(idx)
    reference = piecewise_path([corners[0], corners[1], corners[5]], step)
    n = max(x.size, reference.size)
    paths = np.vstack([np.pad(x, (0, n - x.size), mode="edge"),
                       np.pad(reference, (0, n - reference.size), mode="edge")])
    model = AsperityModel(params)
    forces = model.drive(paths, step / speed)
    force = forces[0, :x.size]
    ref_force = forces[1, :reference.size]
    i_top, i_low, i_minor, i_back, i_bottom, i_top2, i_end = corner_index[1:]
    closure = abs(force[i_back] - force[i_low])
    # branch after the minor loop vs the reference branch at the same x (both descending)
    ref_branch = slice(reference.size - (i_bottom - i_low) - 1, reference.size)
    xs_ref, fs_ref = reference[ref_branch][::-1], ref_force[ref_branch][::-1]
    after = slice(i_back, i_bottom + 1)
    wiping = np.max(np.abs(force[after] - np.interp(x[after], xs_ref, fs_ref)))
    beyond = slice(i_top2, i_end + 1)
    virgin = model.virgin_curve(x[beyond])[0] + params.sigma2 * speed
    virgin_error = np.max(np.abs(force[beyond] - virgin))
    return PreslidingMemory(corners=corners, x=x, force=force, corner_index=corner_index,
                            reference_x=reference, reference_force=ref_force,
                            minor_loop_closure=float(closure), wiping_out_error=float(wiping),
                            virgin_return_error=float(virgin_error),
                            virgin_stiffness=float(model.virgin_stiffness()[0]),
                            static_force=float(model.virgin_static_force()[0]))


def plot_presliding_memory(res: PreslidingMemory) -> None:
    """Force vs displacement along the path (left) and a zoom on the minor loop (right)."""
    fig, axes = plt.subplots(1, 2, figsize=(8.5, 3.8))
    i = res.corner_index
    lo, hi = res.corners[2], res.corners[3]
    for ax in axes:
        ax.plot(res.x[: i[1] + 1] * UM, res.force[: i[1] + 1], color="k", label="virgin curve")
        ax.plot(res.x[i[1]: i[2] + 1] * UM, res.force[i[1]: i[2] + 1], color="C0", label="first reversal")
        ax.plot(res.x[i[2]: i[4] + 1] * UM, res.force[i[2]: i[4] + 1], color="C3", lw=1.8,
                label="minor loop")
        ax.plot(res.x[i[4]:] * UM, res.force[i[4]:], color="C0", ls="-.", label="after the minor loop")
        ax.plot(res.reference_x * UM, res.reference_force, color="C1", ls="--", lw=1.0,
                label="same surface, no minor loop")
        ax.set_xlabel("displacement (um)")
        ax.set_ylabel("friction force (N)")
    axes[0].set_title("presliding hysteresis")
    axes[0].legend(loc="lower right")
    sel = (res.x >= lo) & (res.x <= hi)
    pad = 0.1 * (hi - lo)
    axes[1].set_xlim((lo - pad) * UM, (hi + pad) * UM)
    axes[1].set_ylim(res.force[sel].min() - 0.05, res.force[sel].max() + 0.05)
    axes[1].set_title("zoom on the minor loop")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 2. steady sliding

@dataclass(frozen=True)
class SteadySliding:
    """Steady-sliding friction at prescribed constant speeds.

    ``speed`` (m/s, signed), ``force``: mean friction over the last part of
    the travel (N), ``fluctuation``: its standard deviation (N) from the
    birth and death of individual junctions. ``viscous``: ``sigma2 * speed``.
    """

    speed: np.ndarray
    force: np.ndarray
    fluctuation: np.ndarray
    viscous: np.ndarray
    travel: float
    averaged_from: float

    def curve(self, v) -> np.ndarray:
        """Interpolated steady-sliding force at speeds ``v`` (log-interpolation in |v|, odd in v)."""
        v = np.asarray(v, dtype=float)
        pos = self.speed > 0
        sp, fp = self.speed[pos], self.force[pos]
        order = np.argsort(sp)
        sp, fp = sp[order], fp[order]
        neg = self.speed < 0
        if np.any(neg):
            sn = -self.speed[neg]
            fn = -self.force[neg]
            on = np.argsort(sn)
            # the model is odd in v; average both signs where both were run
            fn_i = np.interp(np.log(sp), np.log(sn[on]), fn[on])
            fp = 0.5 * (fp + fn_i)
        mag = np.interp(np.log(np.maximum(np.abs(v), 1e-300)), np.log(sp), fp)
        return np.sign(v) * mag

    def table(self, params: AsperityParams) -> pd.DataFrame:
        """One row per positive speed (mm/s): force at +v and -v, its fluctuation, and the estimate.

        ``params`` are the parameters the run used; they give the simulation-free
        :meth:`AsperityParams.steady_sliding_estimate`. Assumes the speeds are
        symmetric (the default sweep), so the reversed negative speeds pair with
        the positive ones.
        """
        positive = self.speed > 0
        return pd.DataFrame({
            "speed (mm/s)": self.speed[positive] * MM,
            "friction (N)": self.force[positive],
            "friction at -v (N)": -self.force[~positive][::-1],
            "std (N)": self.fluctuation[positive],
            "estimate (steady-estimate) (N)": params.steady_sliding_estimate(self.speed[positive]),
        })


def steady_sliding(params: AsperityParams | None = None, speeds=None, travel: float = 3e-3,
                   step: float = 0.25e-6, averaged_from: float = 1e-3) -> SteadySliding:
    """Mean friction at constant speeds (one batched run per speed, same population).

    Each run travels ``travel`` with ``step`` displacement per sample (the
    time step is ``step / |v|``); the first ``averaged_from`` of travel lets
    the virgin population turn over (about ten contact sizes) and is dropped.
    Default speeds: 0.02 mm/s to 50 mm/s, both signs.
    """
    params = plant_params(params)
    if speeds is None:
        mags = np.geomspace(2e-5, 5e-2, 12)
        speeds = np.concatenate([-mags[::-1], mags])
    speeds = as_finite_array("speeds", speeds, ndim=1)
    if np.any(speeds == 0):
        raise ValueError("speeds must be non-zero")
    travel = positive("travel", travel)
    step = positive("step", step)
    if not 0 < averaged_from < travel:
        raise ValueError(f"averaged_from must be in (0, travel), got {averaged_from}")
    n = int(round(travel / step)) + 1
    x = np.sign(speeds)[:, None] * (np.arange(n) * step)[None, :]
    model = AsperityModel.from_seeds(params, [params.seed] * speeds.size)
    f = model.drive(x, step / np.abs(speeds))
    tail = f[:, int(round(averaged_from / step)):]
    return SteadySliding(speed=speeds, force=tail.mean(axis=1), fluctuation=tail.std(axis=1),
                         viscous=params.sigma2 * speeds, travel=travel, averaged_from=averaged_from)


def plot_steady_sliding(res: SteadySliding) -> None:
    """Steady-sliding force vs speed (log axis, both signs folded), with the fluctuation band."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.0, 3.6))
    pos, neg = res.speed > 0, res.speed < 0
    for sel, label, color, sgn in ((pos, "v > 0", "C0", 1.0), (neg, "v < 0 (sign flipped)", "C1", -1.0)):
        v, f, s = sgn * res.speed[sel] * MM, sgn * res.force[sel], res.fluctuation[sel]
        ax1.semilogx(v, f, "o-", color=color, ms=3, label=label)
        if sgn > 0:
            ax1.fill_between(v, f - s, f + s, color=color, alpha=0.2, label="+-1 std (junction noise)")
    ax1.semilogx(res.speed[pos] * MM, res.force[pos] - res.viscous[pos], "k:", lw=1.0,
                 label="without sigma2*v")
    ax1.set_xlabel("speed |v| (mm/s)")
    ax1.set_ylabel("friction force (N)")
    ax1.set_title("steady sliding")
    ax1.legend()
    ax2.plot(res.speed * MM, res.force, "o-", ms=3, color="C0")
    ax2.axhline(0.0, color="k", lw=0.5)
    ax2.set_xlabel("speed (mm/s)")
    ax2.set_ylabel("friction force (N)")
    ax2.set_title("both signs, linear axis")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 3. frictional lag

@dataclass(frozen=True)
class FrictionalLag:
    """Force-velocity loop under ``v = v0 + dv*sin(2 pi f t)``, averaged over populations and periods.

    ``phase`` (rad) bins one period; ``speed`` and ``force`` are the bin
    averages (m/s, N). ``loop_area = closed integral of F dv`` (W, i.e. N m/s):
    positive when the force is lower while decelerating. ``force_accelerating``
    and ``force_decelerating``: force as the speed passes ``v0`` going up
    (phase 0) and going down (phase pi). ``steady``: steady-sliding curve at the
    loop's speeds for reference.
    """

    mean_speed: float
    speed_amplitude: float
    frequency: float
    phase: np.ndarray
    speed: np.ndarray
    force: np.ndarray
    loop_area: float
    force_accelerating: float
    force_decelerating: float
    steady: SteadySliding
    n_populations: int

    def table(self) -> pd.DataFrame:
        """One row: loop area (N mm/s) and the force at ``v0`` accelerating and decelerating."""
        return pd.DataFrame({
            "loop area, closed integral of F dv (N mm/s)": [self.loop_area * MM],
            "force at v0, accelerating (N)": [self.force_accelerating],
            "force at v0, decelerating (N)": [self.force_decelerating],
        })


def frictional_lag(params: AsperityParams | None = None, mean_speed: float = 1e-3,
                   speed_amplitude: float = 0.8e-3, frequency: float = 2.0, periods: int = 4,
                   settle_travel: float = 1e-3, n_populations: int = 8, h: float = 1e-4,
                   n_bins: int = 40) -> FrictionalLag:
    """Unidirectional sliding with an oscillating speed; the force lags the speed.

    The contact first slides ``settle_travel`` at ``mean_speed`` so the
    population reaches steady sliding, then the speed oscillates for
    ``periods`` periods. ``n_populations`` surfaces (seeds from
    :func:`population_seeds`) run in one batch; their mean force is
    phase-averaged over the periods.
    """
    params = plant_params(params)
    v0, dv, freq = positive("mean_speed", mean_speed), positive("speed_amplitude", speed_amplitude), \
        positive("frequency", frequency)
    if dv >= v0:
        raise ValueError("speed_amplitude must be < mean_speed (the sliding must not reverse)")
    periods, n_bins = positive_int("periods", periods), positive_int("n_bins", n_bins)
    h = positive("h", h)
    t_settle = settle_travel / v0
    n_settle = int(round(t_settle / h))
    n_osc = int(round(periods / freq / h))
    t = np.arange(n_settle + n_osc + 1) * h
    tau = np.clip(t - n_settle * h, 0.0, None)
    omega = 2 * np.pi * freq
    x = v0 * t + dv / omega * (1.0 - np.cos(omega * tau))
    seeds = population_seeds(params, n_populations)
    model = AsperityModel.from_seeds(params, seeds)
    f = model.drive(np.tile(x, (seeds.size, 1)), h).mean(axis=0)
    # the force at sample k belongs to the step ending at t[k]: speed at mid-step
    k = np.arange(n_settle + 1, t.size)
    phase_mid = (omega * (tau[k] - 0.5 * h)) % (2 * np.pi)
    bins = np.minimum((phase_mid / (2 * np.pi) * n_bins).astype(int), n_bins - 1)
    count = np.bincount(bins, minlength=n_bins)
    force = np.bincount(bins, weights=f[k], minlength=n_bins) / count
    phase = (np.arange(n_bins) + 0.5) * 2 * np.pi / n_bins
    speed = v0 + dv * np.sin(phase)
    # closed integral F dv over the (periodic) binned loop, trapezoidal
    dspeed = np.roll(speed, -1) - speed
    area = float(np.sum(0.5 * (force + np.roll(force, -1)) * dspeed))
    # speed crosses v0 at phase 0 (rising) and pi (falling): interpolate periodically
    ph_ext = np.concatenate([phase - 2 * np.pi, phase, phase + 2 * np.pi])
    f_ext = np.tile(force, 3)
    f_up = float(np.interp(2 * np.pi, ph_ext, f_ext))
    f_down = float(np.interp(np.pi, ph_ext, f_ext))
    steady = steady_sliding(params, speeds=np.linspace(v0 - dv, v0 + dv, 5))
    return FrictionalLag(mean_speed=v0, speed_amplitude=dv, frequency=freq, phase=phase, speed=speed,
                         force=force, loop_area=area, force_accelerating=f_up,
                         force_decelerating=f_down, steady=steady, n_populations=int(seeds.size))


def plot_frictional_lag(res: FrictionalLag) -> None:
    """Force-velocity loop with arrows for the direction, and the steady-sliding curve."""
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    sp = np.append(res.speed, res.speed[0]) * MM
    fo = np.append(res.force, res.force[0])
    ax.plot(sp, fo, "o-", ms=2.5, color="C0", label="oscillating speed (phase average)")
    for i in (len(res.speed) // 8, 5 * len(res.speed) // 8):
        ax.annotate("", xy=(sp[i + 1], fo[i + 1]), xytext=(sp[i], fo[i]),
                    arrowprops=dict(arrowstyle="->", color="C0", lw=1.5))
    ax.plot(res.steady.speed * MM, res.steady.force, "s--", ms=4, color="k", label="steady sliding")
    ax.set_xlabel("speed (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.set_title(f"frictional lag, v = {res.mean_speed * MM:g} + {res.speed_amplitude * MM:g} "
                 f"sin(2 pi {res.frequency:g} t) mm/s")
    ax.legend()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 4. break-away force vs rate of force application

@dataclass(frozen=True)
class BreakAway:
    """Force ramps ``u = rate * t`` on the 1 kg mass (one batched run per rate, same virgin surface).

    ``break_away_force``: applied force when the displacement first exceeds
    ``break_away_displacement`` (N); ``break_away_time`` (s). Traces up to
    release (displacement twice the threshold): ``x``, ``u`` (lists per rate).
    ``static_force``: quasi-static capacity of the virgin population (N).
    """

    rate: np.ndarray
    break_away_force: np.ndarray
    break_away_time: np.ndarray
    break_away_displacement: float
    static_force: float
    x: list = field(repr=False)
    u: list = field(repr=False)

    def table(self) -> pd.DataFrame:
        """One row per rate: break-away force and time."""
        return pd.DataFrame({
            "rate (N/s)": self.rate,
            "break-away force (N)": self.break_away_force,
            "time to break away (s)": self.break_away_time,
        })


def break_away_vs_rate(params: AsperityParams | None = None, rates=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0),
                       mass: float = 1.0, h: float = 1e-4, break_away_displacement: float = 50e-6,
                       max_time: float = 10.0) -> BreakAway:
    """Break-away force as a function of the rate of the applied force (virgin surface).

    The plant integrator (:func:`frictionlib.plant.advance`, one step per
    call so the ramp is exact) moves every run of the batch; a run's force
    is released once its displacement passes twice the threshold, so a
    broken-away slider does not run off while the slow ramps are still
    loading. Break-away is where the displacement passes
    ``break_away_displacement``, well beyond the presliding range.
    """
    params = plant_params(params)
    rates = as_finite_array("rates", rates, ndim=1)
    if np.any(rates <= 0):
        raise ValueError("rates must be > 0")
    h, threshold = positive("h", h), positive("break_away_displacement", break_away_displacement)
    mass = np.array([positive("mass", mass)])
    model = AsperityModel(params)
    batch = rates.size
    state = model.initial_state(batch)
    x, v, f = np.zeros(batch), np.zeros(batch), np.zeros(batch)
    released = np.zeros(batch, dtype=bool)
    first = np.full(batch, -1)
    release_step = np.full(batch, -1)
    xs, us = [], []
    for k in range(int(round(max_time / h))):
        u = np.where(released, 0.0, rates * (k * h))   # held over the step [k h, (k+1) h]
        advance(model, state, x, v, f, u, mass, h, 1)
        xs.append(x.copy())
        us.append(u)
        first = np.where((first < 0) & (x > threshold), k, first)
        release_step = np.where(~released & (x > 2 * threshold), k + 1, release_step)
        released |= x > 2 * threshold
        if released.all():
            break
    if np.any(first < 0):
        raise RuntimeError("some ramps did not break away within max_time")
    xs, us = np.array(xs).T, np.array(us).T
    last = np.where(release_step > 0, release_step, us.shape[1])
    idx = np.arange(batch)
    return BreakAway(rate=rates, break_away_force=us[idx, first], break_away_time=first * h,
                     break_away_displacement=threshold,
                     static_force=float(model.virgin_static_force()[0]),
                     x=[xs[b, :last[b]] for b in range(batch)], u=[us[b, :last[b]] for b in range(batch)])


def plot_break_away(res: BreakAway) -> None:
    """Applied force vs displacement per rate, and the break-away force vs rate."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.0, 3.6))
    for b, rate in enumerate(res.rate):
        ax1.plot(res.x[b] * UM, res.u[b], lw=1.0, label=f"{rate:g} N/s")
    ax1.axvline(res.break_away_displacement * UM, color="k", ls=":", lw=1.0)
    ax1.set_xlabel("displacement (um)")
    ax1.set_ylabel("applied force (N)")
    ax1.set_title("force ramps")
    ax1.legend(fontsize=7)
    ax2.semilogx(res.rate, res.break_away_force, "o-", color="C3", label="break-away force")
    ax2.axhline(res.static_force, color="k", ls="--", lw=1.0, label="quasi-static capacity")
    ax2.set_xlabel("rate of applied force (N/s)")
    ax2.set_ylabel("break-away force (N)")
    ax2.set_title("break-away vs rate")
    ax2.legend()
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 5. static friction vs dwell time

@dataclass(frozen=True)
class DwellTime:
    """Slide-hold-slide at prescribed speed, batched over dwell times and surfaces.

    ``restart_force[i]``: friction after sliding resumes, averaged over the
    ``n_populations`` surfaces, for dwell ``dwell_time[i]``, against
    ``restart_travel``. ``peak_force``: its largest value within
    ``peak_window`` of travel (N). ``static_increase``: ``peak_force`` minus the
    peak without a dwell (same surfaces, same travel, so the junction
    noise cancels). ``sliding_force``: mean friction over the last 0.2 mm
    before the hold (N).
    """

    dwell_time: np.ndarray
    peak_force: np.ndarray
    static_increase: np.ndarray
    zero_dwell_peak: float
    sliding_force: float
    speed: float
    restart_travel: np.ndarray
    restart_force: np.ndarray
    n_populations: int

    def table(self) -> pd.DataFrame:
        """One row per dwell time: peak force on restart and its increase over no dwell."""
        return pd.DataFrame({
            "dwell (s)": self.dwell_time,
            "peak force on restart (N)": self.peak_force,
            "increase over no dwell (N)": self.static_increase,
        })


def dwell_time(params: AsperityParams | None = None, dwell_times=(0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0),
               speed: float = 1e-3, slide: float = 1e-3, reslide: float = 0.25e-3,
               peak_window: float = 0.1e-3, n_populations: int = 4, h: float = 2e-4) -> DwellTime:
    """Slide ``slide`` at ``speed``, stop for the dwell, slide ``reslide`` again; peak force on restart.

    A zero-dwell run is added as the baseline. One batch holds every
    (surface, dwell) pair; surfaces come from :func:`population_seeds`.
    """
    params = plant_params(params)
    dwell = as_finite_array("dwell_times", dwell_times, ndim=1)
    if np.any(dwell <= 0):
        raise ValueError("dwell_times must be > 0 (the zero-dwell baseline is added)")
    speed, h = positive("speed", speed), positive("h", h)
    all_dwell = np.concatenate([[0.0], dwell])
    n_slide = int(round(slide / speed / h))
    n_hold = np.round(all_dwell / h).astype(int)
    n_reslide = int(round(reslide / speed / h))
    n = n_slide + int(n_hold.max()) + n_reslide + 1
    k = np.arange(n)
    x = np.empty((all_dwell.size, n))
    for i, nh in enumerate(n_hold):
        moving = np.clip(k, 0, n_slide) + np.clip(k - n_slide - nh, 0, None)
        x[i] = speed * h * moving
    seeds = population_seeds(params, n_populations)
    model = AsperityModel.from_seeds(params, np.repeat(seeds, all_dwell.size))
    f = model.drive(np.tile(x, (seeds.size, 1)), h).reshape(seeds.size, all_dwell.size, n).mean(axis=0)
    restart = n_slide + n_hold
    restart_force = np.array([f[i, restart[i]: restart[i] + n_reslide + 1] for i in range(all_dwell.size)])
    n_window = int(round(peak_window / speed / h))
    peak = restart_force[:, 1: n_window + 1].max(axis=1)
    before = f[0, n_slide - int(round(0.2e-3 / speed / h)): n_slide + 1].mean()
    return DwellTime(dwell_time=dwell, peak_force=peak[1:], static_increase=peak[1:] - peak[0],
                     zero_dwell_peak=float(peak[0]), sliding_force=float(before), speed=speed,
                     restart_travel=np.arange(n_reslide + 1) * speed * h, restart_force=restart_force[1:],
                     n_populations=int(seeds.size))


def plot_dwell_time(res: DwellTime) -> None:
    """Force after restart for each dwell, and the peak (static) force vs dwell time."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.0, 3.6))
    for i, tw in enumerate(res.dwell_time):
        ax1.plot(res.restart_travel * UM, res.restart_force[i], lw=1.0, label=f"{tw:g} s")
    ax1.axhline(res.sliding_force, color="k", ls=":", lw=1.0)
    ax1.set_xlabel("travel after restart (um)")
    ax1.set_ylabel("friction force (N)")
    ax1.set_title("restart after a dwell")
    ax1.legend(fontsize=7, title="dwell")
    ax2.semilogx(res.dwell_time, res.peak_force, "o-", color="C3", label="peak force on restart")
    ax2.axhline(res.zero_dwell_peak, color="C3", ls="--", lw=1.0, label="peak without a dwell")
    ax2.axhline(res.sliding_force, color="k", ls=":", lw=1.0, label="mean sliding force before the hold")
    ax2.set_xlabel("dwell time (s)")
    ax2.set_ylabel("static friction (N)")
    ax2.set_title("static friction vs dwell")
    ax2.legend()
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 6. stick-slip through a spring

@dataclass(frozen=True)
class StickSlip:
    """Spring-driven slider at several drive speeds, without and with a dashpot.

    Arrays are ``(n_damping, n_speed)`` (traces ``(n_damping, n_speed, n_t)``).
    Over the analysed window (after ``settle`` seconds), with ``vbar`` the
    slider speed averaged over one period of the presliding resonance:
    ``stick_fraction`` = share of time with ``|vbar| < stick_speed_ratio * V``;
    ``speed_spread`` = ``(max vbar - min vbar) / V``; ``stick_slip`` = stick
    fraction above ``min_stick_fraction``. ``v``: the raw slider speed.
    """

    drive_speed: np.ndarray
    damping: np.ndarray
    spring_stiffness: float
    stick_fraction: np.ndarray
    speed_spread: np.ndarray
    stick_slip: np.ndarray
    t: np.ndarray
    v: np.ndarray
    settle: float
    stick_speed_ratio: float
    min_stick_fraction: float

    def table(self) -> pd.DataFrame:
        """One row per drive speed (mm/s); stick fraction and stick-slip flag per damping."""
        table = pd.DataFrame({"drive speed (mm/s)": self.drive_speed * MM})
        for c, damping in enumerate(self.damping):
            table[f"stick fraction, c = {damping:g} N s/m"] = self.stick_fraction[c]
            table[f"stick-slip, c = {damping:g}"] = self.stick_slip[c]
        return table


def stick_slip(params: AsperityParams | None = None,
               drive_speeds=(0.1e-3, 0.3e-3, 1e-3, 3e-3, 10e-3, 30e-3, 100e-3),
               dampings=(0.0, 10.0), spring_stiffness: float = 2000.0, duration: float = 5.0,
               settle: float = 2.0, preload: float = 1.0, mass: float = 1.0, h: float = 1e-4,
               stick_speed_ratio: float = 0.1, min_stick_fraction: float = 0.05) -> StickSlip:
    """Stick-slip at low drive speed, steady sliding at high drive speed (same surface in every run).

    One batch over every (damping, drive speed) pair. The spring starts
    preloaded with ``preload`` (below the static force) so the first slip
    comes early; the first ``settle`` seconds are not analysed. ``dampings``
    are dashpots in parallel with the spring (N s/m); 0 is the bare spring.
    """
    params = plant_params(params)
    speeds = as_finite_array("drive_speeds", drive_speeds, ndim=1)
    dampings = as_finite_array("dampings", dampings, ndim=1)
    if np.any(speeds <= 0):
        raise ValueError("drive_speeds must be > 0")
    if np.any(dampings < 0):
        raise ValueError("dampings must be >= 0")
    if not 0 < settle < duration:
        raise ValueError("settle must be in (0, duration)")
    model = AsperityModel(params)
    shape = (dampings.size, speeds.size)
    run_speed = np.broadcast_to(speeds, shape).ravel()
    run_damping = np.broadcast_to(dampings[:, None], shape).ravel()
    r = simulate_spring_drive(model, run_speed, spring_stiffness, duration, mass, h, preload, run_damping,
                              record_every=5)
    v = r["v"].reshape(shape + (-1,))
    # sticking is judged on the speed averaged over one period of the presliding
    # resonance sqrt(sum k / m): a stuck slider rings on its junctions at that
    # frequency, with a zero mean speed
    window = 2 * np.pi * np.sqrt(mass / model.virgin_stiffness()[0])
    dt = r["t"][1] - r["t"][0]
    w = max(1, int(round(window / dt)))
    x = r["x"].reshape(shape + (-1,))
    mean_speed = (x[..., w:] - x[..., :-w]) / (w * dt)
    analysed = r["t"][:-w] > settle
    ratio = mean_speed[..., analysed] / speeds[None, :, None]
    stick = np.mean(np.abs(ratio) < stick_speed_ratio, axis=-1)
    spread = ratio.max(axis=-1) - ratio.min(axis=-1)
    return StickSlip(drive_speed=speeds, damping=dampings, spring_stiffness=float(spring_stiffness),
                     stick_fraction=stick, speed_spread=spread, stick_slip=stick > min_stick_fraction,
                     t=r["t"], v=v, settle=settle, stick_speed_ratio=stick_speed_ratio,
                     min_stick_fraction=min_stick_fraction)


def plot_stick_slip(res: StickSlip) -> None:
    """Slider speed / drive speed over time: one row per drive speed, one column per damping."""
    n, nc = res.drive_speed.size, res.damping.size
    fig, axes = plt.subplots(n, nc, figsize=(4.0 * nc, 1.15 * n + 0.8), sharex=True, squeeze=False)
    for c in range(nc):
        for b in range(n):
            ax = axes[b, c]
            ax.plot(res.t, res.v[c, b] / res.drive_speed[b], lw=0.6, color="C0" if res.stick_slip[c, b] else "C2")
            state = "stick-slip" if res.stick_slip[c, b] else "no sticking"
            ax.set_title(f"c = {res.damping[c]:g} N s/m, V = {res.drive_speed[b] * MM:g} mm/s: {state}",
                         fontsize=7)
            ax.set_ylabel("v / V")
        axes[-1, c].set_xlabel("time (s)")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 7. friction vs velocity at small displacement (the paper's Figure 2)

@dataclass(frozen=True)
class PreslidingBand:
    """Friction vs velocity under a small sinusoidal motion, and the presliding band ``v1``.

    Definition used here (simple, stated): after each motion reversal, the
    presliding part lasts until the force first comes within ``tolerance``
    (N) of the steady-sliding curve ``F_ss(v)``; ``join_speed`` holds the speed
    at that moment for every half-cycle, and ``v1`` is the largest of them.
    Below ``v1`` the force is not a function of velocity. ``departure``:
    ``|F - F_ss(v)|`` per sample.
    """

    amplitude: float
    frequency: float
    t: np.ndarray
    v: np.ndarray
    force: np.ndarray
    steady_speed: np.ndarray
    steady_force: np.ndarray
    departure: np.ndarray
    tolerance: float
    join_speed: np.ndarray
    v1: float

    def table(self) -> pd.DataFrame:
        """One row (mm/s): ``v1``, the range of the per-half-cycle join speeds, the peak speed."""
        return pd.DataFrame({
            "v1 (mm/s)": [self.v1 * MM],
            "v1 per half-cycle, min (mm/s)": [self.join_speed.min() * MM],
            "v1 per half-cycle, max (mm/s)": [self.join_speed.max() * MM],
            "peak speed (mm/s)": [abs(self.v).max() * MM],
        })


def presliding_band(params: AsperityParams | None = None, amplitude: float = 0.5e-3, frequency: float = 1.0,
                    periods: int = 3, h: float = 1e-4, tolerance: float = 0.1) -> PreslidingBand:
    """Figure 2 of the paper: friction vs velocity for ``x = A sin(2 pi f t)``, with the band ``[-v1, v1]``.

    The first period (from the virgin state) is dropped. ``v1`` follows the
    definition in :class:`PreslidingBand`; the steady-sliding reference comes
    from :func:`steady_sliding` on the same surface.
    """
    params = plant_params(params)
    amplitude, frequency = positive("amplitude", amplitude), positive("frequency", frequency)
    periods, h = positive_int("periods", periods), positive("h", h)
    if periods < 2:
        raise ValueError("periods must be >= 2 (the first one is dropped)")
    tolerance = positive("tolerance", tolerance)
    n = int(round(periods / frequency / h)) + 1
    t = np.arange(n) * h
    x = amplitude * np.sin(2 * np.pi * frequency * t)
    f = AsperityModel(params).drive(x, h)
    v = np.diff(x, prepend=x[0]) / h
    vmax = 2 * np.pi * frequency * amplitude
    mags = np.geomspace(vmax / 300.0, vmax, 10)
    steady = steady_sliding(params, speeds=np.concatenate([-mags[::-1], mags]))
    departure = np.abs(f - steady.curve(v))
    keep = t > 1.0 / frequency
    # half-cycles: between sign changes of the velocity, inside the kept window
    sign = np.sign(v)
    starts = np.flatnonzero((sign[1:] != sign[:-1]) & (sign[1:] != 0)) + 1
    starts = starts[t[starts] > 1.0 / frequency - 0.5 * h]
    ends = np.append(starts[1:], n)
    join = []
    for a, b in zip(starts, ends):
        inside = np.flatnonzero(departure[a:b] <= tolerance)
        if inside.size:
            join.append(abs(v[a + inside[0]]))
    join = np.array(join)
    return PreslidingBand(amplitude=amplitude, frequency=frequency, t=t[keep], v=v[keep], force=f[keep],
                          steady_speed=steady.speed, steady_force=steady.force,
                          departure=departure[keep], tolerance=tolerance, join_speed=join,
                          v1=float(join.max()) if join.size else float("nan"))


def plot_presliding_band(res: PreslidingBand) -> None:
    """Friction vs velocity, steady-sliding curve, and the shaded presliding band ``[-v1, v1]``."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    lim = 1.15 * np.max(np.abs(res.force))
    ax.axvspan(-res.v1 * MM, res.v1 * MM, color="0.85", label=f"presliding band, v1 = {res.v1 * MM:.3g} mm/s")
    ax.plot(res.v * MM, res.force, color="C0", lw=0.8, label="asperity plant")
    ax.plot(res.steady_speed * MM, res.steady_force, "k--", lw=1.0, label="steady sliding")
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("velocity (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.set_title(f"friction vs velocity, x = {res.amplitude * MM:g} mm sin(2 pi {res.frequency:g} t)")
    ax.legend(loc="lower right")
    plotting.show(fig)


# ---------------------------------------------------------------------------
# 8. step-size convergence of the plant

@dataclass(frozen=True)
class StepSizeConvergence:
    """Loops of the 1 kg mass under ``u = U sin(2 pi f t)``, simulated at several plant steps.

    ``t`` common sample times; ``x``/``force`` have shape
    ``(n_steps, n_amplitudes, n_t)``. ``loop_change[i, a]``: largest
    ``|x_i - x_{i+1}|`` relative to the peak-to-peak displacement of amplitude
    ``a``, between step ``steps[i]`` and the next (smaller) one.
    """

    steps: np.ndarray
    force_amplitudes: np.ndarray
    frequency: float
    t: np.ndarray
    u: np.ndarray
    x: np.ndarray
    force: np.ndarray
    loop_change: np.ndarray

    def table(self) -> pd.DataFrame:
        """One row per halving (coarser step in ms), one column of ``loop_change`` per force amplitude."""
        change = pd.DataFrame(self.loop_change, columns=[f"U = {u:g} N" for u in self.force_amplitudes])
        change.insert(0, "step halved from (ms)", self.steps[:-1] * MM)
        return change


def step_size_convergence(params: AsperityParams | None = None, steps=(2e-4, 1e-4, 5e-5, 2.5e-5),
                          force_amplitudes=(1.2, 3.0), frequency: float = 2.0, periods: int = 2,
                          mass: float = 1.0) -> StepSizeConvergence:
    """Halve the plant step and compare the hysteresis loops (presliding and sliding amplitudes).

    The force rises smoothly, ``u = U sin(2 pi f t) (1 - exp(-20 f t))``, so
    the lightly damped presliding resonance (``sqrt(sum k / m)``) is hardly
    excited. One batched simulation (over amplitudes) per step size;
    different steps cannot share a batch.
    """
    params = plant_params(params)
    steps = as_finite_array("steps", steps, ndim=1)
    if steps.size < 2 or np.any(steps <= 0) or np.any(np.diff(steps) >= 0):
        raise ValueError("steps must be > 0 and decreasing, at least two")
    if not np.allclose(steps[0] / steps, np.round(steps[0] / steps)):
        raise ValueError("steps must divide the first (coarsest) step")
    amps = as_finite_array("force_amplitudes", force_amplitudes, ndim=1)
    if np.any(amps <= 0):
        raise ValueError("force_amplitudes must be > 0")
    frequency = positive("frequency", frequency)
    duration = positive_int("periods", periods) / frequency
    t = np.arange(int(round(duration / steps[0])) + 1) * steps[0]
    model = AsperityModel(params)

    def force_history(time):
        return amps[:, None] * (np.sin(2 * np.pi * frequency * time) * (1 - np.exp(-20 * frequency * time)))

    xs, fs = [], []
    for h in steps:
        every = int(round(steps[0] / h))
        th = np.arange((t.size - 1) * every) * h   # u held over the step starting at th
        r = simulate_open_loop(model, force_history(th), mass, h)
        zero = np.zeros((amps.size, 1))
        xs.append(np.concatenate([zero, r["x"][:, every - 1::every]], axis=1))
        fs.append(np.concatenate([zero, r["f"][:, every - 1::every]], axis=1))
    x, force = np.array(xs), np.array(fs)
    span = x[-1].max(axis=-1) - x[-1].min(axis=-1)
    change = np.max(np.abs(np.diff(x, axis=0)), axis=-1) / span[None, :]
    return StepSizeConvergence(steps=steps, force_amplitudes=amps, frequency=frequency, t=t,
                               u=force_history(t), x=x, force=force, loop_change=change)


def plot_step_size(res: StepSizeConvergence) -> None:
    """Friction force vs displacement per step size, one panel per force amplitude."""
    na = res.force_amplitudes.size
    fig, axes = plt.subplots(1, na, figsize=(4.0 * na, 3.6), squeeze=False)
    for a in range(na):
        ax = axes[0, a]
        span = np.ptp(res.x[-1, a])
        scale, unit = (UM, "um") if span < 1e-3 else (MM, "mm")
        for i, h in enumerate(res.steps):
            ax.plot(res.x[i, a] * scale, res.force[i, a], lw=1.0, ls="-" if i == 0 else "--",
                    label=f"h = {h * 1e3:g} ms")
        ax.set_xlabel(f"displacement ({unit})")
        ax.set_ylabel("friction force (N)")
        ax.set_title(f"U = {res.force_amplitudes[a]:g} N, largest change "
                     f"{100 * res.loop_change[:, a].max():.2g} %")
        ax.legend()
    fig.tight_layout()
    plotting.show(fig)
