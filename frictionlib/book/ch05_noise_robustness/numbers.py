"""The numbers chapter 5's prose quotes that take more than reading one stored value.

Each function returns one group of named quantities in SI units (ratios and
fractions plain, a fraction is not a percentage); a paired ratio is
``(ratio, low, high)``. The chapter owns the glue names, applies the display
units and words the verdicts (``display.interval_text`` formats a ratio with its
interval); nothing here knows either. A function raises ValueError when the
results no longer have the shape the chapter's text describes, so the prose is
revisited rather than silently wrong.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.stats

from frictionlib import stats
from frictionlib.metrics import rms_error
from frictionlib.verdicts import ABOVE, Estimate, compare, first_decided
from frictionlib.book.ch05_noise_robustness.common import NoiseLoop, switching_gains
from frictionlib.book.ch05_noise_robustness.estimation import BACKWARD, KALMAN_2, KALMAN_3
from frictionlib.book.ch05_noise_robustness.sweeps import YES, claim_cells, onset_cells
from frictionlib.book.ch05_noise_robustness.table3 import Figure8Runs, Table3Result, paper_table3, scheme_ratio

__all__ = ["SetupNumbers", "setup_numbers", "SchemeTable3", "Table3Numbers", "table3_numbers", "SchemeFigure8",
           "Figure8Numbers", "figure8_numbers", "SweepNumbers", "sweep_numbers", "GainMarginNumbers",
           "gain_margin_numbers", "SensorNumbers", "EstimatorNumbers", "estimator_numbers"]


@dataclass(frozen=True)
class SetupNumbers:
    """The chapter's setup: the disturbance, the pairs, the record, the other readings of "5 %".

    Attributes
    ----------
    disturbance_std : float
        The disturbance's standard deviation [N]; ``nominal_force`` the mean control force it is a fraction of [N].
    pairs, sweep_pairs : int
        The (reference, disturbance) pairs of Table 3 and of the sweeps.
    record, transient : float
        The record's length and its transient [s].
    readings_close : float
        The largest multiple of the chosen level among the readings close to it.
    inertia_smaller, position_larger : float
        How many times smaller the inertia reading and how many times larger the position reading is.
    max_level : float
        The largest level multiplier of the sweep.
    """

    disturbance_std: float
    nominal_force: float
    pairs: int
    sweep_pairs: int
    record: float
    transient: float
    readings_close: float
    inertia_smaller: float
    position_larger: float
    max_level: float


def setup_numbers(loop: NoiseLoop, readings: pd.DataFrame) -> SetupNumbers:
    """The :class:`SetupNumbers` of the loop and the readings of the level (``disturbance_readings``)."""
    multiple = readings.set_index("reading").multiple
    return SetupNumbers(
        disturbance_std=loop.disturbance_std, nominal_force=loop.nominal_force_mean, pairs=loop.n_pairs,
        sweep_pairs=min(loop.settings.sweep_pairs, loop.n_pairs), record=(loop.n_samples - 1) * loop.period,
        transient=loop.transient,
        readings_close=float(multiple[["rms_u_ff", "max_abs_u_ff", "smc_friction_estimate"]].max()),
        inertia_smaller=1.0 / float(multiple["mean_abs_inertia"]),
        position_larger=float(multiple["position_through_p_gain"]),
        max_level=max(loop.noise.disturbance_level_multipliers))


@dataclass(frozen=True)
class SchemeTable3:
    """One scheme of Table 3: the paper's ratio, ours ``(ratio, low, high)``, the noise-free RMS error [m]
    and ours over the paper's."""

    paper_ratio: float
    ratio: tuple
    noise_free: float
    over_paper: float


@dataclass(frozen=True)
class Table3Numbers:
    """The paper's Table 3 redone.

    Attributes
    ----------
    pff, smc : SchemeTable3
        Each scheme.
    ordering : tuple
        ``(ratio, low, high)`` of P+FF's ratio over the SMC's, paired; ``paper_ordering`` the paper's.
    pairs : int
        The pairs; ``pairs_needed`` how many pairs the ordering would need at this spread when its
        interval includes 1 (``inf`` for a mean of exactly 1, None when the interval excludes 1).
    """

    pff: SchemeTable3
    smc: SchemeTable3
    ordering: tuple
    paper_ordering: float
    pairs: int
    pairs_needed: float | None


