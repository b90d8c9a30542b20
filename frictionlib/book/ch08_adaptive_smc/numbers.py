"""The numbers chapter 8's prose quotes that take more than reading one attribute.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage). The chapter owns the glue
names and applies the display unit (``display.glue(name, value, unit="mm/s")``);
nothing here knows either. The held-out ratios are paired geometric means
(:meth:`.held_out.HeldOutResults.ratio`) with their confidence interval, a
:class:`Ratio`; a deterministic family has one run and no interval (NaN bounds).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pandas as pd

from frictionlib.book.ch08_adaptive_smc.held_out import BASELINE
from frictionlib.book.ch08_adaptive_smc.settings import CONTROLLERS

__all__ = ["Ratio", "FamilyRoles", "family_roles", "FamilySpread", "family_spread", "StepNumbers", "step_numbers",
           "WindowNumbers", "window_numbers", "FamilyNumbers", "family_numbers", "CalibratedNumbers",
           "OverallNumbers", "overall_numbers"]


class Ratio(NamedTuple):
    """A paired geometric-mean ratio and its confidence interval (NaN bounds for a single run)."""

    ratio: float
    low: float
    high: float


class FamilyRoles(NamedTuple):
    """The held-out families by the role the prose gives them (family names).

    ``design``: the random family of the paper's reference; ``small``/``large``:
    the random families of the smallest and largest RMS amplitude; ``slow``/``fast``:
    of the lowest and highest cutoff; ``sine``: the sinusoid; ``p2p``: the point-to-point moves.
    """

    design: str
    small: str
    large: str
    slow: str
    fast: str
    sine: str
    p2p: str


def family_roles(settings, reference) -> FamilyRoles:
    """The :class:`FamilyRoles` of the settings' families; ``reference`` is the paper's (its cutoff
    and RMS amplitude pick the design family). StopIteration if a role has no family."""
    rnd = [f for f in settings.families if f.random]
    design = next(f.name for f in rnd if np.isclose(f.parameters["cutoff_frequency"], reference.cutoff_frequency)
                  and np.isclose(f.parameters["rms_amplitude"], reference.rms_amplitude))
    return FamilyRoles(
        design=design,
        small=min(rnd, key=lambda f: f.parameters["rms_amplitude"]).name,
        large=max(rnd, key=lambda f: f.parameters["rms_amplitude"]).name,
        slow=min(rnd, key=lambda f: f.parameters["cutoff_frequency"]).name,
        fast=max(rnd, key=lambda f: f.parameters["cutoff_frequency"]).name,
        sine=next(f.name for f in settings.families if f.kind == "sinusoid"),
        p2p=next(f.name for f in settings.families if f.kind == "point_to_point"))


@dataclass(frozen=True)
class FamilySpread:
    """How far the random families reach (:class:`FamilyRoles` names them).

    Attributes
    ----------
    design_rms, small_rms, large_rms : float
        The RMS amplitude of the design, the smallest and the largest family [m].
    slow_cutoff, fast_cutoff : float
        The cutoff of the slowest and the fastest family [Hz].
    sine_frequency : float
        The sinusoid family's frequency [Hz].
    """

    design_rms: float
    small_rms: float
    large_rms: float
    slow_cutoff: float
    fast_cutoff: float
    sine_frequency: float


def family_spread(settings, roles: FamilyRoles) -> FamilySpread:
    """The :class:`FamilySpread` of the settings' families."""
    p = {f.name: f.parameters for f in settings.families}
    return FamilySpread(design_rms=p[roles.design]["rms_amplitude"], small_rms=p[roles.small]["rms_amplitude"],
                        large_rms=p[roles.large]["rms_amplitude"], slow_cutoff=p[roles.slow]["cutoff_frequency"],
                        fast_cutoff=p[roles.fast]["cutoff_frequency"], sine_frequency=p[roles.sine]["frequency"])


@dataclass(frozen=True)
class StepNumbers:
    """The adaptive band before the step of the step-change check (:class:`.setup.V1Tracking`).

    Attributes
    ----------
    wander_rms, wander_reversal : float
        The largest ``|v1 / target - 1|`` before the step (a fraction), with the RMS
        and with the reversal estimate of the amplitude, once the first window is full.
    periods_in_window : float
        How many periods of the first sinusoid the adaptation window spans.
    """

    wander_rms: float
    wander_reversal: float
    periods_in_window: float


