"""Presliding: hysteresis with non-local memory, the presliding range, and the paper's Figure 2.

- :func:`presliding_memory`: a prescribed presliding path with a minor loop
  (closure, wiping-out, return to the virgin curve);
- :func:`book_presliding_range`: the plant's presliding range, the one value
  the book states (:func:`frictionlib.uncertainty_band.presliding_range` with
  the v1 tolerance and the protocol of ``data/friction_phenomena.json``);
- :func:`presliding_band` / :func:`figure2`: friction against velocity under a
  small sinusoid, ``v1`` measured by :func:`frictionlib.uncertainty_band.measure_v1`
  (the book's one definition of ``v1``), and the check that the loop shows a
  presliding band that closes on both sides of zero velocity.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.params import ParameterSet
from frictionlib.uncertainty_band import PreslidingRange, measure_v1, presliding_range, v1_tolerance  # noqa: F401
from frictionlib.units import MM, UM
from frictionlib.validation import as_finite_array, positive, positive_int
from frictionlib.book.ch02_friction_models.phenomena.common import check_plant, piecewise_path, population_seeds
from frictionlib.book.ch02_friction_models.phenomena.sliding import SteadySliding, steady_sliding

__all__ = ["SETTINGS", "PreslidingRangeSettings", "Figure2Settings", "PreslidingMemory", "presliding_memory",
           "book_presliding_range", "presliding_range_table", "PreslidingBand", "presliding_band", "figure2",
           "figure2_surfaces"]

#: the chapter's settings file (``data/friction_phenomena.json``)
SETTINGS = "friction_phenomena"


@dataclass(frozen=True)
class PreslidingRangeSettings(ParameterSet):
    """Protocol of the plant's presliding range (:func:`frictionlib.uncertainty_band.presliding_range`).

    speed : the reversal speed at which the book states the range [m/s] (one of ``speeds``)
    speeds : the reversal speeds scanned [m/s]
    leg, reversals, step : length of every leg [m], number of reversals, displacement per sample [m]
    """

    speed: float
    speeds: tuple
    leg: float
    reversals: int
    step: float

    def __post_init__(self):
        speeds = as_finite_array("speeds", self.speeds, ndim=1)
        if speeds.size == 0 or np.any(speeds <= 0):
            raise ValueError(f"speeds must be a non-empty list of speeds > 0, got {self.speeds!r}")
        object.__setattr__(self, "speeds", tuple(float(s) for s in speeds))
        speed = positive("speed", self.speed)
        if not np.any(np.isclose(speeds, speed, rtol=1e-12, atol=0.0)):
            raise ValueError(f"speed ({speed}) must be one of speeds {self.speeds}")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "leg", positive("leg", self.leg))
        object.__setattr__(self, "step", positive("step", self.step))
        object.__setattr__(self, "reversals", positive_int("reversals", self.reversals))


@dataclass(frozen=True)
class Figure2Settings(ParameterSet):
    """The sinusoid of the paper's Figure 2 redone: ``x = amplitude sin(2 pi frequency t)``.

    amplitude [m], frequency [Hz], periods (the first, from the virgin state, is
    dropped; at least 3), h: the time step [s]; surfaces: how many other junction
    populations of the plant's distributions repeat the band check (:func:`figure2_surfaces`).
    """

    amplitude: float
    frequency: float
    periods: int
    h: float
    surfaces: int = 16

    def __post_init__(self):
        for name in ("amplitude", "frequency", "h"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        periods = positive_int("periods", self.periods)
        if periods < 3:
            raise ValueError(f"periods must be >= 3 (the first one is dropped), got {periods}")
        object.__setattr__(self, "periods", periods)
        object.__setattr__(self, "surfaces", positive_int("surfaces", self.surfaces))




# ---------------------------------------------------------------------------
# presliding hysteresis with non-local memory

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
    ``virgin_stiffness``: ``sum_i k_i`` (N/m); ``static_force``: the static
    capacity of the virgin population (N).
    """

    corners: np.ndarray
    speed: float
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
        """The virgin stiffness, the static capacity and the three memory checks (in µN), one row each."""
        return pd.DataFrame({
            "quantity": ["initial stiffness $\\sum k_i$", "static capacity of the virgin contact",
                         "minor loop: force change when it closes", "wiping-out: largest departure from "
                         "the branch without the minor loop", "largest departure from the virgin curve "
                         "after the big loop closes"],
            "value": [self.virgin_stiffness, self.static_force, self.minor_loop_closure * 1e6,
                      self.wiping_out_error * 1e6, self.virgin_return_error * 1e6],
            "unit": ["N/m", "N", "µN", "µN", "µN"],
        })


