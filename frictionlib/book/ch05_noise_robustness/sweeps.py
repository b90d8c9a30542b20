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
from frictionlib.book.display import interval_cell
from frictionlib.book.ch05_noise_robustness.common import SCHEMES, WHITE, NoiseLoop, RunBlock, disturbance_cells, noise_loop, paired_ratios, run_blocks, scaled_smc_parameters, summarise, switching_gains

__all__ = ["SWEEP_FILE", "GAIN_MARGIN_FILE", "RATIO_MEASURES", "YES", "NO", "UNDECIDED", "sweep_cells",
           "disturbance_sweep", "bandwidth_label", "claim_cells", "claim_table", "gain_margin_sweep",
           "onset_cells", "onset_table", "produce_disturbance_sweep", "produce_gain_margin"]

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
    ratio = lambda name: [interval_cell(r[f"{name}_rms_ratio"], r[f"{name}_rms_ratio_low"],  # noqa: E731
                                        r[f"{name}_rms_ratio_high"]) for _, r in cells.iterrows()]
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