def table3_numbers(result: Table3Result, paper) -> Table3Numbers:
    """The :class:`Table3Numbers` of the Table 3 runs and the paper's numbers (``config.paper``)."""
    theirs = paper_table3(paper).set_index(["scheme", "measure"])

    def scheme(label):
        row = result.row(label)
        return SchemeTable3(paper_ratio=float(theirs.loc[(label, "rms"), "ratio"]),
                            ratio=(float(row.ratio), float(row.ratio_low), float(row.ratio_high)),
                            noise_free=float(row.noise_free_m),
                            over_paper=float(row.noise_free_m / theirs.loc[(label, "rms"), "noise_free_m"]))

    pff, smc = scheme("P+FF"), scheme("SMC")
    mean, low, high = stats.interval(scheme_ratio(result.runs))
    n = int(result.row("SMC").n_pairs)
    needed = None
    if low <= 1.0 <= high:
        needed = int(np.ceil(n * (0.5 * (high - low) / abs(mean - 1.0)) ** 2)) if mean != 1.0 else np.inf
    return Table3Numbers(pff=pff, smc=smc, ordering=(mean, low, high),
                         paper_ordering=pff.paper_ratio / smc.paper_ratio, pairs=n, pairs_needed=needed)


@dataclass(frozen=True)
class SchemeFigure8:
    """One scheme on the example pair: disturbed over noise-free RMS error, the noise-free RMS error and
    the RMS of the error the disturbance adds [m]."""

    ratio: float
    noise_free: float
    added: float


@dataclass(frozen=True)
class Figure8Numbers:
    """The paper's Figure 8 redone on one pair: its seeds and each scheme."""

    reference_seed: int
    disturbance_seed: int
    pff: SchemeFigure8
    smc: SchemeFigure8


def figure8_numbers(runs: Figure8Runs) -> Figure8Numbers:
    """The :class:`Figure8Numbers` of the example pair's runs."""
    rms = runs.rms().set_index("scheme")
    T = float(runs.t[1] - runs.t[0])

    def scheme(label):
        added = runs.error_disturbed[label] - runs.error_noise_free[label]
        return SchemeFigure8(ratio=float(rms.loc[label, "ratio"]), noise_free=float(rms.loc[label, "noise_free_m"]),
                             added=float(rms_error(added, T, runs.transient)))

    return Figure8Numbers(reference_seed=runs.reference_seed, disturbance_seed=runs.disturbance_seed,
                          pff=scheme("P+FF"), smc=scheme("SMC"))


