"""The paper's Table 3 and Figure 8: both schemes noise-free and with the chosen white disturbance, on every pair.

:func:`table3_runs` runs the P+FF and the SMC on every Monte Carlo pair, once
without disturbance and once with the chosen white disturbance (one batch);
:func:`table3_summary` turns the runs into the table (means over the pairs
and the ratios disturbed over noise-free, paired per pair, with their 95 %
intervals); :func:`scorecard_rows` gives the scorecard its quantities;
:func:`disturbance_readings` holds our reading of the paper's "5 %" against
other readings. :func:`figure8_runs` reruns the example pair with every array
recorded, for the figure (a cheap live computation of the chapter; the same
runs as in the table). Pipeline steps: ``table3_runs_pff`` and
``table3_runs_smc`` run the schemes (in parallel, each about a minute), and
``table3`` turns their runs into the table and the scorecard's quantities.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib.book.display import interval_cell
from frictionlib import stats
from frictionlib.metrics import rms_error
from frictionlib.book.scorecard import quantity_table
from frictionlib.units import UM
from frictionlib.book.ch05_noise_robustness.common import SCHEMES, WHITE, NoiseLoop, RunBlock, disturbance_cells, noise_loop, nominal_control_force, paired_ratios, run_blocks, switching_gains

__all__ = ["MEASURES", "SUMMARY_FILE", "READINGS_FILE", "SCORECARD_FILE", "scheme_runs", "table3_runs",
           "table3_summary", "scheme_ratio", "example_ratios", "scorecard_rows", "READINGS",
           "disturbance_readings", "readings_table", "paper_table3", "table3_display", "Figure8Runs",
           "figure8_runs", "Table3Result", "SCHEME_RUNS", "produce_pff_runs",
           "produce_smc_runs", "read_runs", "produce_table3"]

#: the error measures of the table: column prefix -> what the reader reads
MEASURES = {"rms": "RMS", "max": "maximum"}
#: the products of the step ``table3``
SUMMARY_FILE, READINGS_FILE, SCORECARD_FILE = "table3.csv", "disturbance_readings.csv", "scorecard_noise.csv"


def scheme_runs(loop: NoiseLoop, scheme: str) -> pd.DataFrame:
    """One scheme on every pair, noise-free (level 0) and with the chosen white disturbance (level 1): one batch.

    One row per run: ``scheme, pair, reference_seed, disturbance_seed, level, std_N``,
    the errors ``rms_error_m, max_error_m`` [m], ``diverged``, and the ratios
    ``rms_ratio, max_ratio`` to the noise-free run on the same pair.
    """
    disturbance, lab = disturbance_cells(loop, [(0.0, WHITE), (1.0, WHITE)], scheme=scheme)
    _, runs = run_blocks(loop, [RunBlock(loop.controller(scheme), lab.drop(columns="bandwidth_Hz"), disturbance)])
    return paired_ratios(runs, ["scheme"], runs["level"] == 0)


def table3_runs(loop: NoiseLoop) -> pd.DataFrame:
    """:func:`scheme_runs` of both schemes (the pipeline runs them as two steps, in parallel)."""
    return pd.concat([scheme_runs(loop, label) for label in SCHEMES.values()], ignore_index=True)


def _scheme_runs(runs: pd.DataFrame, label: str, level: float) -> pd.DataFrame:
    part = runs[(runs.scheme == label) & (runs.level == level)].sort_values("pair")
    if part.empty:
        raise ValueError(f"the runs hold no {label} run at level {level}")
    return part


def table3_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """The table from :func:`table3_runs`: per scheme and measure, means over the pairs and the paired ratio.

    Columns (SI): ``scheme, measure, n_pairs, n_diverged``, ``noise_free_m`` and
    ``disturbed_m`` with ``_low_m``/``_high_m`` (95 % interval of the mean over the
    references), ``ratio`` with ``ratio_low``/``ratio_high`` (the mean of the per-pair
    ratios disturbed over noise-free and its 95 % interval).
    """
    rows = []
    for label in SCHEMES.values():
        clean, noisy = _scheme_runs(runs, label, 0.0), _scheme_runs(runs, label, 1.0)
        for measure in MEASURES:
            c = stats.interval(clean[f"{measure}_error_m"].to_numpy())
            d = stats.interval(noisy[f"{measure}_error_m"].to_numpy())
            r = stats.interval(noisy[f"{measure}_ratio"].to_numpy())
            rows.append({"scheme": label, "measure": measure, "n_pairs": len(noisy),
                         "n_diverged": int(clean.diverged.sum() + noisy.diverged.sum()),
                         "noise_free_m": c[0], "noise_free_low_m": c[1], "noise_free_high_m": c[2],
                         "disturbed_m": d[0], "disturbed_low_m": d[1], "disturbed_high_m": d[2],
                         "ratio": r[0], "ratio_low": r[1], "ratio_high": r[2]})
    return pd.DataFrame(rows).astype({"scheme": object, "measure": object})


def scheme_ratio(runs: pd.DataFrame, measure: str = "rms") -> np.ndarray:
    """Per pair, the P+FF's ratio disturbed over noise-free divided by the SMC's (P,)."""
    pff = _scheme_runs(runs, "P+FF", 1.0).set_index("pair")[f"{measure}_ratio"]
    smc = _scheme_runs(runs, "SMC", 1.0).set_index("pair")[f"{measure}_ratio"]
    if not pff.index.equals(smc.index):
        raise ValueError("the P+FF and SMC runs must be on the same pairs")
    return (pff / smc).to_numpy()


def example_ratios(runs: pd.DataFrame, pair: int) -> dict:
    """The RMS ratio disturbed over noise-free of each scheme on one pair (the run the paper's Figure 8 redone shows)."""
    out = {}
    for label in SCHEMES.values():
        noisy = _scheme_runs(runs, label, 1.0)
        row = noisy[noisy.pair == pair]
        if row.empty:
            raise ValueError(f"pair must be one of the pairs of the runs, got {pair}")
        out[label] = float(row.rms_ratio.iloc[0])
    return out


def scorecard_rows(loop: NoiseLoop, runs: pd.DataFrame) -> list[tuple]:
    """The scorecard's quantities of the paper's Table 3 and Figure 8 (dimensionless or SI).

    ``table3.<scheme>.ratio_rms`` (and ``ratio_max``): the paired ratio disturbed over
    noise-free with its interval; ``table3.<scheme>.rms`` (and ``max``) [m]: the disturbed
    error's mean over the pairs with its interval; ``table3.ratio.P+FF/SMC``: the P+FF's ratio over the
    SMC's, paired; ``fig8.drawn``: 1 if in the figure's run (the example pair) the
    P+FF's RMS error grows by more than the SMC's; ``noise.disturbance_std`` [N] and
    ``noise.std_over_K``: the chosen level, also over the SMC's switching gain in sliding.
    """
    rows = []
    for label in SCHEMES.values():
        noisy = _scheme_runs(runs, label, 1.0)
        for measure in MEASURES:
            rows.append((f"table3.{label}.ratio_{measure}", *stats.interval(noisy[f"{measure}_ratio"].to_numpy())))
            rows.append((f"table3.{label}.{measure}", *stats.interval(noisy[f"{measure}_error_m"].to_numpy())))
    rows.append(("table3.ratio.P+FF/SMC", *stats.interval(scheme_ratio(runs))))
    example = example_ratios(runs, loop.settings.example_pair)
    rows.append(("fig8.drawn", float(example["P+FF"] > example["SMC"])))
    k_sliding, _ = switching_gains(loop.params["SMC"])
    rows.append(("noise.disturbance_std", loop.disturbance_std))
    rows.append(("noise.std_over_K", loop.disturbance_std / float(np.max(k_sliding))))
    return rows


# ---------------------------------------------------------------------------------------------
# the reading of "5 % of the average reference signal"

#: the readings: key -> what the reader reads
READINGS = {
    "mean_abs_u_ff": "mean $|u_\\mathrm{ff}|$ (ours)",
    "rms_u_ff": "RMS of $u_\\mathrm{ff}$",
    "max_abs_u_ff": "maximum of $|u_\\mathrm{ff}|$",
    "mean_abs_inertia": "mean $|m\\ddot x_d|$ (inertia only)",
    "smc_friction_estimate": "the SMC's friction estimate $F_s$",
    "position_through_p_gain": "$K_p$ times mean $|x_d|$ (the position through the P gain)",
}


def disturbance_readings(loop: NoiseLoop) -> pd.DataFrame:
    """Readings of "5 % of the average reference signal" as a force std [N], and their multiple of ours.

    Each takes ``disturbance_fraction`` of a different "signal": ours (mean
    ``|u_ff|`` over every sample of every reference), the RMS and the peak of
    ``u_ff`` and the mean inertial force (each per reference, averaged over the
    references), the SMC's friction estimate ``F_s``, and the position
    reference turned into a force through the P+FF's gain. Columns
    ``reading`` (a key of :data:`READINGS`), ``signal_N``, ``std_N``, ``multiple``.
    """
    force = nominal_control_force(loop)
    pff, smc = loop.params["P+FF"], loop.params["SMC"]
    inertia = float(np.max(pff.mass)) * loop.references.acceleration
    signals = {
        "mean_abs_u_ff": np.mean(np.abs(force)),
        "rms_u_ff": np.mean(np.sqrt(np.mean(force ** 2, axis=1))),
        "max_abs_u_ff": np.mean(np.max(np.abs(force), axis=1)),
        "mean_abs_inertia": np.mean(np.abs(inertia)),
        "smc_friction_estimate": float(np.max(smc.static_friction)),
        "position_through_p_gain": float(np.max(pff.proportional_gain)) * np.mean(np.abs(loop.references.position)),
    }
    fraction = loop.noise.disturbance_fraction
    out = pd.DataFrame({"reading": list(signals), "signal_N": [float(v) for v in signals.values()]})
    out["std_N"] = fraction * out.signal_N
    out["multiple"] = out.std_N / loop.disturbance_std
    return out.astype({"reading": object})


def readings_table(readings: pd.DataFrame) -> pd.DataFrame:
    """:func:`disturbance_readings` as the reader reads it."""
    return pd.DataFrame({"reading of the 'average reference signal'": [READINGS[k] for k in readings.reading],
                         "signal (N)": readings.signal_N.to_numpy(),
                         "disturbance std (N)": readings.std_N.to_numpy(),
                         "multiple of our level": readings.multiple.to_numpy()}).astype(
        {"reading of the 'average reference signal'": object})


# ---------------------------------------------------------------------------------------------
# the table as the reader reads it

def paper_table3(paper) -> pd.DataFrame:
    """The paper's noise-free (its Table 2) and disturbed (its Table 3) errors per scheme and measure [m]."""
    rows = []
    for label in SCHEMES.values():
        for measure in MEASURES:
            key = f"{measure}_error_mm"
            clean, noisy = paper["table2"][label][key] * 1e-3, paper["table3"][label][key] * 1e-3
            rows.append({"scheme": label, "measure": measure, "noise_free_m": clean, "disturbed_m": noisy,
                         "ratio": noisy / clean})
    return pd.DataFrame(rows)


def table3_display(summary: pd.DataFrame, paper) -> pd.DataFrame:
    """Ours beside the paper's, one column each per scheme: means over the pairs in µm, the ratio with its interval."""
    theirs = paper_table3(paper).set_index(["scheme", "measure"])
    ours = summary.set_index(["scheme", "measure"])
    rows = []
    for measure, name in MEASURES.items():
        for quantity, what in (("noise_free_m", "noise-free (µm)"), ("disturbed_m", "disturbed (µm)"),
                               ("ratio", "ratio")):
            row = {"tracking error": f"{name}, {what}"}
            for label in SCHEMES.values():
                mine, p = ours.loc[(label, measure)], theirs.loc[(label, measure)]
                if quantity == "ratio":
                    row[f"{label}: ours"] = interval_cell(mine.ratio, mine.ratio_low, mine.ratio_high)
                    row[f"{label}: the paper's"] = f"{p.ratio:.3g}"
                else:
                    row[f"{label}: ours"] = f"{mine[quantity] * UM:.4g}"
                    row[f"{label}: the paper's"] = f"{p[quantity] * UM:.4g}"
            rows.append(row)
    return pd.DataFrame(rows).astype(object)


# ---------------------------------------------------------------------------------------------
# the paper's Figure 8 redone: the traces of the example pair

@dataclass(frozen=True, eq=False)
class Figure8Runs:
    """Tracking errors of the example pair, noise-free and disturbed, per scheme [m] on ``t`` [s]."""

    t: np.ndarray
    error_noise_free: dict
    error_disturbed: dict
    transient: float
    reference_seed: int
    disturbance_seed: int
    disturbance_std: float

    def rms(self) -> pd.DataFrame:
        """RMS error after the transient per scheme, noise-free and disturbed [m], and their ratio."""
        T = float(self.t[1] - self.t[0])
        rows = []
        for label in self.error_noise_free:
            clean = float(rms_error(self.error_noise_free[label], T, self.transient))
            noisy = float(rms_error(self.error_disturbed[label], T, self.transient))
            rows.append({"scheme": label, "noise_free_m": clean, "disturbed_m": noisy, "ratio": noisy / clean})
        return pd.DataFrame(rows)


def figure8_runs(loop: NoiseLoop) -> Figure8Runs:
    """The example pair's runs of :func:`table3_runs` again, with their error traces (4 runs, one batch)."""
    example = loop.example_loop()
    blocks = []
    for label in SCHEMES.values():
        disturbance, lab = disturbance_cells(example, [(0.0, WHITE), (1.0, WHITE)], scheme=label)
        blocks.append(RunBlock(example.controller(label), lab, disturbance))
    result, runs = run_blocks(example, blocks)
    clean, noisy = {}, {}
    for label in SCHEMES.values():
        clean[label] = result.error[runs.index[(runs.scheme == label) & (runs.level == 0)][0]].copy()
        noisy[label] = result.error[runs.index[(runs.scheme == label) & (runs.level == 1)][0]].copy()
    return Figure8Runs(t=result.t.copy(), error_noise_free=clean, error_disturbed=noisy, transient=loop.transient,
                       reference_seed=example.reference_seeds[0], disturbance_seed=example.disturbance_seeds[0],
                       disturbance_std=loop.disturbance_std)


# ---------------------------------------------------------------------------------------------
# reading the products back

@dataclass(frozen=True, eq=False)
class Table3Result:
    """The products of the step ``table3`` as the chapter reads them."""

    runs: pd.DataFrame
    summary: pd.DataFrame
    readings: pd.DataFrame

    @classmethod
    def read(cls, store) -> "Table3Result":
        return cls(read_runs(store), store.read_csv(SUMMARY_FILE), store.read_csv(READINGS_FILE))

    def row(self, scheme: str, measure: str = "rms") -> pd.Series:
        part = self.summary[(self.summary.scheme == scheme) & (self.summary.measure == measure)]
        if part.empty:
            raise KeyError(f"table3.csv has no row ({scheme!r}, {measure!r})")
        return part.iloc[0]


# ---------------------------------------------------------------------------------------------
# the pipeline step

#: the per-scheme runs: scheme -> (pipeline step, product); two steps, so the pipeline runs them in parallel
SCHEME_RUNS = {"P+FF": ("table3_runs_pff", "table3_runs_pff.csv"), "SMC": ("table3_runs_smc", "table3_runs_smc.csv")}


def _loop(config) -> NoiseLoop:
    return noise_loop(config, config.results.tuned_controllers(), config.results.identified_gms())


def _write_scheme_runs(config, scheme: str) -> None:
    config.results.write_csv(SCHEME_RUNS[scheme][1], scheme_runs(_loop(config), scheme))


@pipeline.step("table3_runs_pff", produces=["table3_runs_pff.csv"],
               needs=["gms_identified", "tuning"])
def produce_pff_runs(config) -> None:
    """The P+FF runs of the paper's Table 3 on every Monte Carlo pair (chapter 5; needs chapter 3's tuned sets too)."""
    _write_scheme_runs(config, "P+FF")


@pipeline.step("table3_runs_smc", produces=["table3_runs_smc.csv"],
               needs=["gms_identified", "tuning"])
def produce_smc_runs(config) -> None:
    """The SMC runs of the paper's Table 3 on every Monte Carlo pair (chapter 5; needs chapter 3's tuned sets too)."""
    _write_scheme_runs(config, "SMC")


def read_runs(store) -> pd.DataFrame:
    """The runs of both schemes from the store."""
    return pd.concat([store.read_csv(product) for _, product in SCHEME_RUNS.values()], ignore_index=True)


@pipeline.step("table3", produces=[SUMMARY_FILE, READINGS_FILE,
                                   SCORECARD_FILE],
               needs=[step for step, _ in SCHEME_RUNS.values()])
def produce_table3(config) -> None:
    """The paper's Table 3 from the runs of both schemes, our reading of "5 %", the scorecard's quantities."""
    loop = _loop(config)
    runs = read_runs(config.results)
    config.results.write_csv(SUMMARY_FILE, table3_summary(runs))
    config.results.write_csv(READINGS_FILE, disturbance_readings(loop))
    config.results.write_csv(SCORECARD_FILE, quantity_table(scorecard_rows(loop, runs)))
