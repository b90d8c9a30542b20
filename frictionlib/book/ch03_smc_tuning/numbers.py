"""The numbers chapter 3's prose quotes that take more than reading one cell of a stored table.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage). The chapter owns the glue
names and applies the display unit (``display.glue(name, value, unit="%")``);
nothing here knows either.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from frictionlib.book.ch03_smc_tuning.table2 import half_widths
from frictionlib.book.ch03_smc_tuning.tuning import phase_margin_bound

__all__ = ["Margins", "margins", "SweepNumbers", "sweep_numbers", "StepCheckNumbers", "step_check_numbers",
           "VerdictNumbers", "verdict_numbers", "FeedforwardNumbers", "feedforward_numbers"]


@dataclass(frozen=True)
class Margins:
    """The stability margins a sensitivity peak of at most ``max_sensitivity`` guarantees.

    Attributes
    ----------
    gain : float
        The gain margin ``M_s / (M_s - 1)`` (a factor).
    phase : float
        The phase margin ``2 asin(1 / (2 M_s))`` [deg].
    """

    gain: float
    phase: float


def margins(max_sensitivity: float) -> Margins:
    """The :class:`Margins` of a sensitivity peak ``max_sensitivity`` (> 1; ValueError otherwise)."""
    phase = phase_margin_bound(max_sensitivity)
    return Margins(gain=max_sensitivity / (max_sensitivity - 1), phase=phase)


@dataclass(frozen=True)
class SweepNumbers:
    """What the SMC's one-gain-at-a-time sweeps show (mean RMS errors over the sweep's references).

    Attributes
    ----------
    first_over_chosen : float
        RMS error at the sweep's first bandwidth over that at the chosen bandwidth.
    first_over_last : float
        RMS error at the first bandwidth over that at the last one.
    best_reaching_rate : float
        The reaching rate of the smallest RMS error of the reaching-rate sweep [m/s²].
    best_reaching_force : float
        That reaching rate times the plant mass [N].
    reaching_improvement : float
        ``1 - smallest / chosen`` RMS error of the reaching-rate sweep (a fraction).
    """

    first_over_chosen: float
    first_over_last: float
    best_reaching_rate: float
    best_reaching_force: float
    reaching_improvement: float


def sweep_numbers(sweeps: pd.DataFrame, bandwidth: float, reaching_rate: float, mass: float) -> SweepNumbers:
    """The :class:`SweepNumbers` of the stored sweeps (``tuning_smc_sweeps.csv``) at the tuned gains.

    Parameters
    ----------
    sweeps : DataFrame
        One row per run: ``swept``, ``bandwidth`` [1/s], ``reaching_rate`` [m/s²], ``rms`` [m].
    bandwidth, reaching_rate : float
        The tuned SMC's gains (each a value of its sweep).
    mass : float
        The plant mass [kg].
    """
    mean = sweeps.groupby(["swept", "bandwidth", "reaching_rate"], sort=False)["rms"].mean()
    lam, eta = mean.loc["bandwidth"], mean.loc["reaching_rate"]
    at = lam.xs(bandwidth, level="bandwidth").iloc[0]
    best = eta.idxmin()[1]
    chosen = eta.xs(reaching_rate, level="reaching_rate").iloc[0]
    return SweepNumbers(first_over_chosen=lam.iloc[0] / at, first_over_last=lam.iloc[0] / lam.iloc[-1],
                        best_reaching_rate=best, best_reaching_force=mass * best,
                        reaching_improvement=1 - eta.min() / chosen)


@dataclass(frozen=True)
class StepCheckNumbers:
    """The plant-step check of Table 2 (:func:`.table2.step_size_check`), changes as fractions.

    Attributes
    ----------
    ff_seed_change : dict
        P+FF's largest per-reference ``|change|``, keyed by ``(measure, fine substeps)``.
    ff_mean_change : dict
        P+FF's change of the Table 2 mean, keyed the same way.
    other_mean_change : float
        The largest ``|change|`` of a Table 2 mean of every other scheme.
    other_over_half_width : float
        The largest of those changes over the relative half-width of its mean's interval.
    """

    ff_seed_change: dict
    ff_mean_change: dict
    other_mean_change: float
    other_over_half_width: float


def step_check_numbers(check: pd.DataFrame, table: pd.DataFrame) -> StepCheckNumbers:
    """The :class:`StepCheckNumbers` of a step-size check ``check`` and Table 2's summary ``table``."""
    c = check.set_index(["scheme", "measure", "fine"])
    ff = c.loc["P_feedforward"]
    steady = c.drop(index="P_feedforward", level="scheme")
    widths = half_widths(table)
    ratio = max(abs(r.mean_change) / widths[(s, m)] for (s, m, _), r in steady.iterrows())
    return StepCheckNumbers(ff_seed_change=ff["largest_seed_change"].to_dict(),
                            ff_mean_change=ff["mean_change"].to_dict(),
                            other_mean_change=steady["mean_change"].abs().max(),
                            other_over_half_width=ratio)


