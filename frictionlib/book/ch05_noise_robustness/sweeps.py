"""How large and how slow may the disturbance be: the level and bandwidth sweep, and the SMC's gain margin.

- :func:`disturbance_sweep`: both schemes over the disturbance levels of
  ``data/noise.json`` (white) and its bandwidths (at ``bandwidth_levels``), on
  the sweep pairs, one batch; :func:`claim_table` says cell by cell whether the
  paper's statement holds there.
- :func:`gain_margin_sweep`: the SMC with its switching gain ``K`` scaled by
  ``gain_scales`` against band-limited disturbance levels, one batch;
  :func:`onset_table` gives, per gain, the largest disturbance it holds and
  the smallest it does not, relative to ``K``.

Every ratio is the per-pair ratio to the noise-free run on the same pair
(and, in the gain sweep, with the same gain), with its 95 % interval over the
pairs. The pipeline steps ``noise_sweeps`` and ``noise_gain_margin`` write the
summaries.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib.book.ch05_noise_robustness.common import SCHEMES, WHITE, NoiseLoop, RunBlock, disturbance_cells, interval_text, noise_loop, paired_ratios, run_blocks, scaled_smc_parameters, summarise, switching_gains

__all__ = ["SWEEP_FILE", "GAIN_MARGIN_FILE", "RATIO_MEASURES", "YES", "NO", "UNDECIDED", "sweep_cells",
           "disturbance_sweep", "bandwidth_label", "claim_cells", "claim_table", "gain_margin_sweep",
           "onset_cells", "onset_table", "produce_disturbance_sweep", "produce_gain_margin", "sweep_facts",
           "gain_margin_facts"]

SWEEP_FILE, GAIN_MARGIN_FILE = "disturbance_sweep.csv", "gain_margin.csv"
#: the measures every summary holds (means with their 95 % intervals)
RATIO_MEASURES = ("rms_error_m", "rms_ratio", "max_ratio")
#: verdict words of a cell, decided on the interval
YES, NO, UNDECIDED = "yes", "no", "undecided"


def sweep_cells(loop: NoiseLoop) -> list[tuple[float, float]]:
    """(level, bandwidth) cells of :func:`disturbance_sweep`: every level white, every bandwidth at ``bandwidth_levels``."""
    noise, settings = loop.noise, loop.settings
    cells = [(0.0, WHITE)] + [(float(lv), WHITE) for lv in noise.disturbance_level_multipliers if lv > 0]
    cells += [(float(lv), float(b)) for b in noise.disturbance_bandwidth_sweep for lv in settings.bandwidth_levels]
    return list(dict.fromkeys(cells))


def disturbance_sweep(loop: NoiseLoop) -> pd.DataFrame:
    """P+FF and SMC over the cells of :func:`sweep_cells` on every pair of ``loop``, one batch.

    One row per (scheme, bandwidth_Hz, level): ``std_N``, run counts, and the means
    with 95 % intervals (``_low``/``_high``) of the RMS error [m] and of the RMS and
    maximum error ratios to the noise-free run on the same pair.
    """
    blocks = []
    for label in SCHEMES.values():
        disturbance, lab = disturbance_cells(loop, sweep_cells(loop), scheme=label)
        blocks.append(RunBlock(loop.controller(label), lab, disturbance))
    _, runs = run_blocks(loop, blocks)
    runs = paired_ratios(runs, ["scheme"], runs["level"] == 0)
    return summarise(runs, ["scheme", "bandwidth_Hz", "level", "std_N"], RATIO_MEASURES)


def _verdict(everywhere, somewhere) -> np.ndarray:
    return np.where(everywhere, YES, np.where(somewhere, UNDECIDED, NO))


def bandwidth_label(bandwidth: float) -> str:
    return "white" if np.isinf(bandwidth) else f"{bandwidth:g} Hz"


def claim_cells(summary: pd.DataFrame, paper_ratio: float, barely_changed: float) -> pd.DataFrame:
    """Per disturbed cell: whether the P+FF grows by the paper's factor, whether the SMC barely changes, and both.

    "P+FF grows": its RMS ratio is at least ``paper_ratio`` (the paper's Table 3 over its
    Table 2); "SMC barely changes": its RMS ratio is at most ``1 + barely_changed``.
    Each is decided on the 95 % interval: yes if the whole interval satisfies it, no if
    none of it does, undecided otherwise; the claim holds where both are yes.
    """
    s = summary[summary.level > 0]
    pff = s[s.scheme == "P+FF"].set_index(["bandwidth_Hz", "level"])
    smc = s[s.scheme == "SMC"].set_index(["bandwidth_Hz", "level"])
    if not pff.index.equals(smc.index):
        raise ValueError("the summary must hold the same cells for both schemes")
    out = pd.DataFrame(index=pff.index)
    out["std_N"] = pff.std_N
    for name, part in (("pff", pff), ("smc", smc)):
        for col in ("rms_ratio", "rms_ratio_low", "rms_ratio_high"):
            out[f"{name}_{col}"] = part[col]
    out["pff_grows"] = _verdict(pff.rms_ratio_low >= paper_ratio, pff.rms_ratio_high >= paper_ratio)
    limit = 1.0 + barely_changed
    out["smc_flat"] = _verdict(smc.rms_ratio_high <= limit, smc.rms_ratio_low <= limit)
    grows, flat = out["pff_grows"], out["smc_flat"]
    out["claim_holds"] = np.where((grows == YES) & (flat == YES), YES,
                                  np.where((grows == NO) | (flat == NO), NO, UNDECIDED))
    return out.reset_index()


def claim_table(cells: pd.DataFrame) -> pd.DataFrame:
    """:func:`claim_cells` as the reader reads it."""
    # one more figure than the interval's width needs, so an interval that straddles a threshold shows it
    ratio = lambda name: [interval_text(r[f"{name}_rms_ratio"], r[f"{name}_rms_ratio_low"],  # noqa: E731
                                        r[f"{name}_rms_ratio_high"], sig=4) for _, r in cells.iterrows()]
    return pd.DataFrame({
        "disturbance": [bandwidth_label(b) for b in cells.bandwidth_Hz],
        "level (× ours)": cells.level.to_numpy(),
        "P+FF ratio": ratio("pff"), "SMC ratio": ratio("smc"),
        "P+FF grows by the paper's factor": cells.pff_grows.to_numpy(),
        "SMC barely changes": cells.smc_flat.to_numpy(),
        "the claim holds": cells.claim_holds.to_numpy(),
    }).astype(object)


# ---------------------------------------------------------------------------------------------
# the SMC's switching gain against the disturbance

def gain_margin_sweep(loop: NoiseLoop) -> pd.DataFrame:
    """The SMC with its gain ``K`` scaled by ``gain_scales`` vs band-limited disturbance levels; one batch.

    One row per (gain_scale, level): ``std_N``, ``K_sliding_N``, ``K_presliding_N``,
    ``std_over_K`` (over ``K`` in sliding), run counts, and the means with 95 %
    intervals of the RMS error [m] and the RMS and maximum ratios to the noise-free
    run with the same gain on the same pair.
    """
    settings = loop.settings
    bandwidth = settings.gain_margin_bandwidth
    cells = [(0.0, bandwidth)] + [(lv, bandwidth) for lv in settings.gain_margin_levels]
    blocks, gains = [], {}
    for scale in settings.gain_scales:
        params = scaled_smc_parameters(loop.params["SMC"], scale)
        gains[scale] = tuple(float(np.max(k)) for k in switching_gains(params))
        disturbance, lab = disturbance_cells(loop, cells, gain_scale=scale)
        blocks.append(RunBlock(loop.controller("SMC", params), lab, disturbance))
    _, runs = run_blocks(loop, blocks)
    runs = paired_ratios(runs, ["gain_scale"], runs["level"] == 0)
    summary = summarise(runs, ["gain_scale", "level", "std_N"], RATIO_MEASURES)
    summary.insert(3, "K_sliding_N", [gains[s][0] for s in summary.gain_scale])
    summary.insert(4, "K_presliding_N", [gains[s][1] for s in summary.gain_scale])
    summary.insert(5, "std_over_K", summary.std_N / summary.K_sliding_N)
    return summary


def onset_cells(summary: pd.DataFrame, barely_changed: float) -> pd.DataFrame:
    """Per gain scale: the largest swept ``std/K`` at which the SMC barely changes and the smallest at which it has.

    "Barely changes": the whole 95 % interval of the RMS ratio is at most
    ``1 + barely_changed``; "has changed": the whole interval is above it. NaN where
    no swept level is on that side.
    """
    limit = 1.0 + barely_changed
    rows = []
    for scale, group in summary[summary.level > 0].groupby("gain_scale", sort=True):
        held = group[group.rms_ratio_high <= limit]
        broken = group[group.rms_ratio_low > limit]
        rows.append({"gain_scale": scale, "K_sliding_N": group.K_sliding_N.iloc[0],
                     "K_presliding_N": group.K_presliding_N.iloc[0],
                     "held_std_N": held.std_N.max() if len(held) else np.nan,
                     "held_std_over_K": held.std_over_K.max() if len(held) else np.nan,
                     "changed_std_N": broken.std_N.min() if len(broken) else np.nan,
                     "changed_std_over_K": broken.std_over_K.min() if len(broken) else np.nan})
    return pd.DataFrame(rows)


def onset_table(onset: pd.DataFrame) -> pd.DataFrame:
    """:func:`onset_cells` as the reader reads it."""
    return pd.DataFrame({
        "gain scale": onset.gain_scale.to_numpy(), "$K$ in sliding (N)": onset.K_sliding_N.to_numpy(),
        "$K$ in presliding (N)": onset.K_presliding_N.to_numpy(),
        "barely changes up to σ (N)": onset.held_std_N.to_numpy(),
        "up to σ/$K$": onset.held_std_over_K.to_numpy(),
        "has changed from σ (N)": onset.changed_std_N.to_numpy(),
        "from σ/$K$": onset.changed_std_over_K.to_numpy(),
    })


# ---------------------------------------------------------------------------------------------
# the pipeline steps

def _sweep_loop(config) -> NoiseLoop:
    return noise_loop(config, config.results.tuned_controllers(), config.results.identified_gms()).sweep_loop()


@pipeline.step("noise_sweeps", produces=[SWEEP_FILE], needs=["gms_identified", "tuning"])
def produce_disturbance_sweep(config) -> None:
    """Both schemes over the disturbance levels and bandwidths (chapter 5); needs the tuned sets of chapter 3 too."""
    config.results.write_csv(SWEEP_FILE, disturbance_sweep(_sweep_loop(config)))


@pipeline.step("noise_gain_margin", produces=[GAIN_MARGIN_FILE],
               needs=["gms_identified", "tuning"])
def produce_gain_margin(config) -> None:
    """The SMC's switching gain against the disturbance (chapter 5); needs the tuned sets of chapter 3 too."""
    config.results.write_csv(GAIN_MARGIN_FILE, gain_margin_sweep(_sweep_loop(config)))