def step_numbers(settings, tracking) -> StepNumbers:
    """The :class:`StepNumbers` of the step-change check ``tracking`` run with ``settings``."""
    step = settings.step_change

    def wander(record):
        before = (record.t >= tracking.window) & (record.t < step.step_time)
        return np.max(np.abs(record.presliding_velocity[0][before] / tracking.targets[0] - 1))

    return StepNumbers(wander_rms=wander(tracking.records["rms"]), wander_reversal=wander(tracking.records["reversal"]),
                       periods_in_window=settings.window * step.frequencies[0])


@dataclass(frozen=True)
class WindowNumbers:
    """The adaptive band over the whole-record design (:func:`.setup.window_study`).

    Attributes
    ----------
    sine_window_periods : float
        The periods of the sinusoid family that the adaptation window spans.
    sine_q10, sine_q90 : float
        The sinusoid's 10 % and 90 % quantiles of adapted over whole-record band, at the chapter's window.
    sine_long_q10, sine_long_q90 : float
        The same at the longest window of the study.
    longest_window : float
        That window [s].
    fixed_over_whole_min, fixed_over_whole_max : float
        The smallest and largest fixed band over a family's whole-record band.
    """

    sine_window_periods: float
    sine_q10: float
    sine_q90: float
    sine_long_q10: float
    sine_long_q90: float
    longest_window: float
    fixed_over_whole_min: float
    fixed_over_whole_max: float


def window_numbers(window: pd.DataFrame, settings, roles: FamilyRoles) -> WindowNumbers:
    """The :class:`WindowNumbers` of the window study ``window`` (``family``, ``window_s``, ``q10``, ``q90``,
    ``fixed_over_whole``)."""
    w = window.set_index(["family", "window_s"])
    longest = max(settings.window_study)
    sine, chosen = roles.sine, settings.window
    return WindowNumbers(
        sine_window_periods=settings.window * family_spread(settings, roles).sine_frequency,
        sine_q10=w.loc[(sine, chosen), "q10"], sine_q90=w.loc[(sine, chosen), "q90"],
        sine_long_q10=w.loc[(sine, longest), "q10"], sine_long_q90=w.loc[(sine, longest), "q90"],
        longest_window=longest, fixed_over_whole_min=window["fixed_over_whole"].min(),
        fixed_over_whole_max=window["fixed_over_whole"].max())


def _ratio(held, controller, family="all", versus=BASELINE, condition="clean", measure="rms") -> Ratio:
    return Ratio(*held.ratio(controller, versus, family, condition, measure))


def _value(held, family, controller, column, condition="clean") -> float:
    return float(held.families.set_index(["condition", "family", "controller"]).loc[
        (condition, family, controller), column])


@dataclass(frozen=True)
class FamilyNumbers:
    """One held-out family, clean condition unless named (ratios over the fixed SMC of the same kind).

    Attributes
    ----------
    adaptive : Ratio
        The adaptive SMC's RMS error over the fixed SMC's.
    adaptive_max : float
        The same for the maximum error.
    consistent : Ratio
        The consistent adaptive SMC over the consistent fixed SMC (RMS).
    consistent_disturbed : float
        The same with the disturbance.
    v1_adaptive : float
        The adaptive SMC's mean band ``v1`` [m/s].
    violation_fixed, violation_adaptive : float
        The fraction of the time the friction leaves the band, fixed and adaptive SMC.
    ff_over_fixed : float
        P+FF's RMS error over the fixed SMC's.
    """

    adaptive: Ratio
    adaptive_max: float
    consistent: Ratio
    consistent_disturbed: float
    v1_adaptive: float
    violation_fixed: float
    violation_adaptive: float
    ff_over_fixed: float


def family_numbers(held, family: str) -> FamilyNumbers:
    """The :class:`FamilyNumbers` of ``family`` from the stored held-out results ``held``."""
    return FamilyNumbers(
        adaptive=_ratio(held, "adaptive SMC", family, "fixed SMC"),
        adaptive_max=_ratio(held, "adaptive SMC", family, "fixed SMC", measure="max").ratio,
        consistent=_ratio(held, "adaptive SMC, consistent", family, "fixed SMC, consistent"),
        consistent_disturbed=_ratio(held, "adaptive SMC, consistent", family, "fixed SMC, consistent",
                                    "disturbed").ratio,
        v1_adaptive=_value(held, family, "adaptive SMC", "v1_mean_m_per_s"),
        violation_fixed=_value(held, family, "fixed SMC", "band_violation_fraction"),
        violation_adaptive=_value(held, family, "adaptive SMC", "band_violation_fraction"),
        ff_over_fixed=_ratio(held, "P+FF", family).ratio)


class CalibratedNumbers(NamedTuple):
    """The calibrated adaptive SMC over the calibrated fixed SMC on one family: RMS, maximum error
    and control total variation."""

    rms: float
    max: float
    tv: float


