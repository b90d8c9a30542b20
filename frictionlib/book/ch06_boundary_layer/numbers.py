"""The numbers chapter 6's prose quotes, from the stored products (:class:`.report.BoundaryLayerResults`).

Each function returns one group of named quantities in SI units (a layer width
``Phi`` in m/s, as ``s``; ratios and fractions plain). The chapter owns the
glue names and applies the display unit (``display.glue(name, q.x, unit="mm/s")``);
nothing here knows either. A paired ratio is ``(ratio, low, high)``
(:func:`frictionlib.stats.paired_ratio`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.stats import paired_ratio
from frictionlib.units import MM
from frictionlib.book.ch06_boundary_layer.experiments import switching_gains

__all__ = ["DesignNumbers", "design_numbers", "LawComparison", "ComparisonNumbers", "comparison_numbers",
           "SweepNumbers", "sweep_numbers", "BoundNumbers", "bound_numbers"]

@dataclass(frozen=True)
class DesignNumbers:
    """The switching law's gains, its sampling steps and the layers compared.

    Attributes
    ----------
    bandwidth : float
        ``lambda`` [1/s]; ``period`` the control period [s].
    gain_sliding, gain_presliding : float
        The switching gain ``K`` in sliding and in presliding [N].
    step_sliding, step_presliding : float
        The sampling step ``delta`` of ``s`` in each regime [m/s].
    paper_width : float
        The paper's layer ``Phi`` [m/s]; ``paper_thickness``: ``Phi / lambda`` [m].
    paper_over_step_sliding, paper_over_step_presliding : float
        The paper's ``Phi`` over each step.
    recommended_width : float
        The recommended ``Phi`` [m/s]; ``recommended_error_bound``: its ``Phi / lambda`` [m].
    """

    bandwidth: float
    period: float
    gain_sliding: float
    gain_presliding: float
    step_sliding: float
    step_presliding: float
    paper_width: float
    paper_thickness: float
    paper_over_step_sliding: float
    paper_over_step_presliding: float
    recommended_width: float
    recommended_error_bound: float


def design_numbers(results) -> DesignNumbers:
    """The :class:`DesignNumbers` of the chapter's results."""
    step, gains, lam = results.steps, switching_gains(results.params), results.lam
    return DesignNumbers(
        bandwidth=lam, period=results.period, gain_sliding=gains["sliding"], gain_presliding=gains["presliding"],
        step_sliding=step["sliding"], step_presliding=step["presliding"], paper_width=results.paper_width,
        paper_thickness=results.paper_width / lam, paper_over_step_sliding=results.paper_width / step["sliding"],
        paper_over_step_presliding=results.paper_width / step["presliding"],
        recommended_width=results.recommended, recommended_error_bound=results.recommended / lam)


@dataclass(frozen=True)
class LawComparison:
    """One layer against the switching law, paired over the seeds: each ``(ratio, low, high)``.

    Attributes
    ----------
    rms, max, tv : tuple
        RMS error, maximum error and control total variation over the switching law's.
    tv_factor : float
        ``1 / tv`` ratio: how many times less the control varies.
    """

    rms: tuple
    max: tuple
    tv: tuple
    tv_factor: float


@dataclass(frozen=True)
class ComparisonNumbers:
    """The comparison at the paper's width and at the recommended one.

    Attributes
    ----------
    runs : int
        The paired runs (seeds).
    paper, recommended : LawComparison
        Each layer against the switching law.
    paper_rms_ratio_paper, paper_max_ratio_paper : float
        The paper's own layer-over-switching ratios of its Figure 9.
    layer_rms : float
        Our mean RMS error at the paper's width [m]; ``paper_layer_rms`` the paper's [m].
    """

    runs: int
    paper: LawComparison
    recommended: LawComparison
    paper_rms_ratio_paper: float
    paper_max_ratio_paper: float
    layer_rms: float
    paper_layer_rms: float


def comparison_numbers(results) -> ComparisonNumbers:
    """The :class:`ComparisonNumbers` of the chapter's results."""
    switching = results.law_runs("switching")

    def against(law):
        runs = results.law_runs(law)
        r = {short: paired_ratio(runs[col].to_numpy(), switching[col].to_numpy())
             for col, short in (("rms_error_m", "rms"), ("max_error_m", "max"), ("control_tv_N_per_s", "tv"))}
        return LawComparison(rms=r["rms"], max=r["max"], tv=r["tv"], tv_factor=1.0 / r["tv"][0])

    p = results.paper
    return ComparisonNumbers(
        runs=len(switching), paper=against("paper"), recommended=against("recommended"),
        paper_rms_ratio_paper=p["boundary_layer"]["rms_error_mm"] / p["switching"]["rms_error_mm"],
        paper_max_ratio_paper=p["boundary_layer"]["max_error_mm"] / p["switching"]["max_error_mm"],
        layer_rms=results.law_runs("paper")["rms_error_m"].mean(),
        paper_layer_rms=p["boundary_layer"]["rms_error_mm"] / MM)      # the paper's mm