def presliding_memory(params: AsperityParams,
                      corners=(0.0, 22e-6, -10e-6, 12e-6, -10e-6, -22e-6, 22e-6, 28e-6),
                      step: float = 0.02e-6, speed: float = 1e-3) -> PreslidingMemory:
    """Virgin curve, reversal, a minor loop that closes, then the branch it left.

    Default path (µm): 0 -> 22 (virgin) -> -10 -> 12 -> -10 (minor loop closes)
    -> -22 (should follow the branch 22 -> -22 as if the minor loop had not
    happened) -> 22 (big loop closes) -> 28 (back on the virgin curve). The
    minor loop spans 22 µm, much more than twice the smallest elastic limit, so
    some junctions yield in it and it is a true hysteresis loop. The
    path is driven at ``speed`` with ``step`` per sample; the contacts start
    with the plant's dwell age, so ageing during the loop is negligible.
    """
    params = check_plant(params)
    corners = as_finite_array("corners", corners, ndim=1)
    if corners.size != 8 or corners[0] != 0.0:
        raise ValueError("corners must hold 8 positions starting at 0: "
                         "0, top, low, minor top, low, bottom, top, beyond")
    speed = positive("speed", speed)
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
    return PreslidingMemory(corners=corners, speed=speed, x=x, force=force, corner_index=corner_index,
                            reference_x=reference, reference_force=ref_force,
                            minor_loop_closure=float(closure), wiping_out_error=float(wiping),
                            virgin_return_error=float(virgin_error),
                            virgin_stiffness=float(model.virgin_stiffness()[0]),
                            static_force=float(model.virgin_static_force()[0]))


# ---------------------------------------------------------------------------
# the presliding range: the one value the book states

def book_presliding_range(config) -> tuple[PreslidingRange, PreslidingRangeSettings]:
    """The plant's presliding range with the v1 tolerance and the protocol of ``data/friction_phenomena.json``.

    Returns the scan over the reversal speeds and its settings; the value the
    book states is ``result.at(settings.speed)`` (the pipeline product
    ``presliding_range.json``, read by :meth:`frictionlib.book.results.ResultStore.presliding_range`).
    """
    settings = config.section(SETTINGS, PreslidingRangeSettings, key="presliding_range")
    result = presliding_range(AsperityModel(check_plant(config.plant)), v1_tolerance(config), settings.speeds,
                              leg=settings.leg, reversals=settings.reversals, step=settings.step)
    return result, settings


def presliding_range_table(record: dict) -> pd.DataFrame:
    """The stored presliding range (``presliding_range.json``) as a table: one row per reversal speed (mm/s, µm)."""
    return pd.DataFrame({
        "reversal speed (mm/s)": np.asarray(record["speeds"]) * MM,
        "sliding level (N)": record["sliding_level"],
        "presliding range, median (µm)": np.asarray(record["distances"]) * UM,
        "smallest (µm)": np.asarray(record["distances_min"]) * UM,
        "largest (µm)": np.asarray(record["distances_max"]) * UM,
    })


# ---------------------------------------------------------------------------
# friction vs velocity at small displacement (the paper's Figure 2)

@dataclass(frozen=True)
class PreslidingBand:
    """Friction against velocity under ``x = A sin(2 pi f t)``, and the presliding band ``[-v1, v1]``.

    ``v1`` is the book's one definition (:func:`frictionlib.uncertainty_band.measure_v1`,
    median over the branches, accelerating part): per branch between two
    reversals, the largest speed at which the force still departs from the
    steady-sliding curve ``F_ss(v)`` by more than ``tolerance`` [N].
    ``branch_v1``, ``branch_peak`` (the branch's peak speed) and
    ``branch_sign`` describe every complete branch after the first period.
    ``departure = |F - F_ss(v)|`` per sample.
    """

    amplitude: float
    frequency: float
    t: np.ndarray
    v: np.ndarray
    force: np.ndarray
    steady: SteadySliding
    departure: np.ndarray
    tolerance: float
    branch_v1: np.ndarray
    branch_peak: np.ndarray
    branch_sign: np.ndarray
    v1: float

    @property
    def peak_speed(self) -> float:
        """``2 pi f A`` [m/s]."""
        return 2 * np.pi * self.frequency * self.amplitude

    @property
    def band_present(self) -> bool:
        """A presliding band that closes at both ends: on every branch of both signs the force departs
        from the sliding curve by more than the tolerance after the reversal (``v1 > 0``) and is back
        within it before the branch's peak speed (``v1 < peak``)."""
        signs = set(np.sign(self.branch_sign).tolist())
        return bool(self.branch_v1.size >= 2 and signs == {-1.0, 1.0} and np.all(self.branch_v1 > 0)
                    and np.all(self.branch_v1 < self.branch_peak))

    def table(self) -> pd.DataFrame:
        """One row (mm/s): ``v1``, its range over the branches, the peak speed and the band check."""
        return pd.DataFrame({
            "$v_1$ (mm/s)": [self.v1 * MM],
            "smallest branch $v_1$ (mm/s)": [self.branch_v1.min() * MM],
            "largest branch $v_1$ (mm/s)": [self.branch_v1.max() * MM],
            "peak speed (mm/s)": [self.peak_speed * MM],
            "band closes on both sides": [self.band_present],
        })


