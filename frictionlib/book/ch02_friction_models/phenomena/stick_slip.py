"""Stick-slip: the 1 kg mass pulled through a spring (and a dashpot) across the asperity plant.

One batch runs every (damping, drive speed) pair on the same surface with the
plant integrator (:func:`frictionlib.plant.simulate_spring_drive`). A stuck
slider rings on its junctions at the presliding resonance ``sqrt(sum k_i/m)``
with a zero mean speed, so sticking and the size of the stick-slip
oscillation are judged on the slider speed averaged over one period of that
resonance, ``vbar``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.plant import simulate_spring_drive
from frictionlib.units import MM
from frictionlib.validation import as_finite_array, positive
from frictionlib.book.ch02_friction_models.phenomena.common import check_plant

__all__ = ["DRIVE_SPEEDS", "StickSlip", "stick_slip"]

#: drive speeds of the book's sweep [m/s]: 13 log-spaced speeds from 0.1 to 100 mm/s
DRIVE_SPEEDS = tuple(np.geomspace(0.1e-3, 100e-3, 13).tolist())


@dataclass(frozen=True)
class StickSlip:
    """Spring-driven slider at several drive speeds ``V``, without and with a dashpot.

    Arrays are ``(n_damping, n_speed)``; ``mean_speed`` is ``(n_damping, n_speed, n_t)``
    at the times ``t``. Over the analysed window (after ``settle`` seconds):
    ``stick_fraction`` = share of time with ``|vbar| < stick_speed_ratio * V``;
    ``speed_swing`` = ``(max vbar - min vbar) / V``, the size of the stick-slip
    oscillation (about 0 in steady sliding); ``stick_slip`` = stick fraction
    above ``min_stick_fraction``. ``window`` [s]: the averaging window of ``vbar``.
    ``preload`` [N]: the spring force at the start; ``duration`` [s] of every run.
    ``presliding_stiffness`` (sum k_i, N/m), ``sigma2`` (N s/m) and
    ``smallest_elastic_limit`` (the smallest elastic limit of the aged virgin
    contacts, m) describe the surface.
    """

    drive_speed: np.ndarray
    damping: np.ndarray
    spring_stiffness: float
    preload: float
    duration: float
    mass: float
    stick_fraction: np.ndarray
    speed_swing: np.ndarray
    stick_slip: np.ndarray
    t: np.ndarray
    mean_speed: np.ndarray
    window: float
    settle: float
    stick_speed_ratio: float
    min_stick_fraction: float
    presliding_stiffness: float
    sigma2: float
    smallest_elastic_limit: float

    def table(self) -> pd.DataFrame:
        """One row per drive speed (mm/s): the stick fraction and the speed swing per damping."""
        table = pd.DataFrame({"drive speed $V$ (mm/s)": self.drive_speed * MM})
        for c, damping in enumerate(self.damping):
            table[f"stuck share, $c$ = {damping:g} N s/m"] = self.stick_fraction[c]
            table[f"speed swing, $c$ = {damping:g} N s/m"] = self.speed_swing[c]
        return table

    def index(self, damping: float, speed: float) -> tuple[int, int]:
        """The (damping, speed) indices of the run with that damping and the drive speed within 1 % of ``speed``."""
        c = np.flatnonzero(np.isclose(self.damping, damping, rtol=1e-12, atol=1e-12))
        b = np.flatnonzero(np.isclose(self.drive_speed, speed, rtol=1e-2, atol=0.0))
        if c.size == 0 or b.size == 0:
            raise ValueError(f"no run with damping {damping!r} and drive speed {speed!r}")
        return int(c[0]), int(b[0])

    def last_sticking_speed(self, damping: float) -> float:
        """The highest drive speed with stick-slip for ``damping`` (NaN if none)."""
        c, _ = self.index(damping, self.drive_speed[0])
        sticking = self.drive_speed[self.stick_slip[c]]
        return float(sticking.max()) if sticking.size else float("nan")

    def first_steady_speed(self, damping: float) -> float:
        """The lowest drive speed above every stick-slip run for ``damping`` (NaN if the fastest still sticks)."""
        last = self.last_sticking_speed(damping)
        above = self.drive_speed[self.drive_speed > last] if np.isfinite(last) else self.drive_speed
        return float(above.min()) if above.size else float("nan")

    @property
    def presliding_frequency(self) -> float:
        """``sqrt(sum k_i / m) / 2 pi`` [Hz], the ringing of a stuck slider."""
        return float(np.sqrt(self.presliding_stiffness / self.mass) / (2 * np.pi))

    @property
    def presliding_damping_ratio(self) -> float:
        """``sigma2 / (2 sqrt(sum k_i m))``: the viscous damping of that ringing."""
        return float(self.sigma2 / (2 * np.sqrt(self.presliding_stiffness * self.mass)))

    @property
    def spring_damping_ratio(self) -> float:
        """``sigma2 / (2 sqrt(k_s m))``: the bare spring and mass, damped only by the viscous friction."""
        return float(self.sigma2 / (2 * np.sqrt(self.spring_stiffness * self.mass)))


def stick_slip(params: AsperityParams, drive_speeds=DRIVE_SPEEDS, dampings=(0.0, 10.0),
               spring_stiffness: float = 2000.0, duration: float = 5.0, settle: float = 2.0,
               preload: float = 1.0, mass: float = 1.0, h: float = 1e-4, stick_speed_ratio: float = 0.1,
               min_stick_fraction: float = 0.05) -> StickSlip:
    """Stick-slip at low drive speed, steady sliding at high drive speed (same surface in every run).

    One batch over every (damping, drive speed) pair. The spring starts
    preloaded with ``preload`` (below the static force) so the first slip
    comes early; the first ``settle`` seconds are not analysed. ``dampings``
    are dashpots in parallel with the spring (N s/m); 0 is the bare spring.
    """
    params = check_plant(params)
    speeds = as_finite_array("drive_speeds", drive_speeds, ndim=1)
    dampings = as_finite_array("dampings", dampings, ndim=1)
    if speeds.size == 0 or np.any(speeds <= 0):
        raise ValueError("drive_speeds must be > 0")
    if dampings.size == 0 or np.any(dampings < 0):
        raise ValueError("dampings must be >= 0")
    duration, settle = positive("duration", duration), positive("settle", settle)
    if settle >= duration:
        raise ValueError(f"settle ({settle} s) must be shorter than duration ({duration} s)")
    mass = positive("mass", mass)
    model = AsperityModel(params)
    shape = (dampings.size, speeds.size)
    run_speed = np.broadcast_to(speeds, shape).ravel()
    run_damping = np.broadcast_to(dampings[:, None], shape).ravel()
    r = simulate_spring_drive(model, run_speed, spring_stiffness, duration, mass, h, preload, run_damping,
                              record_every=5)
    stiffness = float(model.virgin_stiffness()[0])
    window = 2 * np.pi * np.sqrt(mass / stiffness)
    dt = r["t"][1] - r["t"][0]
    w = max(1, int(round(window / dt)))
    x = r["x"].reshape(shape + (-1,))
    mean_speed = (x[..., w:] - x[..., :-w]) / (w * dt)
    t_mean = r["t"][:-w] + 0.5 * w * dt           # the middle of each averaging window
    analysed = r["t"][:-w] > settle
    ratio = mean_speed[..., analysed] / speeds[None, :, None]
    stick = np.mean(np.abs(ratio) < stick_speed_ratio, axis=-1)
    swing = ratio.max(axis=-1) - ratio.min(axis=-1)
    return StickSlip(drive_speed=speeds, damping=dampings, spring_stiffness=float(spring_stiffness), mass=mass,
                     preload=float(preload), duration=duration, stick_fraction=stick, speed_swing=swing,
                     stick_slip=stick > min_stick_fraction,
                     t=t_mean, mean_speed=mean_speed, window=w * dt, settle=settle,
                     stick_speed_ratio=stick_speed_ratio, min_stick_fraction=min_stick_fraction,
                     presliding_stiffness=stiffness, sigma2=params.sigma2,
                     smallest_elastic_limit=_smallest_elastic_limit(model, params))


def _smallest_elastic_limit(model: AsperityModel, params: AsperityParams) -> float:
    """The smallest elastic limit among the virgin junctions, aged ``initial_age`` [m]."""
    limits = model.state_dict(model.initial_state(1))["yield_deflection"]
    return float(limits.min() * params.aging_factor(params.initial_age))