@dataclass(frozen=True)
class VerdictNumbers:
    """The comparisons behind chapter 3's verdicts.

    Attributes
    ----------
    paper_over_ours_smc : float
        The paper's SMC RMS error over ours.
    ff_over_p : float
        P+FF's mean RMS error over P's.
    smc_over_pdff, smc_over_pd : float
        The inverse of PD+FF's and PD's mean per-reference RMS ratio to the SMC.
    pd_natural_frequency : float
        ``sqrt(K_p / m) / (2 pi)`` of the tuned PD [Hz].
    sampling_frequency : float
        ``1 / T`` [Hz].
    tv_smc_over_pd : float
        The SMC's control total variation over PD's.
    """

    paper_over_ours_smc: float
    ff_over_p: float
    smc_over_pdff: float
    smc_over_pd: float
    pd_natural_frequency: float
    sampling_frequency: float
    tv_smc_over_pd: float


def verdict_numbers(table: pd.DataFrame, control: pd.DataFrame, pd_gain: float, mass: float,
                    period: float) -> VerdictNumbers:
    """The :class:`VerdictNumbers` of Table 2's summary ``table`` and the control table ``control``.

    Parameters
    ----------
    table : DataFrame
        :func:`.table2.summary` (``table2.csv``), one row per scheme.
    control : DataFrame
        :func:`.table2.control_table`, a ``control_tv`` column per scheme.
    pd_gain : float
        The tuned PD's proportional gain [N/m].
    mass, period : float
        The plant mass [kg] and the control period [s].
    """
    row = table.set_index("scheme")
    effort = control.set_index("scheme")["control_tv"]
    return VerdictNumbers(
        paper_over_ours_smc=row.loc["SMC", "paper_rms"] / row.loc["SMC", "rms"],
        ff_over_p=row.loc["P_feedforward", "rms"] / row.loc["P", "rms"],
        smc_over_pdff=1 / row.loc["PD_feedforward", "ratio_rms"],
        smc_over_pd=1 / row.loc["PD", "ratio_rms"],
        pd_natural_frequency=(pd_gain / mass) ** 0.5 / (2 * math.pi),
        sampling_frequency=1 / period,
        tv_smc_over_pd=effort["SMC"] / effort["PD"])


@dataclass(frozen=True)
class FeedforwardNumbers:
    """PD+FF's RMS error with the other friction estimates, against the identified GMS.

    Attributes
    ----------
    own_model_gain : float
        The identified GMS's RMS error over that with the plant's own model (how much the
        plant's own model improves on the identified one).
    no_friction_loss : float
        The RMS error with the inertia only over that with the identified GMS.
    """

    own_model_gain: float
    no_friction_loss: float


def feedforward_numbers(ff_check) -> FeedforwardNumbers:
    """The :class:`FeedforwardNumbers` of a :class:`.checks.FeedforwardCheck`."""
    ratio = ff_check.table().set_index("friction estimate")["rms_ratio"]
    return FeedforwardNumbers(own_model_gain=1 / ratio["plant's own model"],
                              no_friction_loss=ratio["none (inertia only)"])
