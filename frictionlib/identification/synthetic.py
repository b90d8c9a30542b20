"""Simulated records with known friction, to validate the record identification before it meets real data.

:func:`reciprocating_motion` builds the motion of the reciprocating
tribometer (``data/external/tribometer``): strokes of ``stroke`` metres in
alternating directions, each starting at ``speeds[0]`` and changing to
``speeds[1]`` after ``switch_fraction`` of the stroke (the measured record
does so at the end of its transition), with raised-cosine speed ramps of
``ramp_time`` and dwells of ``dwell`` seconds at the ends. It is built at the
fine step ``period/substeps`` with the acceleration held over each sample
interval (the speed linear between samples, as for a stage under a digital
controller), and every stroke is scaled to cover exactly ``stroke``.

:func:`simulate_record` drives a friction model along that fine motion
(:meth:`~frictionlib.friction.base.FrictionModel.drive`), samples every
``substeps``-th step, adds white position noise of ``position_noise_std`` and
rounds the position to ``position_resolution``, and adds white force noise of
``force_noise_std``, all from ``seed``. With a mass it
records the drive force ``u = m*a + F`` instead of the friction, with ``a`` the
mean acceleration over the following sample interval and ``F`` the friction's
mean over it: the force a digital controller holds over that interval to
produce the motion while the friction acts continuously.

The book's settings (the tribometer's sampling, stroke, dwells, speeds,
position resolution and force noise, and the seeds) are in
``data/synthetic_tribometer.json``.

:func:`stroke_motion` builds the motion of an ordinary servo log instead
(:class:`StrokeMotion`): strokes that each hold a sequence of constant-speed
plateaus (one cruise, several speed levels in one stroke, or the levels spread
over the strokes), raised-cosine ramps between them, dwells between strokes,
and the stroke directions repeating ``directions`` (alternating for a
reciprocating axis, ``(1, 1, -1, -1)`` for start-stop moves that stop and go
on in the same direction). :data:`PROFILES` holds one of each kind, at slow
and fast sampling; ``simulate_record(..., offset=...)`` adds a constant force
(a gravity or cable load) to the drive force.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..friction.base import FrictionModel
from ..params import ParameterSet
from .. import validation
from ..validation import nonnegative, positive, positive_int
from .records import MotionRecord

__all__ = ["ReciprocatingMotion", "reciprocating_motion", "StrokeMotion", "stroke_motion", "simulate_record",
           "PROFILES", "SYNTHETIC_FILE"]

#: the parameter file of the book's simulated tribometer records
SYNTHETIC_FILE = "synthetic_tribometer.json"


@dataclass(frozen=True)
class ReciprocatingMotion(ParameterSet):
    """A tribometer-like motion (SI; module docstring).

    Parameters
    ----------
    period
        sampling period of the record [s]
    substeps
        simulation steps per sample
    stroke
        stroke length [m]
    dwell
        rest at each end [s]
    n_strokes
        strokes (alternating, first one +)
    speeds
        the two speeds of each stroke [m/s]
    switch_fraction
        share of the stroke at ``speeds[0]``
    ramp_time
        duration of every speed change [s]
    lead_in
        rest before the first stroke [s]
    """

    period: float = 0.005
    substeps: int = 10
    stroke: float = 229e-6
    dwell: float = 1.0
    n_strokes: int = 16
    speeds: tuple = (2.0e-4, 2.5e-4)
    switch_fraction: float = 0.35
    ramp_time: float = 0.01
    lead_in: float = 0.5

    def __post_init__(self):
        for name in ("period", "stroke", "ramp_time"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("dwell", "lead_in"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        for name in ("substeps", "n_strokes"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
        speeds = tuple(float(s) for s in self.speeds)
        if len(speeds) != 2 or min(speeds) <= 0:
            raise ValueError(f"speeds must be two positive speeds [m/s], got {self.speeds!r}")
        object.__setattr__(self, "speeds", speeds)
        f = float(self.switch_fraction)
        if not 0 < f < 1:
            raise ValueError(f"switch_fraction must be in (0, 1), got {self.switch_fraction!r}")
        object.__setattr__(self, "switch_fraction", f)
        if self.ramp_time * max(speeds) * 3 > self.stroke:
            raise ValueError("ramp_time is too long for the stroke: the speed ramps would cover the whole stroke")

    @property
    def step(self) -> float:
        """The fine simulation step [s]."""
        return self.period / self.substeps


def _ramp(v0: float, v1: float, duration: float, h: float) -> np.ndarray:
    """A raised-cosine speed change (continuous acceleration), mean speed ``(v0 + v1)/2``."""
    n = max(int(round(duration / h)), 1)
    return v0 + (v1 - v0) * 0.5 * (1.0 - np.cos(np.pi * np.arange(1, n + 1) / n))


def reciprocating_motion(motion: ReciprocatingMotion) -> tuple[np.ndarray, np.ndarray]:
    """(time, position) of the motion at the fine step ``motion.step``; the position starts at 0."""
    validation.instance("motion", motion, ReciprocatingMotion)
    h = motion.step
    va, vb = motion.speeds
    L, f, tr = motion.stroke, motion.switch_fraction, motion.ramp_time
    # distance at the first speed after its ramp-in, at the second before its ramp-out
    cruise_a = max(f * L - 0.5 * va * tr - 0.25 * (va + vb) * tr, 0.0)
    cruise_b = max((1 - f) * L - 0.25 * (va + vb) * tr - 0.5 * vb * tr, 0.0)
    profile = np.concatenate([_ramp(0.0, va, tr, h), np.full(int(round(cruise_a / (va * h))), va),
                              _ramp(va, vb, tr, h), np.full(int(round(cruise_b / (vb * h))), vb),
                              _ramp(vb, 0.0, tr, h)])
    # the acceleration is held over each sample interval (a stage under a digital controller): the speed is
    # linear between the samples
    m = motion.substeps
    n_samples = int(np.ceil(profile.size / m))
    coarse = np.concatenate([[0.0], np.pad(profile, (0, n_samples * m - profile.size))[m - 1::m]])
    profile = np.interp(np.arange(1, n_samples * m + 1), m * np.arange(n_samples + 1), coarse)
    profile *= L / (profile.sum() * h)              # exactly one stroke (it starts and ends at rest)
    rest = np.zeros(m * int(round(motion.dwell / motion.period)))
    parts = [np.zeros(m * int(round(motion.lead_in / motion.period)))]
    for k in range(motion.n_strokes):
        parts += [(1.0 if k % 2 == 0 else -1.0) * profile, rest]
    velocity = np.concatenate([[0.0], *parts])     # at the fine instants; linear in between
    position = np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1])) * h])
    return h * np.arange(position.size), position


@dataclass(frozen=True)
class StrokeMotion(ParameterSet):
    """A servo axis' motion (SI; module docstring).

    Parameters
    ----------
    period
        sampling period [s]
    substeps
        simulation steps per sample
    plateaus
        per stroke, the speeds [m/s] of its plateaus in order (a tuple of tuples; the strokes repeat it
        cyclically)
    plateau_time
        duration of each plateau [s]
    ramp_time
        duration of every speed change [s]
    dwell
        rest between strokes [s]
    lead_in
        rest before the first stroke [s]
    n_strokes
        strokes
    directions
        their directions, repeated
    """

    period: float = 0.005
    substeps: int = 10
    plateaus: tuple = ((0.02, 0.05, 0.1),)
    plateau_time: float = 1.0
    ramp_time: float = 0.05
    dwell: float = 0.5
    lead_in: float = 0.5
    n_strokes: int = 6
    directions: tuple = (1, -1)

    def __post_init__(self):
        for name in ("period", "plateau_time", "ramp_time"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("dwell", "lead_in"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        for name in ("substeps", "n_strokes"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
        plateaus = tuple(tuple(positive("plateaus", v) for v in stroke) for stroke in self.plateaus)
        if not plateaus or not all(plateaus):
            raise ValueError(f"plateaus must hold at least one stroke of at least one speed, got {self.plateaus!r}")
        object.__setattr__(self, "plateaus", plateaus)
        directions = tuple(int(d) for d in self.directions)
        if not directions or any(d not in (1, -1) for d in directions):
            raise ValueError(f"directions must be a non-empty sequence of +1 and -1, got {self.directions!r}")
        object.__setattr__(self, "directions", directions)

    @property
    def step(self) -> float:
        """The fine simulation step [s]."""
        return self.period / self.substeps


def stroke_motion(motion: StrokeMotion) -> tuple[np.ndarray, np.ndarray]:
    """(time, position) of the motion at the fine step ``motion.step``; the position starts at 0. The
    acceleration is held over each sample interval, as in :func:`reciprocating_motion`."""
    validation.instance("motion", motion, StrokeMotion)
    h, m = motion.step, motion.substeps
    parts = [np.zeros(m * int(round(motion.lead_in / motion.period)))]
    rest = np.zeros(m * int(round(motion.dwell / motion.period)))
    for k in range(motion.n_strokes):
        speeds = (0.0, *motion.plateaus[k % len(motion.plateaus)], 0.0)
        profile = []
        for j in range(1, len(speeds)):
            profile.append(_ramp(speeds[j - 1], speeds[j], motion.ramp_time, h))
            if j < len(speeds) - 1:
                profile.append(np.full(int(round(motion.plateau_time / h)), speeds[j]))
        profile = np.concatenate(profile)
        n_samples = int(np.ceil(profile.size / m))
        coarse = np.concatenate([[0.0], np.pad(profile, (0, n_samples * m - profile.size))[m - 1::m]])
        profile = np.interp(np.arange(1, n_samples * m + 1), m * np.arange(n_samples + 1), coarse)
        parts += [motion.directions[k % len(motion.directions)] * profile, rest]
    velocity = np.concatenate([[0.0], *parts])
    position = np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1])) * h])
    return h * np.arange(position.size), position


#: stroke profiles of an ordinary servo log (module docstring), plateaus inside a stroke at 200 Hz, one speed
#: per stroke at several speeds, start-stop moves, slow (25 Hz) and fast (2 kHz) sampling
PROFILES = {
    "plateaus in a stroke": StrokeMotion(period=0.005, plateaus=((0.02, 0.05, 0.1),), n_strokes=6),
    "one speed per stroke": StrokeMotion(period=0.005, plateaus=((0.02,), (0.02,), (0.05,), (0.05,), (0.1,), (0.1,)),
                                         plateau_time=1.5, n_strokes=12),
    "start-stop moves": StrokeMotion(period=0.002, plateaus=((0.05,), (0.1,)), plateau_time=0.8,
                                     directions=(1, 1, -1, -1), n_strokes=8, dwell=0.3),
    "slow sampling": StrokeMotion(period=0.04, substeps=40, plateaus=((0.03,), (0.03,), (0.1,), (0.1,)),
                                  plateau_time=4.0, ramp_time=0.3, dwell=1.0, n_strokes=8),
    "fast sampling": StrokeMotion(period=0.0005, substeps=4, plateaus=((0.02, 0.05, 0.1),), plateau_time=0.6,
                                  ramp_time=0.03, dwell=0.2, n_strokes=4),
    "Stribeck levels": StrokeMotion(period=0.005, plateaus=((0.002, 0.004, 0.008, 0.016, 0.032, 0.064),),
                                    plateau_time=0.8, ramp_time=0.05, n_strokes=6),
}


def simulate_record(model: FrictionModel, time, position, substeps: int, position_resolution: float,
                    force_noise_std: float, seed: int, mass: float | None = None, position_noise_std: float = 0.0,
                    name: str = "simulated record", offset: float = 0.0) -> tuple[MotionRecord, np.ndarray]:
    """Drive ``model`` along the fine motion, sample it and add the measurement effects (module docstring).

    Returns ``(record, true_friction)``: the record (measured friction, or the drive force when ``mass``
    is given; both plus ``offset``, a constant force) and the noise-free friction at the record's samples.
    """
    validation.instance("model", model, FrictionModel)
    if model.n_param_rows != 1:
        raise ValueError(f"model must hold one parameter row, got {model.n_param_rows}")
    substeps = positive_int("substeps", substeps)
    resolution = nonnegative("position_resolution", position_resolution)
    noise = nonnegative("force_noise_std", force_noise_std)
    position_noise = nonnegative("position_noise_std", position_noise_std)
    seed = validation.seed("seed", seed)
    offset = validation.finite("offset", offset)
    time = np.asarray(time, dtype=float)
    position = np.asarray(position, dtype=float)
    h = float(time[1] - time[0])
    friction = model.drive(position, h)
    pick = np.arange(0, position.size, substeps)
    rng = np.random.default_rng(seed)
    x = position[pick] + position_noise * rng.standard_normal(pick.size)
    if resolution > 0:
        x = resolution * np.round(x / resolution)
    true_friction = friction[pick]
    force = true_friction + offset + noise * rng.standard_normal(pick.size)
    if mass is None:
        record = MotionRecord(time=time[pick], position=x, friction=force, name=name)
    else:
        # the force a digital controller holds over [t_k, t_k+1) to produce this motion: m times the
        # acceleration over that interval (held there by reciprocating_motion)
        step = np.diff(position)                    # trapezoids of a speed linear between the fine instants
        velocity = np.zeros(position.size)
        for j in range(1, position.size):            # the speed at each fine instant, from the steps
            velocity[j] = 2.0 * step[j - 1] / h - velocity[j - 1]
        sampled = velocity[pick]
        acceleration = np.concatenate([np.diff(sampled) / (substeps * h), [0.0]])
        # the friction acts continuously while the force is held: over [t_k, t_k+1) the held force balances
        # m a_k plus the friction's mean over the interval (the fine steps k m + 1 .. (k + 1) m)
        fine = np.concatenate([friction[1:], np.repeat(friction[-1], substeps)])
        mean_friction = fine[:pick.size * substeps].reshape(pick.size, substeps).mean(axis=1)
        drive = mean_friction + offset + noise * rng.standard_normal(pick.size)
        record = MotionRecord(time=time[pick], position=x, drive_force=drive + positive("mass", mass) * acceleration,
                              name=name)
    return record, true_friction