@dataclass(frozen=True)
class SweepNumbers:
    """The level and bandwidth sweep (white disturbance unless named).

    Attributes
    ----------
    barely_changed : float
        The change of the RMS error that counts as barely changed (a fraction).
    smc_flat_level, smc_flat_sigma : float
        The largest level (multiplier) up to which the SMC barely changes, and its disturbance std [N].
    claim_holds, disturbed_cells : int
        The cells in which the paper's claim holds, of all disturbed cells.
    next_level, next_verdict, next_ratio : float, str, tuple
        The next level, its barely-changed verdict (``yes``/``no``/``undecided``) and the SMC's
        ``(ratio, low, high)`` there; None if the SMC barely changes at every level.
    levels, relations : list
        The white sweep's levels and, at each, whether the SMC's ratio is ``above`` or ``below`` the
        P+FF's or ``within the noise`` of it (:func:`frictionlib.verdicts.compare` on the two intervals).
    crossover_level : float
        The level from which the SMC's ratio is decidedly above the P+FF's at every higher level
        (:func:`frictionlib.verdicts.first_decided`); ``smc_cross``, ``pff_cross`` their
        ``(ratio, low, high)`` there.
    top_level, top_sigma : float
        The largest level and its std [N]; ``top_sigma_over_force`` over the nominal force.
    smc_top_ratio : float
        The SMC's ratio there; ``pff_top`` P+FF's ``(ratio, low, high)``, ``pff_top_grows`` whether it
        reaches the paper's factor (``yes``/``no``/``undecided``).
    band_level : float
        The level of the bandwidth sweep; ``band_levels`` all its levels, sorted.
    smc_band, pff_band : list
        ``(bandwidth [Hz] or inf for white, ratio)`` of each scheme at ``band_level``, as the table holds them.
    smc_slow_vs_white : str
        Whether the SMC's ratio for the slowest disturbance at ``band_level`` is ``above``, ``below`` or
        ``within the noise`` of its ratio for the white one (decided on the two intervals).
    p_loop_frequency : float
        The P+FF's loop frequency ``sqrt(K_p / m) / (2 pi)`` [Hz]; ``filter_order`` the disturbance filter's order.
    """

    barely_changed: float
    smc_flat_level: float
    smc_flat_sigma: float
    claim_holds: int
    disturbed_cells: int
    next_level: float | None
    next_verdict: str | None
    next_ratio: tuple | None
    levels: list
    relations: list
    crossover_level: float
    smc_cross: tuple
    pff_cross: tuple
    top_level: float
    top_sigma: float
    top_sigma_over_force: float
    smc_top_ratio: float
    pff_top: tuple
    pff_top_grows: str
    band_level: float
    band_levels: list
    smc_band: list
    pff_band: list
    smc_slow_vs_white: str
    p_loop_frequency: float
    filter_order: int


def sweep_numbers(summary: pd.DataFrame, loop: NoiseLoop, paper_ratio: float) -> SweepNumbers:
    """The :class:`SweepNumbers` of the sweep's summary; ValueError if the SMC does not barely change at
    the lowest level or its ratio is not decidedly above the P+FF's from some level to the top of the
    sweep (the chapter's text would no longer fit)."""
    settings = loop.settings
    cells = claim_cells(summary, paper_ratio, settings.barely_changed)
    white = cells[np.isinf(cells.bandwidth_Hz)].sort_values("level").reset_index(drop=True)
    flat = white.smc_flat == YES
    if not flat.iloc[0]:
        raise ValueError("the SMC does not barely change at the lowest swept level: revisit the chapter's text")
    last = int(np.argmin(flat.to_numpy())) - 1 if not flat.all() else len(white) - 1
    nxt = white.iloc[last + 1] if last + 1 < len(white) else None
    ratio = lambda r, name: (r[f"{name}_rms_ratio"], r[f"{name}_rms_ratio_low"], r[f"{name}_rms_ratio_high"])  # noqa: E731
    smc_ratios = [Estimate(*ratio(r, "smc")) for _, r in white.iterrows()]
    pff_ratios = [Estimate(*ratio(r, "pff")) for _, r in white.iterrows()]
    levels = [float(x) for x in white.level]
    decided = first_decided(levels, smc_ratios, pff_ratios, ABOVE)
    if decided is None:
        raise ValueError("the SMC's ratio is not decidedly above the P+FF's from any level of the white sweep "
                         "to its top: revisit the chapter's text")
    cross, top = white.iloc[decided[0]], white.iloc[-1]
    band_level = max(settings.bandwidth_levels)
    band = summary[(summary.level == band_level)]

    def per_bandwidth(scheme):
        rows = band[band.scheme == scheme]
        return list(zip(rows.bandwidth_Hz, rows.rms_ratio))

    smc_rows = band[band.scheme == "SMC"].sort_values("bandwidth_Hz")
    interval = lambda r: Estimate(r.rms_ratio, r.rms_ratio_low, r.rms_ratio_high)  # noqa: E731
    white_rows = smc_rows[np.isinf(smc_rows.bandwidth_Hz)]
    if white_rows.empty or len(smc_rows) < 2:
        raise ValueError("the bandwidth sweep needs a white and a coloured SMC cell at its level: revisit its levels")
    smc_slow_vs_white = compare(interval(smc_rows.iloc[0]), interval(white_rows.iloc[0]))

    pff = loop.params["P+FF"]
    return SweepNumbers(
        barely_changed=settings.barely_changed, smc_flat_level=white.level[last], smc_flat_sigma=white.std_N[last],
        claim_holds=int((cells.claim_holds == YES).sum()), disturbed_cells=len(cells),
        next_level=None if nxt is None else nxt.level, next_verdict=None if nxt is None else nxt.smc_flat,
        next_ratio=None if nxt is None else (nxt.smc_rms_ratio, nxt.smc_rms_ratio_low, nxt.smc_rms_ratio_high),
        levels=levels, relations=[compare(a, b) for a, b in zip(smc_ratios, pff_ratios)],
        crossover_level=cross.level, smc_cross=ratio(cross, "smc"), pff_cross=ratio(cross, "pff"),
        top_level=top.level, top_sigma=top.std_N, top_sigma_over_force=top.std_N / loop.nominal_force_mean,
        smc_top_ratio=top.smc_rms_ratio, pff_top=(top.pff_rms_ratio, top.pff_rms_ratio_low, top.pff_rms_ratio_high),
        pff_top_grows=top.pff_grows, band_level=band_level, band_levels=sorted(settings.bandwidth_levels),
        smc_band=per_bandwidth("SMC"), pff_band=per_bandwidth("P+FF"), smc_slow_vs_white=smc_slow_vs_white,
        p_loop_frequency=float(np.sqrt(np.max(pff.proportional_gain) / np.max(loop.plant.mass)) / (2 * np.pi)),
        filter_order=loop.noise.disturbance_filter_order)