@dataclass(frozen=True)
class SweepNumbers:
    """The width sweep (true state unless named; ``recommended`` is the recommended width).

    Attributes
    ----------
    grid_seeds, widths : int
        The references per width and the widths swept.
    width_min, width_max : float
        The sweep's range of ``Phi`` [m/s].
    chatter_frequency : float
        The frequency above which the control's power counts as chattering [Hz].
    better_low, better_high : float
        The narrowest and widest ``Phi`` that beat the switching law in RMS and maximum error [m/s].
    rms_above_at : float
        The narrowest ``Phi`` beyond the recommended one whose RMS error exceeds the switching law's [m/s].
    tv_factor_true, tv_factor_noisy : float
        The switching law's control total variation over that at the recommended width,
        true state and noisy position.
    floor_ratio : float
        The smallest total variation with the noisy position over that with the true state.
    pick_true, pick_noisy : float
        The width the sweep's rule picks with each [m/s]; ``chatter_factor`` the rule's tolerance.
    recommended_rms, recommended_max : float
        RMS and maximum error at the recommended width over the switching law's.
    tv_factor_low, tv_factor_high : float
        The range of the total variation's reduction past ``delta_s / 2``.
    estimate_share : float
        The estimate's share of the control's total variation past the recommended width.
    switch_rate_factor : float
        The switching law's regime-switch rate over the mean past ``delta_s / 2``.
    """

    grid_seeds: int
    widths: int
    width_min: float
    width_max: float
    chatter_frequency: float
    better_low: float
    better_high: float
    rms_above_at: float
    tv_factor_true: float
    tv_factor_noisy: float
    floor_ratio: float
    pick_true: float
    pick_noisy: float
    chatter_factor: float
    recommended_rms: float
    recommended_max: float
    tv_factor_low: float
    tv_factor_high: float
    estimate_share: float
    switch_rate_factor: float


def sweep_numbers(results) -> SweepNumbers:
    """The :class:`SweepNumbers` of the chapter's results."""
    s, mean, _, _, switching = results.settings, *results.grouped("true_state")
    widths = mean.index.to_numpy()
    better = widths[(mean["rms_error_m"] < switching["rms_error_m"])
                    & (mean["max_error_m"] < switching["max_error_m"])]
    beyond = widths[(widths > results.recommended) & (mean["rms_error_m"].to_numpy() > switching["rms_error_m"])]
    noisy, _, _, noisy_sw = results.grouped("kalman")
    rec = widths[np.isclose(widths, results.recommended, rtol=1e-9, atol=0.0)][0]
    past = mean[widths > results.steps["presliding"] / 2]
    tv = "control_tv_N_per_s"
    return SweepNumbers(
        grid_seeds=len(s.reference_seeds), widths=widths.size, width_min=s.width_min, width_max=s.width_max,
        chatter_frequency=s.chatter_frequency, better_low=better.min(), better_high=better.max(),
        rms_above_at=beyond.min(), tv_factor_true=switching[tv] / mean.loc[rec, tv],
        tv_factor_noisy=noisy_sw[tv] / noisy.loc[rec, tv], floor_ratio=noisy[tv].min() / mean[tv].min(),
        pick_true=results.sweep_rule_width("true_state"), pick_noisy=results.sweep_rule_width("kalman"),
        chatter_factor=s.chatter_tolerance_factor,
        recommended_rms=mean.loc[rec, "rms_error_m"] / switching["rms_error_m"],
        recommended_max=mean.loc[rec, "max_error_m"] / switching["max_error_m"],
        tv_factor_low=switching[tv] / past[tv].max(), tv_factor_high=switching[tv] / past[tv].min(),
        estimate_share=float((past["estimate_tv_N_per_s"] / past[tv]).loc[
            past.index[past.index > results.recommended]].mean()),
        switch_rate_factor=switching["regime_switch_rate_per_s"] / past["regime_switch_rate_per_s"].mean())


@dataclass(frozen=True)
class BoundNumbers:
    """The bound ``|e| <= Phi / lambda``: where it holds on the frictionless plant, how it breaks on the plant.

    Attributes
    ----------
    bound_fraction, big_fraction : float
        The disturbance bounds tried, as fractions of ``K``: the one below ``K`` and the largest.
    stable_low, stable_high : float
        The range of the largest ``|e|`` over the bound where the layer is stable in both regimes.
    outside_max : float
        The largest fraction of time outside the bound on the plant, past ``delta_s / 2``.
    breach_until : float
        The widest layer whose bound the plant breaches [m/s] (NaN if none does).
    """

    bound_fraction: float
    big_fraction: float
    stable_low: float
    stable_high: float
    outside_max: float
    breach_until: float


def bound_numbers(results) -> BoundNumbers:
    """The :class:`BoundNumbers` of the chapter's results."""
    step = results.steps
    below = results.bound[results.bound["disturbance_fraction"] < 1.0]
    stable = below[(below["boundary_layer_m_per_s"] > step["sliding"] / 2)
                   & (below["boundary_layer_m_per_s"] <= step["presliding"] * (1 + 1e-9))]
    mean = results.grouped("true_state")[0]
    past = mean[mean.index.to_numpy() > step["presliding"] / 2]
    return BoundNumbers(
        bound_fraction=float(below["disturbance_fraction"].iloc[0]),
        big_fraction=float(results.bound["disturbance_fraction"].max()),
        stable_low=float(stable["max_error_over_bound"].min()), stable_high=float(stable["max_error_over_bound"].max()),
        outside_max=float(past["fraction_error_outside_bound"].max()),
        breach_until=float(mean.index[mean["max_error_over_bound"] > 1.0].max()))