@dataclass(frozen=True)
class OverallNumbers:
    """Over every held-out run (family ``all``), and the comparisons across families.

    Attributes
    ----------
    clean_runs : int
        The held-out runs per controller, clean condition.
    adaptive, adaptive_disturbed : Ratio
        The adaptive SMC over the fixed SMC (RMS), clean and disturbed.
    consistent, consistent_disturbed : Ratio
        The consistent adaptive SMC over the consistent fixed SMC.
    fixed_consistent, adaptive_consistent, fixed_calibrated, adaptive_calibrated : Ratio
        Each variant over the fixed SMC.
    calibrated_design : Ratio
        The calibrated adaptive SMC over the calibrated fixed SMC on the design family.
    calibrated_large, calibrated_fast : CalibratedNumbers
        The same on the largest and the fastest family.
    calibrated_families_better, consistent_families_better : int
        The families on which the calibrated (consistent) fixed SMC beats the fixed SMC.
    consistent_tv : float
        The consistent fixed SMC's control total variation over the fixed SMC's.
    sine_adaptive, sine_whole, sine_fixed, sine_ff : float
        RMS error on the sinusoid: adaptive, whole-record and fixed SMC, P+FF [m].
    whole_record : float
        The whole-record SMC over the fixed SMC (RMS).
    ff_random_min, ff_random_max : float
        The smallest and largest P+FF over fixed SMC ratio of the random families.
    """

    clean_runs: int
    adaptive: Ratio
    adaptive_disturbed: Ratio
    consistent: Ratio
    consistent_disturbed: Ratio
    fixed_consistent: Ratio
    adaptive_consistent: Ratio
    fixed_calibrated: Ratio
    adaptive_calibrated: Ratio
    calibrated_design: Ratio
    calibrated_large: CalibratedNumbers
    calibrated_fast: CalibratedNumbers
    calibrated_families_better: int
    consistent_families_better: int
    consistent_tv: float
    sine_adaptive: float
    sine_whole: float
    sine_fixed: float
    sine_ff: float
    whole_record: float
    ff_random_min: float
    ff_random_max: float


def overall_numbers(held, settings, roles: FamilyRoles) -> OverallNumbers:
    """The :class:`OverallNumbers` of the stored held-out results ``held``."""
    names = [f.name for f in settings.families]
    pair = ("adaptive SMC, consistent", "all", "fixed SMC, consistent")

    def calibrated(family):
        r = [_ratio(held, "adaptive SMC, calibrated", family, "fixed SMC, calibrated", measure=m).ratio
             for m in ("rms", "max", "tv")]
        return CalibratedNumbers(*r)

    def better(controller):
        return int(np.sum(np.array([_ratio(held, controller, f).ratio for f in names]) < 1))

    ff_random = [_ratio(held, "P+FF", f.name).ratio for f in settings.families if f.random]
    sine = roles.sine
    return OverallNumbers(
        clean_runs=int((held.runs["condition"] == "clean").sum() / len(CONTROLLERS)),
        adaptive=_ratio(held, "adaptive SMC", "all", "fixed SMC"),
        adaptive_disturbed=_ratio(held, "adaptive SMC", "all", "fixed SMC", "disturbed"),
        consistent=_ratio(held, *pair), consistent_disturbed=_ratio(held, *pair, "disturbed"),
        fixed_consistent=_ratio(held, "fixed SMC, consistent"),
        adaptive_consistent=_ratio(held, "adaptive SMC, consistent"),
        fixed_calibrated=_ratio(held, "fixed SMC, calibrated"),
        adaptive_calibrated=_ratio(held, "adaptive SMC, calibrated"),
        calibrated_design=_ratio(held, "adaptive SMC, calibrated", roles.design, "fixed SMC, calibrated"),
        calibrated_large=calibrated(roles.large), calibrated_fast=calibrated(roles.fast),
        calibrated_families_better=better("fixed SMC, calibrated"),
        consistent_families_better=better("fixed SMC, consistent"),
        consistent_tv=_ratio(held, "fixed SMC, consistent", measure="tv").ratio,
        sine_adaptive=_value(held, sine, "adaptive SMC", "rms_error_m"),
        sine_whole=_value(held, sine, "whole-record SMC", "rms_error_m"),
        sine_fixed=_value(held, sine, "fixed SMC", "rms_error_m"),
        sine_ff=_value(held, sine, "P+FF", "rms_error_m"),
        whole_record=_ratio(held, "whole-record SMC").ratio,
        ff_random_min=min(ff_random), ff_random_max=max(ff_random))