@dataclass(frozen=True)
class GainMarginNumbers:
    """The SMC's switching gain against the disturbance, at the ``std/K`` points every gain was run at.

    Attributes
    ----------
    gain_scales : list
        The gain multipliers, sorted.
    k_sliding, k_presliding, eta, f_p : float
        The tuned SMC's switching gains [N], reaching rate [m/s²] and sliding uncertainty [N].
    low_point, high_point : float
        The smallest and largest shared ``std/K``; ``low_range``, ``high_range`` the ``(min, max)`` of
        the RMS ratio over the gains there.
    exceed_low, exceed_high : float
        The probability that a Gaussian disturbance of that ``std/K`` exceeds ``K`` (fractions).
    changed_sigma : float
        The disturbance std at which the tuned gain's error has changed [N]; ``changed_multiple`` over
        the chapter's level.
    """

    gain_scales: list
    k_sliding: float
    k_presliding: float
    eta: float
    f_p: float
    low_point: float
    low_range: tuple
    high_point: float
    high_range: tuple
    exceed_low: float
    exceed_high: float
    changed_sigma: float
    changed_multiple: float


def gain_margin_numbers(summary: pd.DataFrame, loop: NoiseLoop) -> GainMarginNumbers:
    """The :class:`GainMarginNumbers` of the gain sweep's summary; ValueError if fewer than two ``std/K``
    points are shared by every gain."""
    s = summary[summary.level > 0].assign(point=lambda d: d.std_over_K.round(9))
    scales = sorted(s.gain_scale.unique())
    common = sorted(set.intersection(*(set(s[s.gain_scale == g].point) for g in scales)))
    if len(common) < 2:
        raise ValueError("the gain sweep needs two std/K points shared by every gain: revisit its levels")
    low, high = common[0], common[-1]
    ranges = {p: s[s.point == p].rms_ratio for p in (low, high)}
    smc = loop.params["SMC"]
    k_sliding, k_presliding = (float(np.max(k)) for k in switching_gains(smc))
    onset = onset_cells(summary, loop.settings.barely_changed).set_index("gain_scale")
    tuned = onset.loc[1.0] if 1.0 in onset.index else onset.iloc[0]

    def exceed(point):          # P(|d| > K), d ~ N(0, (point K)^2)
        return 2 * scipy.stats.norm.sf(1.0 / point)

    return GainMarginNumbers(
        gain_scales=scales, k_sliding=k_sliding, k_presliding=k_presliding, eta=float(np.max(smc.reaching_rate)),
        f_p=float(np.max(smc.sliding_uncertainty)), low_point=low,
        low_range=(float(ranges[low].min()), float(ranges[low].max())), high_point=high,
        high_range=(float(ranges[high].min()), float(ranges[high].max())), exceed_low=exceed(low),
        exceed_high=exceed(high), changed_sigma=float(tuned.changed_std_N),
        changed_multiple=float(tuned.changed_std_N) / loop.disturbance_std)


