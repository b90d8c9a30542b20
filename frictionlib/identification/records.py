"""Friction identification from an arbitrary record: the record, its settings, the regimes, the mass.

Chapter 7 identifies the SMC variables from three designed experiments
(:mod:`~frictionlib.identification.smc_variables`). A user of a real stage
mostly has a log of whatever the stage did. This module and its companions
take such a log, a :class:`~frictionlib.identification.motion_record.MotionRecord` (time, position and the drive force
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
:func:`~frictionlib.identification.designed_runs.estimate_friction`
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
yet in the new direction) to its last moving sample; a move that starts again
in the same direction after a dwell (a start-stop move) is a stroke of its
own, a start from rest, not a reversal.

Steady pieces. From a start sample on, the stroke is cut into blocks of one
smoothing window; a *steady piece* is a run of consecutive blocks whose mean
speeds stay within ``speed_tolerance`` of the run's first block, in the
stroke's direction and faster than the moving threshold. A stroke may hold any number of them (one cruise, speed
plateaus inside the stroke, a start-stop move), at any speeds.

Transition. The stroke's *reference level* is the median of ``F*direction``
over the second half of its first steady piece (from the onset on, at least
two blocks) in which the friction is steady: the medians of that half's two
halves differ by at most ``transition_tolerance`` of the level. The
*transition* (presliding after a reversal, or the virgin loading after a
start from rest) runs from the onset to the first sample where
``F*direction`` comes within ``transition_tolerance*|level|`` of the
reference level *and* the tangent stiffness ``dF/dx`` (moving faster than
the reversal threshold) has fallen below ``stiffness_fraction`` of the secant
stiffness since the onset (force change over displacement): the knee where
the elastic presliding gives way to sliding, also when its last elements are
soft. On a coarsely sampled record the tangent stiffness is noise; by default
(``stiffness_fraction=None``) the fraction is 0.05 when the smoothing window
holds at least :data:`FINE_WINDOW` samples and 1 (only the condition that the
force no longer stiffens) otherwise. A stroke without such a piece, or
without such a sample, never reaches sliding; one whose friction is at the
reference level from its onset on has no transition (it ends at the onset). The stroke's *plateau* (a
summary) is the median of ``F*direction`` over its last quarter.

*Sliding segments* are the steady pieces of each stroke from one smoothing
window after the transition's end to one window before the stroke's end;
pieces shorter than ``sliding_blocks`` windows are dropped.

Smoothing window. ``smoothing_window=None`` (the default) takes
:data:`DEFAULT_WINDOW` seconds, or ``smoothing_order + 3`` samples on a
record sampled so coarsely that this is longer (the fewest samples that
identify a second derivative with a residual).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..params import ParameterSet
from ..validation import fraction, instance, nonnegative_int, positive, positive_int
from .designed_runs import IdentificationSettings, MeasuredRuns, check_shared_settings, estimate_friction
from .motion_record import TIME_STEP_TOLERANCE, MotionRecord  # noqa: F401  (MotionRecord: imported from here too)

__all__ = ["RecordSettings", "check_settings", "check_record", "Strokes", "Segmentation", "segment_record",
           "steady_pieces", "DEFAULT_WINDOW", "FINE_WINDOW", "NOISE_ROUGHNESS", "KNEE_STIFFNESS", "MIN_WINDOWS"]

#: the smoothing window [s] when none is given (on a record that is not sampled too coarsely for it)
DEFAULT_WINDOW = 0.05
#: with ``stiffness_fraction=None``, a window of at least this many samples uses the tangent-stiffness test
FINE_WINDOW = 9
#: a position whose second differences vary more than this times its first differences is noise (white noise
#: gives sqrt(3)), not a sampled motion (the shipped and simulated records: 0.006 to 0.19)
NOISE_ROUGHNESS = 0.5
#: the stiffness fraction of the knee test on a finely sampled record (``stiffness_fraction=None``)
KNEE_STIFFNESS = 0.05

#: a record must span at least this many smoothing windows
MIN_WINDOWS = 20


@dataclass(frozen=True)
class RecordSettings(ParameterSet):
    """How a record is identified (module docstrings of this package for each definition).

    Parameters
    ----------
    mass
        moving mass [kg] ([kg m^2] for a rotary record); ``None``: estimated (needs a drive force), ignored when
        the record holds a measured friction force
    smoothing_window, smoothing_order
        Savitzky-Golay window [s] (``None``: :data:`DEFAULT_WINDOW`, longer on a coarse record; module
        docstring) and order (2..4)
    dwell_fraction, reversal_fraction
        speed thresholds of rest and of a new direction (fractions of the record's speed scale)
    transition_tolerance, stiffness_fraction
        a transition ends within this fraction of the stroke's reference level, once the tangent stiffness has
        fallen below this fraction of the secant stiffness (``None``: chosen from the sampling, module
        docstring)
    speed_tolerance
        speed spread allowed within a steady piece (fraction); also the width of a speed level of the static
        maps
    sliding_blocks
        blocks (bootstrap units) of each sliding segment, each at least one window
    band_quantile
        the SMC's sliding band edges are these quantiles of ``|F|`` per segment
    v1_statistic
        how the branch values of ``v1`` are reduced ("median", "mean", "max")
    stribeck_min_speed_ratio, stribeck_min_levels, stribeck_min_points
        what a Stribeck map needs (fastest/slowest speed level, distinct speed levels and sliding points per
        group)
    stribeck_delta
        its fixed exponent
    selection_level
        significance level of the F-tests that choose the maps (Stribeck against Coulomb + viscous, the
        direction models; :mod:`~frictionlib.identification.map_selection`)
    min_presliding_samples
        a presliding distance shorter than this many samples of travel is not resolved
    n_elements
        GMS elements of the fit
    fit_offset
        fit a constant force offset with GMS and LuGre (sensor zero, a gravity load)
    fit_models
        fit GMS and LuGre in :func:`~frictionlib.identification.record_smc.identify_record`
    n_bootstrap
        replicates of the bootstrap intervals (maps, mass, SMC variables)
    n_model_bootstrap
        replicates of the residual block bootstrap of the GMS and LuGre fits (0: none)
    bootstrap_seed
        seed of every bootstrap (from the caller's configuration)
    confidence
        level of the percentile intervals
    """

    mass: float | None = None
    smoothing_window: float | None = None
    smoothing_order: int = 2
    dwell_fraction: float = 0.05
    reversal_fraction: float = 0.1
    transition_tolerance: float = 0.1
    stiffness_fraction: float | None = None
    speed_tolerance: float = 0.1
    sliding_blocks: int = 4
    band_quantile: float = 0.01
    v1_statistic: str = "median"
    stribeck_min_speed_ratio: float = 3.0
    stribeck_min_levels: int = 5
    stribeck_min_points: int = 6
    stribeck_delta: float = 2.0
    selection_level: float = 0.01
    min_presliding_samples: int = 4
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
        if self.smoothing_window is not None:
            object.__setattr__(self, "smoothing_window", positive("smoothing_window", self.smoothing_window))
        check_shared_settings(self)
        for name in ("dwell_fraction", "reversal_fraction", "transition_tolerance", "speed_tolerance",
                     "selection_level"):
            object.__setattr__(self, name, fraction(name, getattr(self, name)))
        if self.stiffness_fraction is not None:
            stiffness = positive("stiffness_fraction", self.stiffness_fraction)
            if stiffness > 1:
                raise ValueError(f"stiffness_fraction must be in (0, 1] or None, got {stiffness}")
            object.__setattr__(self, "stiffness_fraction", stiffness)
        if self.dwell_fraction >= self.reversal_fraction:
            raise ValueError(f"dwell_fraction ({self.dwell_fraction}) must be below reversal_fraction "
                             f"({self.reversal_fraction})")
        ratio = positive("stribeck_min_speed_ratio", self.stribeck_min_speed_ratio)
        if ratio <= 1:
            raise ValueError(f"stribeck_min_speed_ratio must be > 1, got {ratio}")
        object.__setattr__(self, "stribeck_min_speed_ratio", ratio)
        for name, least, why in (("stribeck_min_points", 5, "4 Stribeck parameters and a residual"),
                                 ("stribeck_min_levels", 5, "4 Stribeck parameters and a residual"),
                                 ("min_presliding_samples", 1, "a sample")):
            value = positive_int(name, getattr(self, name))
            if value < least:
                raise ValueError(f"{name} must be >= {least} ({why}), got {value}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "stribeck_delta", positive("stribeck_delta", self.stribeck_delta))
        object.__setattr__(self, "n_elements", positive_int("n_elements", self.n_elements))
        for name in ("fit_offset", "fit_models"):
            instance(name, getattr(self, name), bool)
        object.__setattr__(self, "n_model_bootstrap", nonnegative_int("n_model_bootstrap", self.n_model_bootstrap))
        if 0 < self.n_model_bootstrap < 10:
            raise ValueError(f"n_model_bootstrap must be 0 or an integer >= 10, got {self.n_model_bootstrap}")

    def window_seconds(self, period: float) -> float:
        """The smoothing window [s] used at ``period``: ``smoothing_window``, or the default (module docstring)."""
        if self.smoothing_window is not None:
            return self.smoothing_window
        return max(DEFAULT_WINDOW, (self.smoothing_order + 3) * positive("period", period))

    def window_samples(self, period: float) -> int:
        """Odd number of samples of the smoothing window at ``period`` (the rule of chapter 7's settings)."""
        return IdentificationSettings(smoothing_window=self.window_seconds(period),
                                      smoothing_order=self.smoothing_order).window_samples(period)

    def knee_stiffness(self, period: float) -> float:
        """The stiffness fraction of the transition's knee test at ``period`` (module docstring)."""
        if self.stiffness_fraction is not None:
            return self.stiffness_fraction
        return KNEE_STIFFNESS if self.window_samples(period) >= FINE_WINDOW else 1.0


def check_settings(settings) -> RecordSettings:
    return RecordSettings() if settings is None else instance("settings", settings, RecordSettings)


def check_record(record, settings: RecordSettings) -> int:
    """Refuse a record the smoother cannot support; return the window length in samples."""
    instance("record", record, MotionRecord)
    period = record.period
    needed = settings.smoothing_order + 3
    window = settings.window_seconds(period)
    if window / period < needed - 1:
        raise ValueError(f"record {record.name!r}: sampling too coarse for the smoothing window: period "
                         f"{period:g} s, window {window:g} s holds fewer than {needed} samples; "
                         f"give a smoothing_window of at least {(needed - 1) * period:g} s or a finer record")
    w = settings.window_samples(period)
    if record.n_samples < MIN_WINDOWS * w:
        raise ValueError(f"record {record.name!r} too short: {record.n_samples} samples ({record.duration:g} s); "
                         f"need at least {MIN_WINDOWS} smoothing windows ({MIN_WINDOWS * w} samples)")
    if np.ptp(record.position) == 0:
        raise ValueError(f"record {record.name!r}: the position never changes (no motion)")
    steps = np.diff(record.position)
    roughness = float(np.std(np.diff(steps)) / max(np.std(steps), 1e-300))
    if roughness > NOISE_ROUGHNESS:
        raise ValueError(f"record {record.name!r}: the position changes like noise, not like a motion (std of its "
                         f"second differences {roughness:.2f} times that of its first differences, above "
                         f"{NOISE_ROUGHNESS:g}; a sampled motion is smooth): is the position column the position (not "
                         "the force: columns swapped?) and the time column the time? (A position that moves less than "
                         "its resolution per sample looks like noise too: it cannot resolve the velocity.)")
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

    Parameters
    ----------
    velocity, acceleration, friction
        the smoothed estimates (n,)
    mass
        the mass used for the friction (``None`` when the friction was measured)
    window
        smoothing window [samples]
    speed_scale
        the 95th percentile of ``|v|``
    direction
        (n,) the hysteresis direction (0 before the first motion)
    strokes
        :class:`Strokes`
    sliding
        DataFrame ``start``, ``stop`` (exclusive), ``stroke``, ``direction``, ``speed``
    dwells
        DataFrame ``start``, ``stop`` (exclusive), ``duration_s``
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
                            smoothing_window=settings.window_seconds(record.period),
                            smoothing_order=settings.smoothing_order)
    return est.velocity[0], est.acceleration[0], est.force[0]


def _hysteresis_direction(velocity: np.ndarray, threshold: float) -> np.ndarray:
    sign = np.where(velocity > threshold, 1, np.where(velocity < -threshold, -1, 0))
    last = np.maximum.accumulate(np.where(sign != 0, np.arange(sign.size), -1))
    return np.where(last >= 0, sign[np.maximum(last, 0)], 0).astype(np.int8)


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and (exclusive) stops of the runs of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return edges[::2], edges[1::2]


def steady_pieces(velocity: np.ndarray, start: int, stop: int, w: int, direction: int, tolerance: float,
                  min_blocks: int, min_speed: float = 0.0) -> list[tuple[int, int]]:
    """The steady pieces (module docstring) of ``velocity[start:stop]`` in ``direction``, faster than
    ``min_speed``, blocks of ``w`` samples from ``start``, each at least ``min_blocks`` blocks long:
    ``[(first sample, stop), ...]``."""
    n_blocks = (stop - start) // w
    if n_blocks < min_blocks:
        return []
    speeds = velocity[start:start + n_blocks * w].reshape(n_blocks, w).mean(axis=1)
    pieces, first = [], 0
    for j in range(1, n_blocks + 1):
        if j == n_blocks or abs(speeds[j] - speeds[first]) > tolerance * abs(speeds[first]):
            if j - first >= min_blocks and speeds[first] * direction > min_speed:
                pieces.append((start + first * w, start + j * w))
            first = j
    return pieces


def _steady_level(level: np.ndarray, tolerance: float) -> float | None:
    """The median of the second half of ``level`` when its two quarters agree within ``tolerance``, else None."""
    half = level[level.size // 2:]
    q = half.size // 2
    value = float(np.median(half))
    if q and abs(np.median(half[q:]) - np.median(half[:q])) <= tolerance * abs(value):
        return value
    return None


def _strokes(position, velocity, friction, direction, moving_speed, fast_speed, period, w, settings) -> Strokes:
    n = velocity.size
    tolerance = settings.transition_tolerance
    knee = settings.knee_stiffness(period)
    fast = np.abs(velocity) > fast_speed
    stiffness = np.full(n, np.nan)                 # tangent stiffness dF/dx where the speed allows it
    stiffness[fast] = np.gradient(friction, period)[fast] / velocity[fast]
    starts = np.flatnonzero(np.diff(direction.astype(int), prepend=0) != 0)   # first sample of each direction
    starts = starts[direction[starts] != 0]
    # a move that starts again in the same direction after a dwell is a stroke of its own (start-stop moves)
    rest_a, rest_b = _runs(np.abs(velocity) <= moving_speed)
    for a, b in zip(rest_a, rest_b):
        if b - a >= 2 * w and a > 0 and direction[a - 1] != 0:
            ahead = np.flatnonzero(np.abs(velocity[b:]) > fast_speed)
            if ahead.size and direction[b + ahead[0]] == direction[a - 1]:
                starts = np.append(starts, b + ahead[0])
    starts = np.unique(starts)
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
        pieces = steady_pieces(velocity, onset, stop, w, d, settings.speed_tolerance, 2, moving_speed)
        levels = [_steady_level(friction[a:b] * d, tolerance) for a, b in pieces]
        steady = [v for v in levels if v is not None]
        reference = steady[0] if steady else float("nan")
        plateau = float(np.median(level[-max(level.size // 4, 1):]))
        inside = np.array([], dtype=int)
        if steady:
            tol = tolerance * abs(reference)
            travel = np.abs(position[onset:stop] - position[onset])
            with np.errstate(divide="ignore", invalid="ignore"):
                secant = np.where(travel > 0, (level - level[0]) / travel, np.nan)
            soft = np.nan_to_num(stiffness[onset:stop], nan=np.inf) <= knee * secant
            near = level >= reference - tol
            # a stroke that starts at its sliding level (a start after a long creep): no transition to see
            inside = np.flatnonzero(near & soft & (secant > 0)) if not near[0] else np.array([0])
        reaches = bool(inside.size)
        transition_end = onset + int(inside[0]) if reaches else stop
        reversal = i > 0 and int(direction[starts[i - 1]]) != d
        for key, value in (("direction", d), ("onset", onset), ("transition_end", transition_end), ("stop", stop),
                           ("after_reversal", reversal), ("reaches_sliding", reaches), ("plateau", plateau)):
            out[key].append(value)
    return Strokes(**{k: np.array(v) for k, v in out.items()})


def _sliding_segments(velocity, strokes: Strokes, w: int, settings: RecordSettings,
                      moving_speed: float) -> pd.DataFrame:
    rows = []
    for k in range(strokes.n):
        if not strokes.reaches_sliding[k]:
            continue
        d = int(strokes.direction[k])
        for start, stop in steady_pieces(velocity, int(strokes.transition_end[k]) + w, int(strokes.stop[k]) - w, w,
                                         d, settings.speed_tolerance, settings.sliding_blocks, moving_speed):
            rows.append({"start": start, "stop": stop, "stroke": k, "direction": d,
                         "speed": float(velocity[start:stop].mean())})
    return pd.DataFrame(rows, columns=["start", "stop", "stroke", "direction", "speed"]).astype(
        {"start": int, "stop": int, "stroke": int, "direction": int})


def _check_friction_sign(record, velocity, friction, speed, mass) -> None:
    """Refuse a record whose friction, over the samples moving faster than ``speed``, mostly pushes along the
    motion: its force or position sign is flipped (or a given mass is far off)."""
    moving = np.abs(velocity) > speed
    if not np.any(moving):
        return
    level = friction[moving] * np.sign(velocity[moving])
    if np.median(level) < 0:
        which = "measured friction" if record.has_measured_friction else "drive force"
        hint = f", or the mass {mass:g} {record.mass_unit} is wrong" if mass else ""
        raise ValueError(f"record {record.name!r}: the friction pushes along the motion at "
                         f"{np.mean(level < 0):.0%} of the moving samples (median F*sign(v) {np.median(level):.4g} "
                         f"{record.force_unit}): the {which} or the position sign looks flipped{hint}; friction must "
                         "oppose the velocity (u = m a + F with F of the sign of v)")


def segment_record(record: MotionRecord, settings: RecordSettings | None = None,
                   mass: float | None = None) -> Segmentation:
    """The friction estimate and the regimes of ``record`` (definitions in the module docstring).

    ``mass`` (or ``settings.mass``) is used for a record with a drive force; ``None`` there means
    inertia neglected (the first pass of :func:`~frictionlib.identification.inverse_dynamics.estimate_mass`).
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
    _check_friction_sign(record, velocity, friction, settings.reversal_fraction * speed_scale, mass)
    direction = _hysteresis_direction(velocity, settings.reversal_fraction * speed_scale)
    strokes = _strokes(record.position, velocity, friction, direction, moving_speed,
                       settings.reversal_fraction * speed_scale, record.period, w, settings)
    sliding = _sliding_segments(velocity, strokes, w, settings, moving_speed)
    starts, stops = _runs(np.abs(velocity) <= moving_speed)
    long = (stops - starts) >= 2 * w
    dwells = pd.DataFrame({"start": starts[long], "stop": stops[long],
                           "duration_s": (stops[long] - starts[long]) * record.period})
    return Segmentation(velocity=velocity, acceleration=acceleration, friction=friction, mass=mass, window=w,
                        speed_scale=speed_scale, direction=direction, strokes=strokes, sliding=sliding,
                        dwells=dwells, period=record.period, moving_speed=moving_speed)
