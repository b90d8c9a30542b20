"""The numbers chapter 4's prose quotes that take more than reading one stored value.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage), from the chapter's results
(:class:`.report.V1Results`). The chapter owns the glue names and applies the
display unit (``display.glue(name, q.x, unit="mm/s")``); nothing here knows either.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.verdicts import ABOVE, REPRODUCES, Estimate, threshold
from frictionlib.stats import interval

__all__ = ["ToleranceNumbers", "tolerance_numbers", "LawNumbers", "law_numbers", "PreslidingNumbers",
           "presliding_numbers", "DesignNumbers", "design_numbers", "ClosedLoopNumbers", "closed_loop_numbers"]


@dataclass(frozen=True)
class ToleranceNumbers:
    """The tolerance scan of the ``v1`` definition.

    Attributes
    ----------
    monotonic : bool
        Whether the designed ``v1`` grows with frequency and amplitude (the scorecard's check).
    spread_below, spread_above : float
        The smallest branch spread below the chosen tolerance and the largest at or above it (fractions).
    worst_tolerance : float
        The smallest tolerance scanned [N]; ``worst_r_squared`` the kinematic law's R² there.
    """

    monotonic: bool
    spread_below: float
    spread_above: float
    worst_tolerance: float
    worst_r_squared: float


def tolerance_numbers(results) -> ToleranceNumbers:
    """The :class:`ToleranceNumbers` of the chapter's results."""
    d, scan = results.design, results.tolerance_scan
    below, above = scan[scan["tolerance_N"] < d.tolerance], scan[scan["tolerance_N"] >= d.tolerance]
    worst = scan.loc[scan["tolerance_N"].idxmin()]
    return ToleranceNumbers(monotonic=bool(results.scorecard.loc["fig5.monotonic", "value"] == 1.0),
                            spread_below=float(below["max_branch_spread"].min()),
                            spread_above=float(above["max_branch_spread"].max()),
                            worst_tolerance=float(worst["tolerance_N"]),
                            worst_r_squared=float(worst["r_squared_kinematic"]))


@dataclass(frozen=True)
class LawNumbers:
    """The fitted laws of both plants (the plant's, and ``*0`` the plant without ageing).

    Attributes
    ----------
    a, a_r2 : float
        The slope of ``v1`` against frequency on the amplitude row [m] and its R².
    c, c_r2 : float
        The slope of ``v1`` against ``sqrt(A)`` on the frequency row [m^½/s] and its R².
    kappa, kappa_r2 : float
        The law ``v1 = kappa f sqrt(A)`` [m^½] and its R²; ``kappa0_r2`` without ageing.
    row_agreement : float
        The largest relative difference of the row slopes from the law's (a fraction).
    p, q : float
        The free exponents of frequency and amplitude, with ``p_ci``, ``q_ci`` their 95 % half-widths;
        ``p0``, ``q0`` without ageing.
    """

    a: float
    a_r2: float
    c: float
    c_r2: float
    kappa: float
    kappa_r2: float
    row_agreement: float
    p: float
    p_ci: float
    q: float
    q_ci: float
    p0: float
    q0: float
    kappa0_r2: float


def law_numbers(results) -> LawNumbers:
    """The :class:`LawNumbers` of the chapter's results."""
    f, f0, d = results.fits["plant"], results.fits["no_ageing"], results.design

    def half(bounds):
        return (bounds[1] - bounds[0]) / 2

    agreement = max(abs(f.frequency_fit.slope / (f.law.kappa * np.sqrt(d.row_amplitude)) - 1),
                    abs(f.amplitude_fit.slope / (f.law.kappa * d.row_frequency) - 1))
    return LawNumbers(
        a=f.frequency_fit.slope, a_r2=f.frequency_fit.r_squared, c=f.amplitude_fit.slope,
        c_r2=f.amplitude_fit.r_squared, kappa=f.law.kappa, kappa_r2=f.law.r_squared, row_agreement=agreement,
        p=f.power.frequency_exponent, p_ci=half(f.power.interval("frequency_exponent")),
        q=f.power.amplitude_exponent, q_ci=half(f.power.interval("amplitude_exponent")),
        p0=f0.power.frequency_exponent, q0=f0.power.amplitude_exponent, kappa0_r2=f0.law.r_squared)


@dataclass(frozen=True)
class PreslidingNumbers:
    """The law's presliding distance against the plant's, and where the plant leaves the laws.

    Attributes
    ----------
    law_distance : float
        The presliding distance the law implies [m].
    presliding_range, range_speed : float
        The plant's presliding range [m] and the reversal speed it is measured at [m/s].
    range_scan_min, range_scan_max : float
        The range over the scan of reversal speeds [m].
    full_yield, virgin_distance, masing_distance : float
        The distance to full yield, along the virgin curve and along a Masing branch [m].
    masing_ratio, masing_ratio0 : float
        The law's distance over the Masing distance, with and without ageing.
    run_min, run_max, run0_min, run0_max : float
        The presliding distances of the sweep's runs, with and without ageing [m].
    dwell_min, dwell_max : float
        The runs' dwell at the reversal [s].
    residual_max : float
        The largest residual of the law (a fraction), at ``residual_max_frequency`` [Hz];
        ``residual0_max`` the largest ``|residual|`` without ageing.
    residual_near_min, residual_near_max : float
        The residuals on the grid points around the reference's equivalent sinusoid.
    """

    law_distance: float
    presliding_range: float
    range_speed: float
    range_scan_min: float
    range_scan_max: float
    full_yield: float
    virgin_distance: float
    masing_distance: float
    masing_ratio: float
    masing_ratio0: float
    run_min: float
    run_max: float
    run0_min: float
    run0_max: float
    dwell_min: float
    dwell_max: float
    residual_max: float
    residual_max_frequency: float
    residual0_max: float
    residual_near_min: float
    residual_near_max: float


def _bracket(grid, value: float) -> tuple[float, float]:
    """The two neighbouring grid values around ``value`` (the end values if it lies outside)."""
    g = np.sort(np.asarray(grid, dtype=float))
    k = int(np.clip(np.searchsorted(g, value), 1, g.size - 1))
    return float(g[k - 1]), float(g[k])


def presliding_numbers(results) -> PreslidingNumbers:
    """The :class:`PreslidingNumbers` of the chapter's results."""
    p, p0 = results.presliding["plant"], results.presliding["no_ageing"]
    runs, runs0 = results.runs("plant"), results.runs("no_ageing")
    res, res0 = results.residuals("plant"), results.residuals("no_ageing")
    top = res.loc[res["residual"].idxmax()]
    # the grid points around the reference's mean equivalent sinusoid (rms method)
    a_lo, a_hi = _bracket(results.design.amplitudes, results.reference_design["amplitude_m"].mean())
    f_lo, f_hi = _bracket(results.design.frequencies, results.reference_design["frequency_rms_Hz"].mean())
    near = res[res["amplitude_m"].between(a_lo, a_hi) & res["frequency_Hz"].between(f_lo, f_hi)]
    scan = results.presliding_range
    d = "presliding_distance_m"
    return PreslidingNumbers(
        law_distance=p["law_distance_m"], presliding_range=scan["distance"], range_speed=scan["speed"],
        range_scan_min=min(scan["distances"]), range_scan_max=max(scan["distances"]),
        full_yield=p["full_yield_m"], virgin_distance=p["virgin_distance_m"], masing_distance=p["masing_distance_m"],
        masing_ratio=p["law_distance_m"] / p["masing_distance_m"],
        masing_ratio0=p0["law_distance_m"] / p0["masing_distance_m"],
        run_min=runs[d].min(), run_max=runs[d].max(), run0_min=runs0[d].min(), run0_max=runs0[d].max(),
        dwell_min=runs["dwell_s"].min(), dwell_max=runs["dwell_s"].max(),
        residual_max=top["residual"], residual_max_frequency=top["frequency_Hz"],
        residual0_max=res0["residual"].abs().max(), residual_near_min=near["residual"].min(),
        residual_near_max=near["residual"].max())


@dataclass(frozen=True)
class DesignNumbers:
    """The band designed for the paper's reference, over its seeds.

    Attributes
    ----------
    seeds : int
        The reference seeds.
    v1_rms, v1_reversal : tuple
        ``(mean, half-width of its interval)`` of ``v1`` with each amplitude method [m/s].
    method_gap : float
        The mean ``v1 reversal / v1 rms - 1`` (a fraction).
    """

    seeds: int
    v1_rms: tuple
    v1_reversal: tuple
    method_gap: float


def design_numbers(results) -> DesignNumbers:
    """The :class:`DesignNumbers` of the chapter's results."""
    d = results.reference_design

    def band(method):
        mean, low, high = interval(d[f"v1_{method}_m_per_s"].to_numpy(float))
        return mean, (high - low) / 2

    return DesignNumbers(seeds=len(d), v1_rms=band("rms"), v1_reversal=band("reversal"),
                         method_gap=float((d["v1_reversal_m_per_s"] / d["v1_rms_m_per_s"] - 1).mean()))


@dataclass(frozen=True)
class ClosedLoopNumbers:
    """The SMC around the design: the optimum factor on ``v1``, its gain, and the shape of the curve.

    Attributes
    ----------
    optimum : float
        The factor on the designed ``v1`` with the least mean RMS error; ``optimum_v1`` its ``v1`` [m/s].
    rms_optimum, rms_design, rms_zero, rms_largest_factor : float
        The mean RMS error at the optimum, at the design, at factor 0 and at the largest factor [m].
    ratio : tuple
        ``(ratio, low, high)``: RMS error at the optimum over that at the design, paired over the seeds.
    same_optimum : int
        The seeds whose own optimum is the common one.
    worse_low, worse_high : float
        The range of factors below 1 whose RMS error is decidedly above that at factor 0: the interval of
        the paired ratio over the seeds lies wholly above 1 (:func:`frictionlib.verdicts.threshold`); 0 if none.
    largest_factor : float
        The largest factor of the sweep.
    max_error_factor : float
        The factor of the least mean maximum error; ``max_error_design``, ``max_error_at`` the mean
        maximum error at the design and there [m].
    velocity_error_min, velocity_error_max : float
        The range of the RMS velocity error [m/s].
    optimum_gap : float
        The optimum's ``v1`` above the design's [m/s]; ``optimum_gap_ratio`` over the velocity error
        at the design.
    share_design, share_optimum : float
        The fraction of the time in presliding at the design and at the optimum.
    seeds : int
        The seeds of the sweep.
    """

    optimum: float
    optimum_v1: float
    rms_optimum: float
    rms_design: float
    ratio: tuple
    same_optimum: int
    worse_low: float
    worse_high: float
    rms_zero: float
    largest_factor: float
    rms_largest_factor: float
    max_error_factor: float
    max_error_design: float
    max_error_at: float
    velocity_error_min: float
    velocity_error_max: float
    optimum_gap: float
    optimum_gap_ratio: float
    share_design: float
    share_optimum: float
    seeds: int


def closed_loop_numbers(results) -> ClosedLoopNumbers:
    """The :class:`ClosedLoopNumbers` of the chapter's closed-loop sweep."""
    c = results.closed_loop
    rms, mx = c.rms_error.mean(axis=0), c.max_error.mean(axis=0)
    i, j = c.optimum_index, c.design_index
    worse = np.array([f for idx, f in enumerate(c.factors) if 0 < f < 1
                      and threshold(Estimate(*c.ratio_to(0, of=idx)), 1.0, ABOVE) == REPRODUCES])
    k = int(np.argmin(mx))
    verr = c.velocity_error_rms.mean(axis=0)
    gap = (c.v1[:, i] - c.v1[:, j]).mean()
    return ClosedLoopNumbers(
        optimum=c.optimum_factor, optimum_v1=c.v1[:, i].mean(), rms_optimum=rms[i], rms_design=rms[j],
        ratio=c.ratio_to(j), same_optimum=int(np.sum(np.isclose(c.seed_optimum_factor, c.optimum_factor))),
        worse_low=float(worse.min()) if worse.size else 0.0, worse_high=float(worse.max()) if worse.size else 0.0,
        rms_zero=rms[0], largest_factor=float(c.factors[-1]), rms_largest_factor=rms[-1],
        max_error_factor=float(c.factors[k]), max_error_design=mx[j], max_error_at=mx[k],
        velocity_error_min=float(verr.min()), velocity_error_max=float(verr.max()), optimum_gap=gap,
        optimum_gap_ratio=gap / verr[j], share_design=c.presliding_fraction[:, j].mean(),
        share_optimum=c.presliding_fraction[:, i].mean(), seeds=c.seeds.size)