# ---------------------------------------------------------------------------------------------
# the numbers of the chapter's prose (glued, never typed)

def _ratio_list(rows: pd.DataFrame, column: str) -> str:
    """``"3.27 at 5 Hz, 1.66 at 20 Hz and 1.08 white"``: a ratio per bandwidth, slowest first."""
    rows = rows.assign(order=np.where(np.isinf(rows.bandwidth_Hz), np.inf, rows.bandwidth_Hz)).sort_values("order")
    parts = [f"{r[column]:.3g} {'white' if np.isinf(r.bandwidth_Hz) else f'at {r.bandwidth_Hz:g} Hz'}"
             for _, r in rows.iterrows()]
    return ", ".join(parts[:-1]) + " and " + parts[-1] if len(parts) > 1 else parts[0]


def sweep_facts(summary: pd.DataFrame, loop: NoiseLoop, paper_ratio: float) -> dict:
    """The numbers of the section on the level and bandwidth sweep.

    Raises if the sweep's shape no longer fits the text (the SMC does not barely change at our
    level, or never overtakes the P+FF): the prose must then be revisited, not silently wrong.
    """
    settings = loop.settings
    cells = claim_cells(summary, paper_ratio, settings.barely_changed)
    white = cells[np.isinf(cells.bandwidth_Hz)].sort_values("level").reset_index(drop=True)
    flat = white.smc_flat == YES
    if not flat.iloc[0]:
        raise ValueError("the SMC does not barely change at the lowest swept level: revisit the chapter's text")
    last = int(np.argmin(flat.to_numpy())) - 1 if not flat.all() else len(white) - 1
    facts = {"barely_changed_pct": 100 * settings.barely_changed, "paper_ratio_used": paper_ratio,
             "smc_flat_level": white.level[last], "smc_flat_sigma": white.std_N[last],
             "claim_holds_count": int((cells.claim_holds == YES).sum()), "disturbed_cells": len(cells)}
    if last + 1 < len(white):
        nxt = white.iloc[last + 1]
        facts.update(smc_next_level=nxt.level, smc_next_verdict=nxt.smc_flat, smc_next_ratio=interval_text(
            nxt.smc_rms_ratio, nxt.smc_rms_ratio_low, nxt.smc_rms_ratio_high, sig=4))
    over = white[white.smc_rms_ratio > white.pff_rms_ratio]
    if over.empty:
        raise ValueError("the SMC's ratio never exceeds the P+FF's in the white sweep: revisit the chapter's text")
    cross, top = over.iloc[0], white.iloc[-1]
    facts.update(crossover_level=cross.level, smc_cross_ratio=cross.smc_rms_ratio, pff_cross_ratio=cross.pff_rms_ratio,
                 top_level=top.level, top_sigma=top.std_N, top_sigma_over_force=top.std_N / loop.nominal_force_mean,
                 smc_top_ratio=top.smc_rms_ratio,
                 pff_top_ratio=interval_text(top.pff_rms_ratio, top.pff_rms_ratio_low, top.pff_rms_ratio_high))
    facts["pff_top_verdict"] = {YES: "at or beyond the paper's factor", NO: "short of the paper's factor",
                                UNDECIDED: "reaching the paper's factor within its interval"}[top.pff_grows]
    band_level = max(settings.bandwidth_levels)
    band = summary[(summary.level == band_level)]
    facts["band_level"] = band_level
    levels = [f"{lv:g}" for lv in sorted(settings.bandwidth_levels)]
    facts["band_levels_text"] = ", ".join(levels[:-1]) + " and " + levels[-1] if len(levels) > 1 else levels[0]
    facts["smc_band_text"] = _ratio_list(band[band.scheme == "SMC"], "rms_ratio")
    facts["pff_band_text"] = _ratio_list(band[band.scheme == "P+FF"], "rms_ratio")
    pff = loop.params["P+FF"]
    facts["p_loop_hz"] = float(np.sqrt(np.max(pff.proportional_gain) / np.max(loop.plant.mass)) / (2 * np.pi))
    facts["filter_order"] = loop.noise.disturbance_filter_order
    return facts