def _branches(v: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` of every complete branch between two reversals (sign changes of ``v``, zeros skipped)."""
    sign = np.sign(v)
    moving = np.flatnonzero(sign)
    flips = moving[1:][sign[moving[1:]] != sign[moving[:-1]]]
    return list(zip(flips[:-1].tolist(), flips[1:].tolist()))


def presliding_band(params: AsperityParams, tolerance: float, amplitude: float = 0.5e-3, frequency: float = 1.0,
                    periods: int = 4, h: float = 1e-4) -> PreslidingBand:
    """Friction against velocity for ``x = A sin(2 pi f t)``, with the band ``[-v1, v1]`` (:class:`PreslidingBand`).

    The first period (from the virgin state) is dropped. The steady-sliding
    reference is :func:`frictionlib.book.ch02_friction_models.phenomena.steady_sliding`
    on the same surface, at ten speeds per sign up to the peak speed.
    """
    params = check_plant(params)
    tolerance = positive("tolerance", tolerance)
    amplitude, frequency = positive("amplitude", amplitude), positive("frequency", frequency)
    periods, h = positive_int("periods", periods), positive("h", h)
    if periods < 3:
        raise ValueError(f"periods must be >= 3 (the first one is dropped), got {periods}")
    n = int(round(periods / frequency / h)) + 1
    t = np.arange(n) * h
    x = amplitude * np.sin(2 * np.pi * frequency * t)
    f = AsperityModel(params).drive(x, h)
    v = np.diff(x, prepend=x[0]) / h
    vmax = 2 * np.pi * frequency * amplitude
    mags = np.geomspace(vmax / 300.0, vmax, 10)
    steady = steady_sliding(params, speeds=np.concatenate([-mags[::-1], mags]))
    keep = t > 1.0 / frequency
    t, v, f = t[keep], v[keep], f[keep]
    v1, branches = measure_v1(v, f, steady.curve, tolerance, return_branches=True)
    spans = _branches(v)
    branch_v1 = branches[0, :len(spans)]
    if len(spans) != int(np.sum(np.isfinite(branches[0]))):
        raise RuntimeError("the branches of the loop and of measure_v1 disagree")
    peak = np.array([np.abs(v[a:b]).max() for a, b in spans])
    sign = np.array([np.sign(v[a]) for a, _ in spans])
    return PreslidingBand(amplitude=amplitude, frequency=frequency, t=t, v=v, force=f, steady=steady,
                          departure=np.abs(f - steady.curve(v)), tolerance=tolerance, branch_v1=branch_v1,
                          branch_peak=peak, branch_sign=sign, v1=float(v1[0]))


def figure2(config) -> PreslidingBand:
    """The paper's Figure 2 on the book's plant: :func:`presliding_band` with the v1 tolerance and the
    sinusoid of ``data/friction_phenomena.json``."""
    s = config.section(SETTINGS, Figure2Settings, key="figure2")
    return presliding_band(config.plant, v1_tolerance(config), amplitude=s.amplitude, frequency=s.frequency,
                           periods=s.periods, h=s.h)


def figure2_surfaces(config) -> np.ndarray:
    """The band check of :func:`figure2` on other junction populations of the plant's distributions.

    Seeds ``plant seed + 1 ... + surfaces`` (``data/friction_phenomena.json``);
    returns ``band_present`` per surface (bool, shape ``(surfaces,)``).
    """
    s = config.section(SETTINGS, Figure2Settings, key="figure2")
    plant = check_plant(config.plant)
    seeds = population_seeds(plant, s.surfaces + 1)[1:]
    tolerance = v1_tolerance(config)
    return np.array([presliding_band(dataclasses.replace(plant, seed=int(seed)), tolerance, amplitude=s.amplitude,
                                     frequency=s.frequency, periods=s.periods, h=s.h).band_present
                     for seed in seeds])
