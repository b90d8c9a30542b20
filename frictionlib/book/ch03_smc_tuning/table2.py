"""The paper's Table 2 over many references, the step-size check, and the run behind the paper's Figure 7.

Every tuned scheme runs on every seed of ``table2.seeds`` (``data/tracking.json``;
the first of them are the design seeds) in one batched simulation per scheme
(:func:`run_schemes`); the per-run errors are the product ``table2_runs.csv``.
:func:`summary` is Table 2: per scheme the mean RMS and maximum error over the
seeds with their 95 % Student-t intervals (:mod:`frictionlib.stats`), and the
ratios to the SMC as paired per-seed ratios (the two schemes of a pair share
their reference), beside the paper's numbers.

The step-size check reruns the schemes with the plant step halved (and, for
the schemes named, halved again) on the same seeds; :func:`step_size_check`
gives the change of each Table 2 mean and the largest change of a single
seed, and :func:`step_precision` the precision the plant step supports for a
Table 2 entry (the largest change of its mean over the halvings).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import stats
from frictionlib.controllers import SlidingModeParams
from frictionlib.metrics import control_effort, total_variation_rate
from frictionlib.params import ParameterSet
from frictionlib.validation import positive, positive_int, seeds as check_seeds
from frictionlib.book.loop import SETTINGS, TrackingLoop
from frictionlib.book.schemes import PAPER_KEYS, label, parameters, table2_keys

__all__ = ["RUN_COLUMNS", "StepCheck", "Table2Settings", "band_statistics", "run_schemes", "base_substeps", "step_bias",
           "summary", "step_size_check", "StepPrecision", "step_precision", "control_table", "half_widths",
           "relative_half_widths", "scorecard_rows"]

#: the columns of ``table2_runs.csv``
RUN_COLUMNS = ("scheme", "seed", "substeps", "rms", "max", "control_rms", "control_tv", "diverged")


@dataclass(frozen=True)
class StepCheck:
    """One rerun of the step-size check: ``schemes`` with ``substeps`` plant steps per period on the first ``seeds``."""

    substeps: int
    schemes: tuple
    seeds: int

    def __post_init__(self):
        object.__setattr__(self, "substeps", positive_int("substeps", self.substeps))
        schemes = tuple(self.schemes) if isinstance(self.schemes, (list, tuple)) else ()
        unknown = [k for k in schemes if k not in table2_keys()]
        if unknown or not schemes:
            raise ValueError(f"schemes must name schemes of {table2_keys()}, got {self.schemes!r}")
        object.__setattr__(self, "schemes", schemes)
        object.__setattr__(self, "seeds", positive_int("seeds", self.seeds))


@dataclass(frozen=True)
class Table2Settings(ParameterSet):
    """The Monte Carlo of Table 2 (``data/tracking.json``, entry ``table2``).

    seeds : the reference seeds of Table 2 (distinct; the design seeds first)
    step_checks : the reruns of the step-size check (:class:`StepCheck`, or dicts of one)
    figure_seed : the seed of the paper's Figure 7 run (one of ``seeds``)
    offsets : initial offsets ``x(0) - x_d(0)`` [m] of the local-stability check
    offset_seeds : how many of the first seeds the offset check runs
    offset_window : the error envelope of the offset check is the largest ``|e|`` over the last ``offset_window`` s
    """

    seeds: tuple
    step_checks: tuple
    figure_seed: int
    offsets: tuple
    offset_seeds: int
    offset_window: float

    def __post_init__(self):
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        set_("seeds", check_seeds("seeds", self.seeds))
        if len(self.seeds) < 2:
            raise ValueError("seeds must hold at least 2 seeds (an interval needs two)")
        checks = []
        for i, c in enumerate(self.step_checks):
            try:
                check = c if isinstance(c, StepCheck) else StepCheck(**c)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"step_checks[{i}]: {exc}") from None
            if not 2 <= check.seeds <= len(self.seeds):
                raise ValueError(f"step_checks[{i}]: seeds must be in [2, {len(self.seeds)}], got {check.seeds}")
            checks.append(check)
        set_("step_checks", tuple(checks))
        if self.figure_seed not in self.seeds:
            raise ValueError(f"figure_seed must be one of seeds, got {self.figure_seed}")
        offsets = tuple(positive(f"offsets[{i}]", v) for i, v in enumerate(self.offsets))
        if not offsets or list(offsets) != sorted(set(offsets)):
            raise ValueError(f"offsets must be a non-empty increasing list, got {list(self.offsets)}")
        set_("offsets", offsets)
        n = positive_int("offset_seeds", self.offset_seeds)
        if n > len(self.seeds):
            raise ValueError(f"offset_seeds ({n}) exceeds the {len(self.seeds)} seeds")
        positive("offset_window", self.offset_window)

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["step_checks"] = [{"substeps": c.substeps, "schemes": list(c.schemes), "seeds": c.seeds}
                            for c in self.step_checks]
        return d

    @classmethod
    def from_config(cls, config) -> "Table2Settings":
        settings = config.section(SETTINGS, cls, key="table2")
        design = tuple(config.reference.seeds)
        if settings.seeds[:len(design)] != design:
            raise ValueError(f"tracking.json: table2.seeds must start with the design seeds of "
                             f"reference_random.json {list(design)}")
        return settings


# ---------------------------------------------------------------------------------------------
# the runs

def band_statistics(params: SlidingModeParams, friction, velocity, transient_samples: int = 0) -> pd.DataFrame:
    """How often the plant's friction leaves the SMC's assumed band ``|f - f_hat(v)| <= Delta_f(v)``.

    ``friction``, ``velocity``: (B, n) plant friction and the velocity the
    controller used, at the control instants; the first ``transient_samples``
    are left out. The estimate and band are the controller's own
    (:meth:`SlidingModeParams.estimate_and_band`). One row per regime
    (presliding ``|v| < v1``, sliding): share of samples in the regime, share
    of them outside the band, and the largest excess ``|f - f_hat| - Delta_f`` [N].
    """
    f = np.asarray(friction, dtype=float)[:, transient_samples:]
    v = np.asarray(velocity, dtype=float)[:, transient_samples:]
    if f.shape != v.shape or f.size == 0:
        raise ValueError(f"friction {f.shape} and velocity {v.shape} must be equal non-empty (B, n) arrays")
    estimate, gain = params.estimate_and_band(v)
    band = gain - params.mass * params.reaching_rate
    excess = np.abs(f - estimate) - band
    sliding = np.abs(v) >= params.presliding_velocity
    rows = []
    for regime, mask in (("presliding", ~sliding), ("sliding", sliding)):
        n = int(mask.sum())
        rows.append({"regime": regime, "share of time": n / mask.size,
                     "outside the band": (excess[mask] > 0).sum() / n if n else np.nan,
                     "largest excess": excess[mask].max() if n else np.nan})
    return pd.DataFrame(rows)


def run_schemes(loop: TrackingLoop, tuned, seeds, schemes=None) -> tuple[pd.DataFrame, pd.DataFrame | None]:
    """Each scheme on every seed (one batched simulation per scheme): the per-run table and the SMC's band check.

    ``tuned`` maps scheme keys to parameter sets. Returns the rows of
    ``table2_runs.csv`` (:data:`RUN_COLUMNS`, SI units) and
    :func:`band_statistics` of the SMC runs (None without an SMC).
    """
    schemes = table2_keys() if schemes is None else tuple(schemes)
    seeds = check_seeds("seeds", seeds)
    reference = loop.reference(seeds)
    frames, band = [], None
    for key in schemes:
        params = parameters(key, tuned)
        smc = isinstance(params, SlidingModeParams)
        record = ("control", "friction", "feedback_velocity") if smc else ("control",)
        result, diverged = loop.run(loop.controller(params), reference, record=record)
        rms, mx = loop.errors(result, diverged)
        if smc:
            band = band_statistics(params, result.friction, result.feedback_velocity,
                                   int(np.ceil(loop.transient / loop.period - 1e-9)))
        frames.append(pd.DataFrame({
            "scheme": key, "seed": seeds, "substeps": loop.substeps, "rms": rms, "max": mx,
            "control_rms": control_effort(result.control, loop.period, loop.transient),
            "control_tv": total_variation_rate(result.control, loop.period, loop.transient),
            "diverged": diverged}))
    return pd.concat(frames, ignore_index=True), band


def _runs(runs: pd.DataFrame, scheme: str, substeps: int) -> pd.DataFrame:
    sel = runs[(runs["scheme"] == scheme) & (runs["substeps"] == substeps)].sort_values("seed")
    if sel.empty:
        raise ValueError(f"the runs hold no {scheme!r} at {substeps} substeps")
    return sel


def base_substeps(runs: pd.DataFrame) -> int:
    """The plant-step count of Table 2 itself (the coarsest in the runs)."""
    return int(runs["substeps"].min())


# ---------------------------------------------------------------------------------------------
# Table 2

def step_bias(runs: pd.DataFrame, scheme: str, measure: str) -> float:
    """The plant-step bias carried into a Table 2 interval: ``|mean at the finest step - mean at the base step|``.

    Both means are over the seeds the finest step was run on (the step-size
    check's seeds), so the difference is the step's effect, not a different
    set of references. 0 for a scheme the check did not rerun (its bias is not
    measured: the chapter says which schemes the check covers). Returns metres.

    Raises
    ------
    ValueError
        ``measure`` not ``'rms'`` or ``'max'``, or no run of ``scheme`` at the base step
    """
    if measure not in ("rms", "max"):
        raise ValueError(f"measure must be 'rms' or 'max', got {measure!r}")
    levels = sorted(s for s in runs["substeps"].unique()
                    if not runs[(runs["scheme"] == scheme) & (runs["substeps"] == s)].empty)
    base = _runs(runs, scheme, base_substeps(runs))
    if len(levels) < 2:
        return 0.0
    fine = _runs(runs, scheme, levels[-1])
    common = np.intersect1d(base["seed"], fine["seed"])
    return float(abs(fine[fine["seed"].isin(common)][measure].mean() - base[base["seed"].isin(common)][measure].mean()))


def summary(runs: pd.DataFrame, paper: dict, schemes=None) -> pd.DataFrame:
    """Table 2 from the runs at the base plant step (SI units), one row per scheme, the paper's values beside.

    Columns: ``scheme, seeds, rms, rms_low, rms_high, max, max_low, max_high,
    ratio_rms, ratio_rms_low, ratio_rms_high, ratio_max, ratio_max_low,
    ratio_max_high, diverged, paper_rms, paper_max, paper_ratio_rms,
    paper_ratio_max, rms_step_bias, max_step_bias``: means with their 95 %
    intervals; the ratios are the per-seed ratios to the SMC run on the same
    reference. The paper's columns (in m) are empty for the schemes it does not have.

    The intervals carry the plant-step bias (:func:`step_bias`, the columns
    ``*_step_bias`` in m): a mean's interval is widened on both sides by its
    scheme's bias, a ratio's by its relative bias plus the SMC's (first order
    in the two), so an entry not converged in the plant step (P+FF's) states
    its step error in its interval instead of beside it.
    """
    schemes = table2_keys() if schemes is None else tuple(schemes)
    substeps = base_substeps(runs)
    smc = _runs(runs, "SMC", substeps)
    p_smc = paper["SMC"]
    rows = []
    for key in schemes:
        r = _runs(runs, key, substeps)
        if list(r["seed"]) != list(smc["seed"]):
            raise ValueError(f"{key!r} and 'SMC' were not run on the same seeds")
        row = {"scheme": key, "seeds": len(r)}
        for measure in ("rms", "max"):
            bias = step_bias(runs, key, measure)
            mean, low, high = stats.interval(r[measure].to_numpy())
            row[measure], row[f"{measure}_low"], row[f"{measure}_high"] = mean, low - bias, high + bias
            row[f"{measure}_step_bias"] = bias
            ratio, low, high = stats.paired_ratio(r[measure].to_numpy(), smc[measure].to_numpy())
            if key != "SMC":
                widen = ratio * (bias / mean + step_bias(runs, "SMC", measure) / smc[measure].mean())
                low, high = low - widen, high + widen
            row[f"ratio_{measure}"], row[f"ratio_{measure}_low"], row[f"ratio_{measure}_high"] = ratio, low, high
        row["diverged"] = int(r["diverged"].sum())
        p = paper.get(label(key)) if key in PAPER_KEYS else None
        row.update({"paper_rms": p["rms_error_mm"] * 1e-3 if p else np.nan,
                    "paper_max": p["max_error_mm"] * 1e-3 if p else np.nan,
                    "paper_ratio_rms": p["rms_error_mm"] / p_smc["rms_error_mm"] if p else np.nan,
                    "paper_ratio_max": p["max_error_mm"] / p_smc["max_error_mm"] if p else np.nan})
        rows.append(row)
    return pd.DataFrame(rows)


def step_size_check(runs: pd.DataFrame) -> pd.DataFrame:
    """Each halving of the plant step held against the step before it, per scheme and measure.

    One row per (scheme, measure, coarse, fine) present in the runs: the
    relative change of the Table 2 mean, ``mean_fine/mean_coarse - 1``; the
    mean per-seed relative change with its 95 % interval; and the largest
    per-seed ``|change|``.
    """
    levels = sorted(runs["substeps"].unique())
    rows = []
    for key in [k for k in table2_keys() if k in set(runs["scheme"])]:
        have = [s for s in levels if not runs[(runs["scheme"] == key) & (runs["substeps"] == s)].empty]
        for coarse, fine in zip(have[:-1], have[1:]):
            a, b = _runs(runs, key, coarse), _runs(runs, key, fine)
            common = np.intersect1d(a["seed"], b["seed"])
            a, b = a[a["seed"].isin(common)], b[b["seed"].isin(common)]
            for measure in ("rms", "max"):
                x, y = a[measure].to_numpy(), b[measure].to_numpy()
                change = y / x - 1.0
                mean, low, high = stats.interval(change)
                rows.append({"scheme": key, "measure": measure, "coarse": int(coarse), "fine": int(fine),
                             "seeds": int(common.size), "mean_change": y.mean() / x.mean() - 1.0,
                             "seed_change": mean, "seed_change_low": low, "seed_change_high": high,
                             "largest_seed_change": float(np.max(np.abs(change)))})
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class StepPrecision:
    """A Table 2 mean and the precision the plant step supports for it.

    value : the mean at the base step [m]; step_uncertainty : the largest
    change of the mean over the halvings [m]; half_width : its 95 % interval
    over the seeds [m]; place : the decimal place [m] of the leading digit of
    the step uncertainty; rounded : the value rounded to that place [m].
    """

    scheme: str
    measure: str
    value: float
    step_uncertainty: float
    half_width: float
    place: float
    rounded: float

    @property
    def significant_figures(self) -> int:
        return max(1, int(np.floor(np.log10(abs(self.rounded)))) - int(round(np.log10(self.place))) + 1)


def step_precision(runs: pd.DataFrame, scheme: str, measure: str) -> StepPrecision:
    """The precision the plant step supports for the Table 2 mean of ``scheme``'s ``measure`` (see the class)."""
    if measure not in ("rms", "max"):
        raise ValueError(f"measure must be 'rms' or 'max', got {measure!r}")
    levels = sorted(s for s in runs["substeps"].unique()
                    if not runs[(runs["scheme"] == scheme) & (runs["substeps"] == s)].empty)
    if len(levels) < 2:
        raise ValueError(f"{scheme!r} was run at one plant step only: no step-size check")
    base = _runs(runs, scheme, levels[0])
    value, low, high = stats.interval(base[measure].to_numpy())
    uncertainty = 0.0
    for fine in levels[1:]:
        f = _runs(runs, scheme, fine)
        common = np.intersect1d(base["seed"], f["seed"])
        mean_base = base[base["seed"].isin(common)][measure].mean()
        uncertainty = max(uncertainty, abs(f[f["seed"].isin(common)][measure].mean() - mean_base))
    place = 10.0 ** np.floor(np.log10(uncertainty)) if uncertainty > 0 else 10.0 ** (np.floor(np.log10(value)) - 3)
    return StepPrecision(scheme=scheme, measure=measure, value=value, step_uncertainty=uncertainty,
                         half_width=0.5 * (high - low), place=float(place),
                         rounded=float(np.round(value / place) * place))


def control_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Control effort and chattering per scheme (means over the seeds at the base step): RMS force [N] and total
    variation rate [N/s]."""
    substeps = base_substeps(runs)
    rows = []
    for key in [k for k in table2_keys() if k in set(runs["scheme"])]:
        r = _runs(runs, key, substeps)
        rows.append({"scheme": key, "control_rms": r["control_rms"].mean(), "control_tv": r["control_tv"].mean()})
    return pd.DataFrame(rows)


def half_widths(table: pd.DataFrame) -> dict:
    """``{(scheme, measure): half-width / mean}`` of the RMS and maximum intervals of :func:`summary` over the
    references alone (the plant-step bias the intervals carry taken out, so a step change can be held against
    the statistical precision)."""
    return {(r["scheme"], m): (0.5 * (r[f"{m}_high"] - r[f"{m}_low"]) - r.get(f"{m}_step_bias", 0.0)) / r[m]
            for _, r in table.iterrows() for m in ("rms", "max")}


def relative_half_widths(table: pd.DataFrame) -> np.ndarray:
    """The half-width of every interval of :func:`summary` over its mean (the SMC's ratio to itself left out)."""
    out = []
    for _, r in table.iterrows():
        names = ("rms", "max") if r["scheme"] == "SMC" else ("rms", "max", "ratio_rms", "ratio_max")
        out += [0.5 * (r[f"{n}_high"] - r[f"{n}_low"]) / r[n] for n in names]
    return np.asarray(out)


def scorecard_rows(table: pd.DataFrame) -> list[tuple]:
    """The scorecard quantities of Table 2 (m; ratios dimensionless), from :func:`summary`."""
    by = table.set_index("scheme")
    rows = []
    for key in PAPER_KEYS:
        for measure in ("rms", "max"):
            r = by.loc[key]
            rows.append((f"table2.{label(key)}.{measure}", r[measure], r[f"{measure}_low"], r[f"{measure}_high"]))
    for key in ("P", "P_feedforward"):
        r = by.loc[key]
        rows.append((f"table2.ratio.{label(key)}/SMC.rms", r["ratio_rms"], r["ratio_rms_low"], r["ratio_rms_high"]))
    return rows
