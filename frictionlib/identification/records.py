"""Friction identification from an arbitrary record: the record, its settings, the regimes, the mass.

Chapter 7 identifies the SMC variables from three designed experiments
(:mod:`~frictionlib.identification.smc_variables`). A user of a real stage
mostly has a log of whatever the stage did. This module and its companions
take such a log, a :class:`MotionRecord` (time, position and the drive force
``u`` or a directly measured friction force), and identify what the book
needs from it:

- here: the record, its settings, the friction estimate and the regimes
  (:func:`segment_record`);
- :mod:`~frictionlib.identification.inverse_dynamics`: the moving mass, when
  it is not given;
- :mod:`~frictionlib.identification.static_maps`: Coulomb + viscous and
  Stribeck maps, per direction when the data show an asymmetry;
- :mod:`~frictionlib.identification.model_fit`: GMS and LuGre fitted by
  simulation-error minimisation, and their validation on other records;
- :mod:`~frictionlib.identification.record_smc`: the SMC variables
  ``F_s, f_p, f_s, v1`` and :func:`~frictionlib.identification.record_smc.identify_record`,
  which runs everything.

Sign convention: ``u = m*xddot + F``, with the friction ``F`` resisting
motion (the sign of the velocity in steady sliding), as in the book's plant.
Units: SI for a linear record (m, N, kg); a rotary record is in rad, N m and
kg m^2 (``position_unit``/``force_unit`` label the tables). Thresholds are
relative to the record (fractions of its speed scale or friction level), so
the same settings serve both.

Friction estimate. With the Savitzky-Golay smoother ``S_k`` of
:func:`~frictionlib.identification.smc_variables.estimate_friction`
(window ``smoothing_window``, order ``smoothing_order``): velocity ``S1[x]``,
acceleration ``S2[x]``, friction ``S0[F_measured]`` when the record holds a
measured friction force, else ``S0[u] - m S2[x]``.

Regimes (:func:`segment_record`). The speed scale ``V`` is the 95th percentile
of ``|v|``. A sample *moves* when ``|v| > dwell_fraction*V``; a *dwell* is a
run of non-moving samples at least two smoothing windows long. The direction
is the sign of the last sample with ``|v| > reversal_fraction*V`` (a
hysteresis, so noise at rest is no reversal); a *reversal* is a change of
that direction. A *stroke* is the motion in one direction: from its *onset*
(the last sample, before the direction is established, whose velocity is not
yet in the new direction) to its last moving sample. The stroke's *plateau*
is the median of ``F*direction`` over the last quarter of the stroke; the
*transition* (presliding after a reversal, or the virgin loading after a start
from rest) runs from the onset to the first sample where ``F*direction``
comes within ``transition_tolerance*|plateau|`` of it *and* the tangent
stiffness ``dF/dx`` (moving faster than the reversal threshold) has fallen
below ``stiffness_fraction`` of the secant stiffness since the onset (force
change over displacement): the knee where the elastic presliding gives way to
sliding, also when its last elements are soft. On a noisy or coarsely sampled
record the tangent stiffness is too noisy for a small fraction;
``stiffness_fraction = 1`` keeps only the condition that the force no longer
stiffens. A stroke whose last two quarters have medians further apart than
that tolerance is still changing and never reaches sliding. *Sliding
segments* are the rest of each stroke, one smoothing window clear of the
transition and of the stroke's end, cut into pieces of near constant speed:
consecutive one-window blocks whose mean speed stays within
``speed_tolerance`` of the piece's first block; pieces shorter than
``sliding_blocks`` windows are dropped.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..params import ParameterSet
from ..validation import (as_finite_array, fraction, instance, nonnegative, nonnegative_int, positive,
                          positive_int)
from .smc_variables import MeasuredRuns, check_shared_settings, estimate_friction

#: the record's time steps may differ from their median by this fraction
TIME_STEP_TOLERANCE = 1e-3
#: a record must span at least this many smoothing windows
MIN_WINDOWS = 20
#: the units a record may be in: position unit -> its force unit (SI, linear or rotary; the tables label the
#: mass from them)
RECORD_UNITS = {"m": "N", "rad": "N m"}


@dataclass(frozen=True, eq=False)
class MotionRecord:
    """A uniformly sampled record of a moving part.

    time : (n,) increasing, uniform [s]
    position : (n,) [m] (or [rad])
    drive_force : (n,) the force that drives the part, ``u`` [N] (or motor torque [N m]); ``None`` if absent
    friction : (n,) a directly measured friction force [N], same sign convention as the module's; ``None`` if absent
    position_unit, force_unit : labels of the units ("m", "N" or "rad", "N m")
    name : a label for tables
    position_resolution : the position's quantisation step; ``None``: read from the record
        (:attr:`resolution`)

    At least one of ``drive_force`` and ``friction`` is needed.
    """

    time: object
    position: object
    drive_force: object = None
    friction: object = None
    position_unit: str = "m"
    force_unit: str = "N"
    name: str = "record"
    position_resolution: float | None = None

    def __post_init__(self):
        time = as_finite_array("time", self.time, ndim=1)
        if time.size < 3:
            raise ValueError(f"time must hold at least 3 samples, got {time.size}")
        steps = np.diff(time)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ValueError(f"time must increase: sample {k} ({time[k]:g} s) follows {time[k - 1]:g} s")
        period = float(np.median(steps))
        off = np.flatnonzero(np.abs(steps - period) > TIME_STEP_TOLERANCE * period)
        if off.size:
            k = int(off[0]) + 1
            raise ValueError(f"time must be uniformly sampled: step {k} is {steps[k - 1]:g} s, the period "
                             f"{period:g} s ({off.size} irregular steps; resample or cut the record)")
        arrays = {"time": time}
        for name in ("position", "drive_force", "friction"):
            value = getattr(self, name)
            if value is None:
                arrays[name] = None
                continue
            arr = as_finite_array(name, value, ndim=1)
            if arr.shape != time.shape:
                raise ValueError(f"{name} must have the shape of time {time.shape}, got {arr.shape}")
            arrays[name] = arr
        if arrays["position"] is None:
            raise ValueError("position is required")
        if arrays["drive_force"] is None and arrays["friction"] is None:
            raise ValueError("drive_force or friction is required (the force that drives the part, or a measured "
                             "friction force)")
        for name, arr in arrays.items():
            if arr is not None:
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        for name in ("position_unit", "force_unit", "name"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"{name} must be a str, got {type(getattr(self, name)).__name__}")
        if self.position_unit not in RECORD_UNITS:
            raise ValueError(f"position_unit must be one of {sorted(RECORD_UNITS)} (SI, linear or rotary; convert the "
                             f"record), got {self.position_unit!r}")
        if self.force_unit != RECORD_UNITS[self.position_unit]:
            raise ValueError(f"force_unit must be {RECORD_UNITS[self.position_unit]!r} for a record in "
                             f"{self.position_unit!r}, got {self.force_unit!r}")
        if self.position_resolution is not None:
            object.__setattr__(self, "position_resolution", nonnegative("position_resolution",
                                                                        self.position_resolution))

    @property
    def resolution(self) -> float:
        """The position's quantisation step: ``position_resolution`` if given, else the smallest non-zero
        position step when at least 95 % of the non-zero steps are whole multiples of it (within 1 %), else 0."""
        if self.position_resolution is not None:
            return self.position_resolution
        steps = np.abs(np.diff(self.position))
        steps = steps[steps > 0]
        if steps.size == 0:
            return 0.0
        q = float(steps.min())
        ratio = steps / q
        return q if np.mean(np.abs(ratio - np.round(ratio)) < 0.01) >= 0.95 else 0.0

    @property
    def period(self) -> float:
        return float(np.median(np.diff(self.time)))

    @property
    def n_samples(self) -> int:
        return int(self.time.size)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def speed_unit(self) -> str:
        return f"{self.position_unit}/s"

    @property
    def has_measured_friction(self) -> bool:
        return self.friction is not None

    def take(self, index, name: str | None = None) -> "MotionRecord":
        """The samples ``index`` (a slice or contiguous indices) as a new record."""
        pick = lambda a: None if a is None else a[index]  # noqa: E731
        return MotionRecord(time=self.time[index], position=self.position[index],
                            drive_force=pick(self.drive_force), friction=pick(self.friction),
                            position_unit=self.position_unit, force_unit=self.force_unit,
                            name=name or self.name, position_resolution=self.position_resolution)

    def part(self, start: float, stop: float, name: str | None = None) -> "MotionRecord":
        """The samples with ``start <= time <= stop`` [s]."""
        keep = np.flatnonzero((self.time >= float(start)) & (self.time <= float(stop)))
        if keep.size < 3:
            raise ValueError(f"start={start!r}, stop={stop!r} select {keep.size} samples of {self.name} "
                             f"({self.time[0]:g} s to {self.time[-1]:g} s); at least 3 are needed")
        return self.take(slice(keep[0], keep[-1] + 1), name)

    def split(self, fraction: float = 0.5) -> tuple["MotionRecord", "MotionRecord"]:
        """The record cut in two at ``fraction`` of its samples: ``(first, second)``."""
        fraction = positive("fraction", fraction)
        if fraction >= 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        k = int(round(fraction * self.n_samples))
        return (self.take(slice(0, k), f"{self.name} (first {fraction:.0%})"),
                self.take(slice(k, None), f"{self.name} (last {1 - fraction:.0%})"))


@dataclass(frozen=True)
class RecordSettings(ParameterSet):
    """How a record is identified (module docstrings of this package for each definition).

    mass : moving mass [kg] ([kg m^2] for a rotary record); ``None``: estimated (needs a drive force),
        ignored when the record holds a measured friction force
    smoothing_window, smoothing_order : Savitzky-Golay window [s] and order (2..4)
    dwell_fraction, reversal_fraction : speed thresholds of rest and of a new direction (fractions of
        the record's speed scale)
    transition_tolerance, stiffness_fraction : a transition ends within this fraction of the stroke's
        plateau, once the tangent stiffness has fallen below this fraction of the secant stiffness
    speed_tolerance : speed spread allowed within a sliding segment (fraction)
    sliding_blocks : blocks (bootstrap units) of each sliding segment, each at least one window
    band_quantile : the SMC's sliding band edges are these quantiles of ``|F|`` per segment
    v1_statistic : how the branch values of ``v1`` are reduced ("median", "mean", "max")
    stribeck_min_speed_ratio, stribeck_min_points : speeds a Stribeck map needs (fastest/slowest per
        direction, number of sliding points); stribeck_delta : its fixed exponent
    n_elements : GMS elements of the fit
    fit_offset : fit a constant force offset with GMS and LuGre (sensor zero, a gravity load)
    fit_models : fit GMS and LuGre in :func:`~frictionlib.identification.record_smc.identify_record`
    n_bootstrap : replicates of the bootstrap intervals (maps, mass, SMC variables)
    n_model_bootstrap : replicates of the residual block bootstrap of the GMS and LuGre fits (0: none)
    bootstrap_seed : seed of every bootstrap (from the caller's configuration)
    confidence : level of the percentile intervals
    """

    mass: float | None = None
    smoothing_window: float = 0.05
    smoothing_order: int = 2
    dwell_fraction: float = 0.05
    reversal_fraction: float = 0.25
    transition_tolerance: float = 0.1
    stiffness_fraction: float = 0.05
    speed_tolerance: float = 0.1
    sliding_blocks: int = 4
    band_quantile: float = 0.01
    v1_statistic: str = "median"
    stribeck_min_speed_ratio: float = 3.0
    stribeck_min_points: int = 6
    stribeck_delta: float = 2.0
    n_elements: int = 4
    fit_offset: bool = True
    fit_models: bool = True
    n_bootstrap: int = 200
    n_model_bootstrap: int = 0
    bootstrap_seed: int = 0
    confidence: float = 0.95

    def __post_init__(self):
        if self.mass is not None:
            object.__setattr__(self, "mass", positive("mass", self.mass))
        object.__setattr__(self, "smoothing_window", positive("smoothing_window", self.smoothing_window))
        check_shared_settings(self)
        for name in ("dwell_fraction", "reversal_fraction", "transition_tolerance", "speed_tolerance"):
            object.__setattr__(self, name, fraction(name, getattr(self, name)))
        stiffness = positive("stiffness_fraction", self.stiffness_fraction)
        if stiffness > 1:
            raise ValueError(f"stiffness_fraction must be in (0, 1], got {stiffness}")
        object.__setattr__(self, "stiffness_fraction", stiffness)
        if self.dwell_fraction >= self.reversal_fraction:
            raise ValueError(f"dwell_fraction ({self.dwell_fraction}) must be below reversal_fraction "
                             f"({self.reversal_fraction})")
        ratio = positive("stribeck_min_speed_ratio", self.stribeck_min_speed_ratio)
        if ratio <= 1:
            raise ValueError(f"stribeck_min_speed_ratio must be > 1, got {ratio}")
        object.__setattr__(self, "stribeck_min_speed_ratio", ratio)
        points = positive_int("stribeck_min_points", self.stribeck_min_points)
        if points < 5:
            raise ValueError(f"stribeck_min_points must be >= 5 (4 Stribeck parameters and a residual), got {points}")
        object.__setattr__(self, "stribeck_min_points", points)
        object.__setattr__(self, "stribeck_delta", positive("stribeck_delta", self.stribeck_delta))
        object.__setattr__(self, "n_elements", positive_int("n_elements", self.n_elements))
        for name in ("fit_offset", "fit_models"):
            instance(name, getattr(self, name), bool)
        object.__setattr__(self, "n_model_bootstrap", nonnegative_int("n_model_bootstrap", self.n_model_bootstrap))
        if 0 < self.n_model_bootstrap < 10:
            raise ValueError(f"n_model_bootstrap must be 0 or an integer >= 10, got {self.n_model_bootstrap}")

    def window_samples(self, period: float) -> int:
        """Odd number of samples of the smoothing window at ``period`` (the rule of chapter 7's settings)."""
        from .smc_variables import IdentificationSettings

        return IdentificationSettings(smoothing_window=self.smoothing_window,
                                      smoothing_order=self.smoothing_order).window_samples(period)


def check_settings(settings) -> RecordSettings:
    return RecordSettings() if settings is None else instance("settings", settings, RecordSettings)


def check_record(record, settings: RecordSettings) -> int:
    """Refuse a record the smoother cannot support; return the window length in samples."""
    instance("record", record, MotionRecord)
    period = record.period
    needed = settings.smoothing_order + 3
    if settings.smoothing_window / period < needed - 1:
        raise ValueError(f"record {record.name!r}: sampling too coarse for the smoothing window: period "
                         f"{period:g} s, window {settings.smoothing_window:g} s holds fewer than {needed} samples; "
                         f"give a smoothing_window of at least {(needed - 1) * period:g} s or a finer record")
    w = settings.window_samples(period)
    if record.n_samples < MIN_WINDOWS * w:
        raise ValueError(f"record {record.name!r} too short: {record.n_samples} samples ({record.duration:g} s); "
                         f"need at least {MIN_WINDOWS} smoothing windows ({MIN_WINDOWS * w} samples)")
    if np.ptp(record.position) == 0:
        raise ValueError(f"record {record.name!r}: the position never changes (no motion)")
    return w


# ---------------------------------------------------------------------------------------------
# friction estimate and regimes

@dataclass(frozen=True, eq=False)
class Strokes:
    """Per stroke: ``direction`` (+-1), ``onset``, ``transition_end``, ``stop`` (sample indices; the
    transition is ``[onset, transition_end)``), ``after_reversal`` (False for a start from rest),
    ``reaches_sliding``, ``plateau`` (median ``F*direction`` of the last quarter)."""

    direction: np.ndarray
    onset: np.ndarray
    transition_end: np.ndarray
    stop: np.ndarray
    after_reversal: np.ndarray
    reaches_sliding: np.ndarray
    plateau: np.ndarray

    @property
    def n(self) -> int:
        return int(self.direction.size)


@dataclass(frozen=True, eq=False)
class Segmentation:
    """The regimes of a record (definitions in the module docstring).

    velocity, acceleration, friction : the smoothed estimates (n,)
    mass : the mass used for the friction (``None`` when the friction was measured)
    window : smoothing window [samples]; speed_scale : the 95th percentile of ``|v|``
    direction : (n,) the hysteresis direction (0 before the first motion)
    strokes : :class:`Strokes`
    sliding : DataFrame ``start``, ``stop`` (exclusive), ``stroke``, ``direction``, ``speed``
    dwells : DataFrame ``start``, ``stop`` (exclusive), ``duration_s``
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    friction: np.ndarray
    mass: float | None
    window: int
    speed_scale: float
    direction: np.ndarray
    strokes: Strokes
    sliding: pd.DataFrame
    dwells: pd.DataFrame
    period: float
    moving_speed: float

    @property
    def n_reversals(self) -> int:
        return int(self.strokes.after_reversal.sum())

    def regimes(self) -> np.ndarray:
        """Per sample: "dwell" (at rest), "transition", "sliding" or "moving" (the rest: settling, stopping), as an
        object array."""
        label = np.full(self.velocity.size, "moving", dtype=object)
        label[np.abs(self.velocity) <= self.moving_speed] = "dwell"
        for a, b in zip(self.dwells["start"], self.dwells["stop"]):
            label[a:b] = "dwell"
        s = self.strokes
        for a, b in zip(s.onset, s.transition_end):
            label[a:b] = "transition"
        for a, b in zip(self.sliding["start"], self.sliding["stop"]):
            label[a:b] = "sliding"
        return label

    def table(self) -> pd.DataFrame:
        """Counts of the regimes (samples and share of the record), reversals and strokes."""
        labels = self.regimes()
        rows = [{"item": name, "count": int(np.sum(labels == name)), "share": float(np.mean(labels == name))}
                for name in ("sliding", "transition", "dwell", "moving")]
        rows += [{"item": "sliding segments", "count": len(self.sliding), "share": np.nan},
                 {"item": "dwells", "count": len(self.dwells), "share": np.nan},
                 {"item": "strokes", "count": self.strokes.n, "share": np.nan},
                 {"item": "reversals", "count": self.n_reversals, "share": np.nan}]
        return pd.DataFrame(rows).astype({"item": object})


def _smoothed(record: MotionRecord, settings: RecordSettings):
    """(velocity, acceleration, smoothed force): S1[x], S2[x] and S0 of the measured friction or of u."""
    force = record.friction if record.has_measured_friction else record.drive_force
    est = estimate_friction(MeasuredRuns(record.position, force, record.period), mass=1.0,
                            smoothing_window=settings.smoothing_window, smoothing_order=settings.smoothing_order)
    return est.velocity[0], est.acceleration[0], est.force[0]


def _hysteresis_direction(velocity: np.ndarray, threshold: float) -> np.ndarray:
    sign = np.where(velocity > threshold, 1, np.where(velocity < -threshold, -1, 0))
    last = np.maximum.accumulate(np.where(sign != 0, np.arange(sign.size), -1))
    return np.where(last >= 0, sign[np.maximum(last, 0)], 0).astype(np.int8)


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and (exclusive) stops of the runs of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return edges[::2], edges[1::2]


def _strokes(position, velocity, friction, direction, moving_speed, fast_speed, period, settings) -> Strokes:
    n = velocity.size
    tolerance = settings.transition_tolerance
    fast = np.abs(velocity) > fast_speed
    stiffness = np.full(n, np.nan)                 # tangent stiffness dF/dx where the speed allows it
    stiffness[fast] = np.gradient(friction, period)[fast] / velocity[fast]
    starts = np.flatnonzero(np.diff(direction.astype(int), prepend=0) != 0)   # first sample of each direction
    starts = starts[direction[starts] != 0]
    out = {k: [] for k in ("direction", "onset", "transition_end", "stop", "after_reversal", "reaches_sliding",
                           "plateau")}
    for i, r in enumerate(starts):
        d = int(direction[r])
        limit = starts[i - 1] if i > 0 else 0
        back = np.flatnonzero(velocity[limit:r] * d <= moving_speed)
        onset = limit + int(back[-1]) if back.size else limit
        end = starts[i + 1] if i + 1 < starts.size else n
        ahead = np.flatnonzero(velocity[r:end] * d > moving_speed)
        stop = r + int(ahead[-1]) + 1 if ahead.size else r + 1
        level = friction[onset:stop] * d
        q = max(level.size // 4, 1)
        plateau = float(np.median(level[-q:]))
        tol = tolerance * abs(plateau)
        # steady at the end: the last two quarters have medians within the tolerance
        reaches = level.size >= 8 and bool(abs(plateau - np.median(level[-2 * q:-q])) <= tol)
        travel = np.abs(position[onset:stop] - position[onset])
        with np.errstate(divide="ignore", invalid="ignore"):
            secant = np.where(travel > 0, (level - level[0]) / travel, np.nan)
        soft = np.nan_to_num(stiffness[onset:stop], nan=np.inf) <= settings.stiffness_fraction * secant
        inside = np.flatnonzero((level >= plateau - tol) & soft & (secant > 0))
        transition_end = onset + int(inside[0]) if (reaches and inside.size) else stop
        for key, value in (("direction", d), ("onset", onset), ("transition_end", transition_end), ("stop", stop),
                           ("after_reversal", i > 0), ("reaches_sliding", reaches and inside.size > 0),
                           ("plateau", plateau)):
            out[key].append(value)
    return Strokes(**{k: np.array(v) for k, v in out.items()})


def _sliding_segments(velocity, strokes: Strokes, w: int, settings: RecordSettings) -> pd.DataFrame:
    rows = []
    min_blocks = settings.sliding_blocks
    for k in range(strokes.n):
        if not strokes.reaches_sliding[k]:
            continue
        a, b = int(strokes.transition_end[k]) + w, int(strokes.stop[k]) - w
        n_blocks = (b - a) // w
        if n_blocks < min_blocks:
            continue
        speeds = velocity[a:a + n_blocks * w].reshape(n_blocks, w).mean(axis=1)
        first = 0
        for j in range(1, n_blocks + 1):
            if j == n_blocks or abs(speeds[j] - speeds[first]) > settings.speed_tolerance * abs(speeds[first]):
                if j - first >= min_blocks and speeds[first] * strokes.direction[k] > 0:
                    start, stop = a + first * w, a + j * w
                    rows.append({"start": start, "stop": stop, "stroke": k, "direction": int(strokes.direction[k]),
                                 "speed": float(velocity[start:stop].mean())})
                first = j
    return pd.DataFrame(rows, columns=["start", "stop", "stroke", "direction", "speed"]).astype(
        {"start": int, "stop": int, "stroke": int, "direction": int})


def segment_record(record: MotionRecord, settings: RecordSettings | None = None,
                   mass: float | None = None) -> Segmentation:
    """The friction estimate and the regimes of ``record`` (definitions in the module docstring).

    ``mass`` (or ``settings.mass``) is used for a record with a drive force; ``None`` there means
    inertia neglected (the first pass of :func:`estimate_mass`).
    """
    settings = check_settings(settings)
    w = check_record(record, settings)
    velocity, acceleration, force = _smoothed(record, settings)
    if record.has_measured_friction:
        mass, friction = None, force
    else:
        mass = settings.mass if mass is None else positive("mass", mass)
        friction = force - (mass or 0.0) * acceleration
    speed_scale = float(np.quantile(np.abs(velocity), 0.95))
    if speed_scale <= 0:
        raise ValueError(f"record {record.name!r}: no motion (the 95th percentile of |v| is 0)")
    moving_speed = settings.dwell_fraction * speed_scale
    direction = _hysteresis_direction(velocity, settings.reversal_fraction * speed_scale)
    strokes = _strokes(record.position, velocity, friction, direction, moving_speed,
                       settings.reversal_fraction * speed_scale,
                       record.period, settings)
    sliding = _sliding_segments(velocity, strokes, w, settings)
    starts, stops = _runs(np.abs(velocity) <= moving_speed)
    long = (stops - starts) >= 2 * w
    dwells = pd.DataFrame({"start": starts[long], "stop": stops[long],
                           "duration_s": (stops[long] - starts[long]) * record.period})
    return Segmentation(velocity=velocity, acceleration=acceleration, friction=friction, mass=mass, window=w,
                        speed_scale=speed_scale, direction=direction, strokes=strokes, sliding=sliding,
                        dwells=dwells, period=record.period, moving_speed=moving_speed)


def require_regimes(record: MotionRecord, seg: Segmentation) -> None:
    """Refuse a record without a reversal or without sliding, saying what is missing."""
    if seg.n_reversals == 0:
        raise ValueError(f"record {record.name!r} has no velocity reversal (the motion keeps one direction beyond "
                         f"{seg.speed_scale:g} {record.speed_unit} * reversal_fraction): presliding, f_s and v1 need "
                         "at least one reversal")
    if len(seg.sliding) == 0:
        raise ValueError(f"record {record.name!r} has no sliding: no stroke reaches a steady friction at near-"
                         "constant speed for sliding_blocks smoothing windows after its transition; record longer "
                         "strokes or lower sliding_blocks")