def gain_margin_facts(summary: pd.DataFrame, loop: NoiseLoop) -> dict:
    """The numbers of the section on the switching gain: the ratios at the ``std/K`` every gain was run at."""
    import scipy.stats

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
    exceed = lambda point: 100 * 2 * scipy.stats.norm.sf(1.0 / point)  # noqa: E731  P(|d| > K), d ~ N(0, (point K)^2)
    return {
        "gain_scales_text": ", ".join(f"{g:g}" for g in scales[:-1]) + f" and {scales[-1]:g}",
        "gm_bandwidth": loop.settings.gain_margin_bandwidth, "k_sliding": k_sliding, "k_presliding": k_presliding,
        "eta": float(np.max(smc.reaching_rate)), "f_p": float(np.max(smc.sliding_uncertainty)),
        "gm_low_point": low, "gm_low_min": float(ranges[low].min()), "gm_low_max": float(ranges[low].max()),
        "gm_high_point": high, "gm_high_min": float(ranges[high].min()), "gm_high_max": float(ranges[high].max()),
        "p_exceed_low": exceed(low), "p_exceed_high": exceed(high),
        "gm_changed_sigma": float(tuned.changed_std_N),
        "gm_changed_multiple": float(tuned.changed_std_N) / loop.disturbance_std,
    }