@dataclass(frozen=True)
class SensorNumbers:
    """The SMC with one velocity source on one sensor: the RMS velocity error [m/s], the fraction of
    the time its regime is misjudged and its tracking cost over the true state; ``velocity_interval`` and
    ``cost_interval`` are the first and the last as ``(mean, low, high)``, for comparisons decided on them."""

    velocity_error: float
    misjudged: float
    cost: float
    velocity_interval: tuple
    cost_interval: tuple


@dataclass(frozen=True)
class EstimatorNumbers:
    """The measured positions: each velocity source on each sensor, and what bounds the velocity error.

    Attributes
    ----------
    coarse_scale : float
        The coarsest sensor's multiple of the stored resolution and noise.
    sensors : dict
        ``{(sensor, source): SensorNumbers}`` for the sensors ``exact``, ``stored``, ``coarse`` and the
        sources ``backward``, ``kalman2``, ``kalman3``, in that order.
    kt_over_m : float
        ``K T / m``, the velocity step the switching gain makes in one period [m/s].
    noise_only : float
        ``sqrt(2 var) / T``, the velocity error of a backward difference from the noise alone [m/s].
    pff_sensor : dict
        P+FF's ``(ratio, low, high)`` of RMS error over the true state, sensors ``stored`` and ``coarse``.
    pff_kd : float
        P+FF's derivative gain [N s/m].
    """

    coarse_scale: float
    sensors: dict
    kt_over_m: float
    noise_only: float
    pff_sensor: dict
    pff_kd: float


#: the velocity sources of the comparison, by the short name the numbers use
SOURCES = {"backward": BACKWARD, "kalman2": KALMAN_2, "kalman3": KALMAN_3}


def estimator_numbers(summary: pd.DataFrame, loop: NoiseLoop) -> EstimatorNumbers:
    """The :class:`EstimatorNumbers` of the estimator comparison's summary (``estimators.csv``)."""
    coarse = max(s for s in loop.settings.sensor_scales if s > 0)
    scales = {"exact": 0.0, "stored": 1.0, "coarse": coarse}
    smc = summary[summary.scheme == "SMC"]
    sensors = {}
    for sensor, scale in scales.items():
        for short, source in SOURCES.items():
            row = smc[(smc.sensor_scale == scale) & (smc.source == source)]
            if row.empty:
                raise ValueError(f"the comparison has no SMC run with {source} at sensor scale {scale}")
            row = row.iloc[0]
            velocity = tuple(float(row[f"velocity_error_m_per_s{e}"]) for e in ("", "_low", "_high"))
            cost = tuple(float(row[f"rms_ratio{e}"]) for e in ("", "_low", "_high"))
            sensors[(sensor, short)] = SensorNumbers(velocity_error=velocity[0], misjudged=float(row.regime_misjudged),
                                                     cost=cost[0], velocity_interval=velocity, cost_interval=cost)
    k_sliding = float(np.max(switching_gains(loop.params["SMC"])[0]))
    pff = summary[summary.scheme == "P+FF"]
    pff_sensor = {}
    for sensor in ("stored", "coarse"):
        row = pff[pff.sensor_scale == scales[sensor]].iloc[0]
        pff_sensor[sensor] = (row.rms_ratio, row.rms_ratio_low, row.rms_ratio_high)
    return EstimatorNumbers(
        coarse_scale=coarse, sensors=sensors, kt_over_m=k_sliding * loop.period / float(np.max(loop.plant.mass)),
        noise_only=np.sqrt(2 * loop.noise.measurement_variance) / loop.period, pff_sensor=pff_sensor,
        pff_kd=float(np.max(loop.params["P+FF"].derivative_gain)))
