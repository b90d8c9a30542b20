"""Sliding: the Stribeck curve that contact ageing produces, frictional lag, break-away and dwell time.

Prescribed motion (``model.drive``) for the curves that are functions of a
prescribed speed (the asperity model depends on time only through contact
ageing, so a step can be chosen per run to keep the displacement per step
fixed); the 1 kg mass under a force ramp (:func:`frictionlib.plant.advance`)
for break-away. Populations beyond the plant's own come from
:func:`~frictionlib.book.ch02_friction_models.phenomena.common.population_seeds`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from frictionlib.friction.base import FrictionModel
from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.plant import advance
from frictionlib.units import MM
from frictionlib.validation import as_finite_array, positive, positive_int
from frictionlib.book.ch02_friction_models.phenomena.common import check_plant, population_seeds

__all__ = ["SteadySliding", "steady_sliding", "FrictionalLag", "frictional_lag", "BreakAway",
           "break_away_vs_rate", "DwellTime", "dwell_time"]


# ---------------------------------------------------------------------------
# steady sliding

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
            "friction at $+v$ (N)": self.force[positive],
            "friction at $-v$, sign flipped (N)": -self.force[~positive][::-1],
            "junction noise, standard deviation (N)": self.fluctuation[positive],
            "renewal estimate (N)": params.steady_sliding_estimate(self.speed[positive]),
        })

    def steepest_fall(self) -> tuple[float, float]:
        """The two neighbouring positive speeds [m/s] between which the force falls fastest per decade of speed."""
        pos = np.sort(self.speed[self.speed > 0])
        if pos.size < 2:
            raise ValueError("steepest_fall needs at least two positive speeds")
        per_decade = np.diff(self.curve(pos)) / np.diff(np.log10(pos))
        i = int(np.argmin(per_decade))
        return float(pos[i]), float(pos[i + 1])

    def slope(self, v_low: float, v_high: float) -> float:
        """Mean slope of the steady-sliding curve between two speeds of one sign, ``dF/dv`` [N s/m]."""
        v_low, v_high = float(v_low), float(v_high)
        if v_low == v_high or v_low * v_high <= 0:
            raise ValueError(f"v_low and v_high must be two different speeds of one sign, got {v_low}, {v_high}")
        return float((self.curve(v_high) - self.curve(v_low)) / (v_high - v_low))


def steady_sliding(params, speeds=None, travel: float = 3e-3,
                   step: float = 0.25e-6, averaged_from: float = 1e-3) -> SteadySliding:
    """Mean friction at constant speeds (one batched run per speed, same population).

    ``params`` : the asperity plant's :class:`AsperityParams`, or any one-surface
    :class:`~frictionlib.friction.base.FrictionModel` (an asperity model of one
    parameter row is run as its parameters). Each run travels ``travel`` with
    ``step`` displacement per sample (the time step is ``step / |v|``); the first
    ``averaged_from`` of travel lets the virgin population turn over (about ten
    contact sizes) and is dropped. Default speeds: 0.02 mm/s to 50 mm/s, both signs.
    """
    if isinstance(params, AsperityModel) and params.n_param_rows == 1:
        params = params.params
    model = params if isinstance(params, FrictionModel) else None
    if model is None:
        params = check_plant(params)
    elif model.n_param_rows != 1 or model.viscous_coefficient() is None:
        raise ValueError("params must be AsperityParams or a friction model of one surface that states its "
                         "viscous coefficient")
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
    if model is None:
        f = AsperityModel.from_seeds(params, [params.seed] * speeds.size).drive(x, step / np.abs(speeds))
        viscous = params.sigma2
    else:  # one drive per speed: the generic model takes one step length per call
        f = np.stack([model.drive(row, step / abs(v)) for row, v in zip(x, speeds)])
        viscous = float(model.viscous_coefficient()[0])
    tail = f[:, int(round(averaged_from / step)):]
    return SteadySliding(speed=speeds, force=tail.mean(axis=1), fluctuation=tail.std(axis=1),
                         viscous=viscous * speeds, travel=travel, averaged_from=averaged_from)


# ---------------------------------------------------------------------------
# frictional lag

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
    periods: int

    def table(self) -> pd.DataFrame:
        """One row: loop area (N mm/s) and the force at ``v0`` accelerating and decelerating."""
        return pd.DataFrame({
            "loop area $\\oint F\\,dv$ (N mm/s)": [self.loop_area * MM],
            "force at $v_0$, accelerating (N)": [self.force_accelerating],
            "force at $v_0$, decelerating (N)": [self.force_decelerating],
        })


def frictional_lag(params: AsperityParams, mean_speed: float = 1e-3,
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
    params = check_plant(params)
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
                         force_decelerating=f_down, steady=steady, n_populations=int(seeds.size),
                         periods=periods)


# ---------------------------------------------------------------------------
# break-away force vs rate of force application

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


def break_away_vs_rate(params: AsperityParams, rates=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0),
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
    params = check_plant(params)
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


# ---------------------------------------------------------------------------
# static friction vs dwell time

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
    slide: float
    peak_window: float

    def table(self) -> pd.DataFrame:
        """One row per dwell time: peak force on restart and its increase over no dwell."""
        return pd.DataFrame({
            "dwell (s)": self.dwell_time,
            "peak force on restart (N)": self.peak_force,
            "increase over no dwell (N)": self.static_increase,
        })


def dwell_time(params: AsperityParams, dwell_times=(0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0),
               speed: float = 1e-3, slide: float = 1e-3, reslide: float = 0.25e-3,
               peak_window: float = 0.1e-3, n_populations: int = 4, h: float = 2e-4) -> DwellTime:
    """Slide ``slide`` at ``speed``, stop for the dwell, slide ``reslide`` again; peak force on restart.

    A zero-dwell run is added as the baseline. One batch holds every
    (surface, dwell) pair; surfaces come from :func:`population_seeds`.
    """
    params = check_plant(params)
    dwell = as_finite_array("dwell_times", dwell_times, ndim=1)
    if np.any(dwell <= 0):
        raise ValueError("dwell_times must be > 0 (the zero-dwell baseline is added)")
    speed, h = positive("speed", speed), positive("h", h)
    slide, reslide = positive("slide", slide), positive("reslide", reslide)
    peak_window = positive("peak_window", peak_window)
    if peak_window > reslide:
        raise ValueError(f"peak_window ({peak_window} m) must not exceed reslide ({reslide} m)")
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
                     n_populations=int(seeds.size), slide=slide, peak_window=peak_window)
