"""The numbers chapter 7's prose quotes that take more than reading one stored value.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage), from the stored products of
the step ``identification`` (``res``, :func:`.products.load_results`). The chapter
owns the glue names and applies the display unit
(``display.glue(name, q.x, unit="mm/s")``); nothing here knows either.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.identification.smc_variables import acceleration_noise_std
from frictionlib.book.ch07_identification import study as st

__all__ = ["RecordingNumbers", "recording_numbers", "SlidingNumbers", "sliding_numbers", "BreakAwayNumbers",
           "break_away_numbers", "LawNumbers", "law_numbers", "UncertaintyNumbers", "uncertainty_numbers",
           "PremiseNumbers", "premise_numbers", "ClosedLoopNumbers", "closed_loop_numbers"]


@dataclass(frozen=True)
class RecordingNumbers:
    """The recording and its smoother.

    Attributes
    ----------
    sample_rate : float
        One over the control period [Hz].
    window_samples : int
        The smoother's window in samples; ``window`` the same in time [s].
    acceleration_noise : float
        The force noise the position noise makes through the smoothed acceleration, times the mass [N].
    band_low, band_high, band_share : float
        The quantiles of the sliding band and the share of the samples between them (fractions).
    """

    sample_rate: float
    window_samples: int
    window: float
    acceleration_noise: float
    band_low: float
    band_high: float
    band_share: float


def recording_numbers(res, noise, period: float) -> RecordingNumbers:
    """The :class:`RecordingNumbers` of the stored results, the noise settings and the control period [s]."""
    an = res.settings.analysis
    window = an.window_samples(period)
    return RecordingNumbers(
        sample_rate=1 / period, window_samples=window, window=window * period,
        acceleration_noise=acceleration_noise_std(noise.position_noise_std, period, window) * an.mass,
        band_low=an.band_quantile, band_high=1 - an.band_quantile, band_share=1 - 2 * an.band_quantile)


@dataclass(frozen=True)
class SlidingNumbers:
    """The constant-speed runs (identified condition) and the speed-range scan.

    Attributes
    ----------
    slow_speed, fast_speed : float
        The slowest and fastest run [m/s].
    slow_level, fast_level : float
        The mean friction level of each [N].
    junction_spread : float
        The mean half-width of a run's band [N].
    range_low, range_high : float
        The first and last starting speed of the scan [m/s].
    fp_range : tuple
        ``f_p`` at the first and the last starting speed [N]; ``Fs_range`` the same for ``F_s``.
    """

    slow_speed: float
    slow_level: float
    fast_speed: float
    fast_level: float
    junction_spread: float
    range_low: float
    range_high: float
    fp_range: tuple
    Fs_range: tuple


def sliding_numbers(res) -> SlidingNumbers:
    """The :class:`SlidingNumbers` of the stored results."""
    runs = res.sliding_runs[res.sliding_runs["condition"] == "identified"]
    speeds, level = np.abs(runs["speed_m_per_s"]), np.abs(runs["mean_N"])
    spread = 0.5 * (runs["high_N"] - runs["low_N"])
    sr = res.speed_range.sort_values("speed_min_m_per_s")
    return SlidingNumbers(
        slow_speed=speeds.min(), slow_level=level[speeds == speeds.min()].mean(), fast_speed=speeds.max(),
        fast_level=level[speeds == speeds.max()].mean(), junction_spread=spread.mean(),
        range_low=sr["speed_min_m_per_s"].iloc[0], range_high=sr["speed_min_m_per_s"].iloc[-1],
        fp_range=(sr["f_p_N"].iloc[0], sr["f_p_N"].iloc[-1]), Fs_range=(sr["F_s_N"].iloc[0], sr["F_s_N"].iloc[-1]))


@dataclass(frozen=True)
class BreakAwayNumbers:
    """The force ramps.

    Attributes
    ----------
    peak_at_min, peak_at_max : float
        The smallest and largest displacement at the peak [m].
    peak_min, peak_max : float
        The smallest and largest identified peak [N]; ``ramp_spread`` half their difference [N].
    clean_over_capacity_min, clean_over_capacity_max : float
        The noise-free peak over the surface's capacity, smallest and largest [N].
    noise_on_peak : float
        The mean identified peak over the noise-free one [N].
    applied_over_peak : float
        The mean applied force at break-away over the peak [N].
    capacity_min, capacity_max : float
        The surface's capacity the ramps met [N].
    """

    peak_at_min: float
    peak_at_max: float
    peak_min: float
    peak_max: float
    clean_over_capacity_min: float
    clean_over_capacity_max: float
    ramp_spread: float
    noise_on_peak: float
    applied_over_peak: float
    capacity_min: float
    capacity_max: float


def break_away_numbers(res) -> BreakAwayNumbers:
    """The :class:`BreakAwayNumbers` of the stored results."""
    ba = res.break_away
    clean = ba["noise_free_peak_N"] - ba["surface_capacity_N"]
    return BreakAwayNumbers(
        peak_at_min=ba["peak_displacement_m"].min(), peak_at_max=ba["peak_displacement_m"].max(),
        peak_min=ba["peak_N"].min(), peak_max=ba["peak_N"].max(), clean_over_capacity_min=clean.min(),
        clean_over_capacity_max=clean.max(), ramp_spread=0.5 * (ba["peak_N"].max() - ba["peak_N"].min()),
        noise_on_peak=(ba["peak_N"] - ba["noise_free_peak_N"]).mean(),
        applied_over_peak=(ba["applied_force_N"] - ba["peak_N"]).mean(),
        capacity_min=ba["surface_capacity_N"].min(), capacity_max=ba["surface_capacity_N"].max())


@dataclass(frozen=True)
class LawNumbers:
    """The identified ``v1`` law (all fractions but ``model_points``).

    Attributes
    ----------
    v1_noise : float
        The largest ``|v1 / v1 without noise - 1|`` over the sinusoids.
    law_vs_model : float
        ``|kappa / kappa of the model-derived law - 1|``; ``model_points`` the points of that law.
    law_misfit : float
        The largest ``|v1 / law - 1|`` over the sinusoids.
    kappa_repeat : float
        The standard deviation of ``kappa`` over the repeats over its mean.
    """

    v1_noise: float
    law_vs_model: float
    model_points: int
    law_misfit: float
    kappa_repeat: float


def law_numbers(res) -> LawNumbers:
    """The :class:`LawNumbers` of the stored results."""
    pts, law = res.v1_points, res.stored["v1_law"]["kappa"]
    fit = law * pts["frequency_Hz"] * np.sqrt(pts["amplitude_m"])
    return LawNumbers(
        v1_noise=np.max(np.abs(pts["v1_m_per_s"] / pts["v1_noise_free_m_per_s"] - 1)),
        law_vs_model=abs(law / res.model_law.kappa - 1), model_points=res.model_law.n_points,
        law_misfit=np.max(np.abs(pts["v1_m_per_s"] / fit - 1)),
        kappa_repeat=res.value("kappa", "repeats_std") / res.value("kappa", "repeats_mean"))


@dataclass(frozen=True)
class UncertaintyNumbers:
    """The identified variables against the model-derived ones, and the bootstrap against the repeats.

    Attributes
    ----------
    fp_change : float
        ``1 - f_p / f_p model-derived`` (a fraction); ``fs_change``: ``f_s / f_s model-derived - 1``.
    std_of_std : float
        The relative standard deviation of a standard deviation over the repeats, ``1 / sqrt(2 (n - 1))``.
    Fs_boot_low : float
        ``1 -`` the first repeat's bootstrap standard deviation of ``F_s`` over its spread over the repeats.
    fs_boot_factor_low, fs_boot_factor_high : float
        The spread of ``f_s`` over the repeats over its mean and its first repeat's bootstrap deviation.
    kappa_boot_factor_low, kappa_boot_factor_high : float
        The mean and the first repeat's bootstrap deviation of ``kappa`` over its spread over the repeats.
    """

    fp_change: float
    fs_change: float
    std_of_std: float
    Fs_boot_low: float
    fs_boot_factor_low: float
    fs_boot_factor_high: float
    kappa_boot_factor_low: float
    kappa_boot_factor_high: float


def uncertainty_numbers(res) -> UncertaintyNumbers:
    """The :class:`UncertaintyNumbers` of the stored results."""
    v, un = res.value, res.uncertainty.set_index("variable")
    repeats = res.settings.experiments.repeats
    return UncertaintyNumbers(
        fp_change=1 - v("f_p") / v("f_p", "model_derived"), fs_change=v("f_s") / v("f_s", "model_derived") - 1,
        std_of_std=1 / np.sqrt(2 * (repeats - 1)),
        Fs_boot_low=1 - un.loc["F_s", "bootstrap_std_repeat0"] / un.loc["F_s", "std_over_repeats"],
        fs_boot_factor_low=un.loc["f_s", "std_over_repeats"] / un.loc["f_s", "mean_bootstrap_std"],
        fs_boot_factor_high=un.loc["f_s", "std_over_repeats"] / un.loc["f_s", "bootstrap_std_repeat0"],
        kappa_boot_factor_low=un.loc["kappa", "mean_bootstrap_std"] / un.loc["kappa", "std_over_repeats"],
        kappa_boot_factor_high=un.loc["kappa", "bootstrap_std_repeat0"] / un.loc["kappa", "std_over_repeats"])


@dataclass(frozen=True)
class PremiseNumbers:
    """The premise on the sinusoids.

    Attributes
    ----------
    presliding_max : float
        The largest ``|f|`` below the designed ``v1`` [N].
    outside_min, outside_max : float
        The smallest and largest share of the samples above ``v1`` outside the steady band, over the
        frequencies (means over the amplitudes; fractions).
    error_above_min, error_above_max : float
        The smallest and largest error of the sliding estimate above ``v1`` [N].
    tolerance_plus_fp : float
        The ``v1`` tolerance plus the identified ``f_p`` [N].
    """

    presliding_max: float
    outside_min: float
    outside_max: float
    error_above_min: float
    error_above_max: float
    tolerance_plus_fp: float


def premise_numbers(res) -> PremiseNumbers:
    """The :class:`PremiseNumbers` of the stored results."""
    outside = res.premise.groupby("frequency_Hz")["sliding_outside_fraction"].mean()
    return PremiseNumbers(
        presliding_max=res.premise["presliding_max_N"].max(), outside_min=outside.min(), outside_max=outside.max(),
        error_above_min=res.premise["sliding_max_error_N"].min(),
        error_above_max=res.premise["sliding_max_error_N"].max(), tolerance_plus_fp=res.tolerance + res.value("f_p"))


@dataclass(frozen=True)
class ClosedLoopNumbers:
    """The SMC with each variant's variables against the model-derived one (paired ratios).

    Attributes
    ----------
    steady_rms, consistent_rms : tuple
        ``(ratio, low, high)`` of the RMS error with the steady and with the consistent ``f_p``.
    steady_max, consistent_max : float
        The ratio of the maximum error.
    model_rms_error, consistent_rms_error : float
        The mean RMS error with the model-derived and with the consistent variables [m].
    """

    steady_rms: tuple
    steady_max: float
    consistent_rms: tuple
    consistent_max: float
    model_rms_error: float
    consistent_rms_error: float


def closed_loop_numbers(res) -> ClosedLoopNumbers:
    """The :class:`ClosedLoopNumbers` of the stored results."""
    smc = res.smc_table().set_index("variant")

    def rms(variant):
        r = smc.loc[variant]
        return r["rms_error_m_ratio"], r["rms_error_m_ratio_low"], r["rms_error_m_ratio_high"]

    return ClosedLoopNumbers(
        steady_rms=rms(st.STEADY), steady_max=smc.loc[st.STEADY, "max_error_m_ratio"],
        consistent_rms=rms(st.CONSISTENT), consistent_max=smc.loc[st.CONSISTENT, "max_error_m_ratio"],
        model_rms_error=smc.loc[st.MODEL, "rms_error_m"], consistent_rms_error=smc.loc[st.CONSISTENT, "rms_error_m"])
