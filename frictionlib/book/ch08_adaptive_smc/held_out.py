"""Chapter 8's held-out comparison, its statistics and the pipeline step ``adaptive_smc``.

Every controller of a condition (:meth:`AdaptiveSMCSettings.controllers`) runs
on every held-out run of that condition in ONE batched
:func:`~frictionlib.simulate.simulate` call. ``clean``: the true state fed back,
no disturbance. ``disturbed``: an input disturbance whose standard deviation
is ``disturbance_fraction`` of the mean absolute force the reference demands
of the inverse model (:func:`nominal_control_force`, the noise chapter's
reading of the paper's "5 % of the average reference signal"), the position
measurement noise and quantisation of ``config.noise``, and the velocity from
:class:`~frictionlib.estimators.KalmanVelocity`; run ``b`` uses
``disturbance_seeds[b]`` and ``measurement_seeds[b]`` whatever the controller,
so runs pair across controllers. Measures are counted from
``evaluation_start`` to the end.

Statistics (:func:`family_table`, :func:`ratio_table`): means over runs with
their 95 % Student-t intervals (:func:`frictionlib.stats.interval`); a
controller against another is the geometric mean of the per-run ratios (same
reference, disturbance and noise) with the t-interval of the mean log ratio,
per family and over every run of a condition ("all", where the random
families, with more runs, weigh more). A deterministic family runs once when
clean: its ratio has no interval (and needs none: rerunning gives the same
number).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib import stats
from frictionlib.controllers import PFeedforward, SlidingMode
from frictionlib.controllers.adaptive import AdaptiveSlidingMode
from frictionlib.disturbances import Measurement, disturbance_std_from_nominal_force, gaussian_input_disturbance
from frictionlib.estimators import KalmanVelocity
from frictionlib.friction.gms import GMS
from frictionlib.metrics import summary
from frictionlib.references import Reference
from frictionlib.book.scorecard import quantity_table
from frictionlib.simulate import simulate
from frictionlib.book.ch08_adaptive_smc.settings import ADAPTATION_PAIRS, CONDITIONS, CONTROLLERS, AdaptiveSMCSettings, load_settings
from frictionlib.book.ch08_adaptive_smc.setup import ControllerSetup, controller_inputs, controller_setup, family_references, whole_record_v1

__all__ = ["RUNS", "FAMILIES", "RATIOS", "BASELINE", "nominal_control_force", "held_out_runs",
           "geometric_ratio", "family_table", "ratio_table", "scorecard_rows", "produce_adaptive_smc",
           "HeldOutResults", "load_results"]

#: the per-run table and the statistics the chapter shows
RUNS, FAMILIES, RATIOS = "adaptive_smc.csv", "adaptive_smc_families.csv", "adaptive_smc_ratios.csv"
#: the baseline of the level ratios
BASELINE = "fixed SMC"


def nominal_control_force(setup: ControllerSetup, ref: Reference) -> np.ndarray:
    """The force each reference demands of the inverse model, ``m*xddot_d + f_GMS(x_d)`` (B, n) [N]: the P+FF's
    feedforward, whose mean absolute value sets the disturbance level."""
    feedforward = PFeedforward(setup.inputs.feedforward, GMS(setup.inputs.gms))
    feedforward.reset(ref.batch, ref)
    return feedforward.feedforward.copy()


def _controllers(setup: ControllerSetup, names: tuple, whole: np.ndarray) -> dict:
    build = {
        "fixed SMC": lambda: SlidingMode(setup.fixed),
        "adaptive SMC": lambda: AdaptiveSlidingMode(setup.adaptive),
        "fixed SMC, consistent": lambda: SlidingMode(setup.consistent),
        "adaptive SMC, consistent": lambda: AdaptiveSlidingMode(setup.consistent_adaptive),
        "fixed SMC, calibrated": lambda: SlidingMode(setup.calibrated),
        "adaptive SMC, calibrated": lambda: AdaptiveSlidingMode(setup.calibrated_adaptive),
        "P+FF": lambda: PFeedforward(setup.inputs.feedforward, GMS(setup.inputs.gms)),
        "whole-record SMC": lambda: SlidingMode(dataclasses.replace(setup.fixed, presliding_velocity=whole)),
    }
    return {name: build[name]() for name in names}


def _band_diagnostics(result, controller, start: int) -> dict:
    """Mean band, regime changes per second and how often the friction leaves the controller's uncertainty band.

    With ``w`` the regime velocity and ``v1`` the band at each step, the switched
    estimate ``f_hat`` and band ``Delta_f`` are
    :meth:`~frictionlib.controllers.SlidingModeParams.estimate_and_band`;
    ``band_violation_fraction`` is the share of evaluation samples with
    ``|f - f_hat| > Delta_f`` (the plant's friction at ``t_k``: there the
    reaching condition's premise fails), ``sliding_violation_fraction`` the share
    of those in the sliding regime (``f_hat != 0``).
    """
    batch = result.batch
    nan = np.full(batch, np.nan)
    if isinstance(controller, AdaptiveSlidingMode):
        p, band = controller.params.sliding_mode, controller.adaptation.presliding_velocity
    elif isinstance(controller, SlidingMode):
        p = controller.params
        band = np.broadcast_to(np.atleast_1d(p.presliding_velocity)[:, None], result.error.shape)
    else:
        return {"v1_mean_m_per_s": nan, "regime_switches_per_s": nan, "band_violation_fraction": nan,
                "sliding_violation_fraction": nan}
    w = result.feedback_velocity if p.regime_velocity == "measured" else result.reference_velocity
    w, v1, f = w[:, start:], band[:, start:], result.friction[:, start:]
    estimate, gain = p.estimate_and_band(w, v1)
    violation = np.abs(f - estimate) > gain - p.mass * p.reaching_rate
    sliding = estimate != 0.0
    span = (w.shape[1] - 1) * result.period
    return {"v1_mean_m_per_s": v1.mean(axis=1),
            "regime_switches_per_s": np.count_nonzero(np.diff(sliding, axis=1), axis=1) / span,
            "band_violation_fraction": violation.mean(axis=1),
            "sliding_violation_fraction": (violation & sliding).mean(axis=1)}


def held_out_runs(config, settings: AdaptiveSMCSettings, setup: ControllerSetup) -> pd.DataFrame:
    """Every controller of each condition on every held-out run: one row per (condition, controller, run)
    with the measures of :func:`frictionlib.metrics.summary` and the band diagnostics (SI units)."""
    noise = config.noise
    plant = config.book_plant()
    record = ("control", "friction", "feedback_velocity", "reference_velocity")
    frames = []
    for condition in CONDITIONS:
        ref, runs = family_references(config, settings, condition)
        whole = whole_record_v1(setup, settings, ref)
        options = {}
        if condition == "disturbed":
            std = disturbance_std_from_nominal_force(noise.disturbance_fraction, nominal_control_force(setup, ref))
            options = dict(
                input_disturbance=gaussian_input_disturbance(
                    std, ref.n_samples, ref.period, settings.disturbance_seeds[:ref.batch],
                    bandwidth=noise.disturbance_bandwidth, order=noise.disturbance_filter_order),
                measurement=Measurement(noise.position_noise_std, noise.encoder_resolution,
                                        seed=list(settings.measurement_seeds[:ref.batch])))
        start = int(np.ceil(settings.evaluation_start / ref.period - 1e-9))
        for name, controller in _controllers(setup, settings.controllers(condition), whole).items():
            estimator = None
            if condition == "disturbed":
                estimator = KalmanVelocity.from_noise(noise, config.setup.plant_mass,
                                                      unmodelled_force_state=settings.kalman_unmodelled_force_state)
            result = simulate(plant, controller, ref, substeps=config.setup.substeps, estimator=estimator,
                              record=record, **options)
            df = summary(result, settings.evaluation_start).reset_index(drop=True)
            df = df.assign(**_band_diagnostics(result, controller, start), v1_whole_record_m_per_s=whole)
            frames.append(pd.concat([pd.DataFrame({"condition": condition, "controller": name}, index=df.index),
                                     runs, df], axis=1))
    return pd.concat(frames, ignore_index=True)


# ---------------------------------------------------------------------------------------------
# statistics

def geometric_ratio(a, b) -> tuple[float, float, float]:
    """Geometric mean of the paired ratios ``a/b`` and its 95 % t-interval (of the mean log ratio);
    no interval (NaN) from a single pair."""
    r = np.log(np.asarray(a, dtype=float) / np.asarray(b, dtype=float))
    if r.size == 1:
        return float(np.exp(r[0])), np.nan, np.nan
    mean, low, high = stats.interval(r)
    return float(np.exp(mean)), float(np.exp(low)), float(np.exp(high))


def _mean(values) -> tuple[float, float, float]:
    x = np.asarray(values, dtype=float)
    return (float(x[0]), np.nan, np.nan) if x.size == 1 else stats.interval(x)


def family_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per condition, family and controller: runs, RMS and maximum error (mean and 95 % interval) [m], mean
    band [m/s], share of the time outside the uncertainty band, control total variation [N/s]."""
    rows = []
    for (condition, family, controller), g in runs.groupby(["condition", "family", "controller"], sort=False):
        row = {"condition": condition, "family": family, "controller": controller, "runs": len(g)}
        for measure in ("rms_error_m", "max_error_m"):
            row[measure], row[measure + "_low"], row[measure + "_high"] = _mean(g[measure])
        row["v1_mean_m_per_s"] = g["v1_mean_m_per_s"].mean()
        row["v1_whole_record_m_per_s"] = g["v1_whole_record_m_per_s"].mean()
        row["band_violation_fraction"] = g["band_violation_fraction"].mean()
        row["control_tv_N_per_s"] = g["control_tv_N_per_s"].mean()
        rows.append(row)
    return pd.DataFrame(rows)


def _pairs(settings_controllers) -> list:
    """(controller, versus) pairs: every controller over the fixed SMC, and each adaptive over its fixed one."""
    pairs = [(c, BASELINE) for c in settings_controllers if c != BASELINE]
    pairs += [(a, f) for a, f in ADAPTATION_PAIRS.items() if a in settings_controllers and f in settings_controllers
              and f != BASELINE]
    return pairs


def ratio_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Paired geometric-mean ratios ``controller / versus`` per condition and family and over every run
    (family ``"all"``): RMS and maximum error with 95 % intervals, control total variation."""
    rows = []
    for condition in CONDITIONS:
        sub = runs[runs["condition"] == condition]
        present = [c for c in CONTROLLERS if c in set(sub["controller"])]
        for controller, versus in _pairs(present):
            a = sub[sub["controller"] == controller].sort_values(["family", "run"], kind="stable")
            b = sub[sub["controller"] == versus].sort_values(["family", "run"], kind="stable")
            groups = [(fam, a["family"] == fam, b["family"] == fam) for fam in a["family"].unique()]
            groups.append(("all", slice(None), slice(None)))
            for family, ia, ib in groups:
                x, y = a.loc[ia] if family != "all" else a, b.loc[ib] if family != "all" else b
                row = {"condition": condition, "family": family, "controller": controller, "versus": versus,
                       "runs": len(x)}
                for measure, key in (("rms_error_m", "rms"), ("max_error_m", "max"), ("control_tv_N_per_s", "tv")):
                    row[f"{key}_ratio"], row[f"{key}_low"], row[f"{key}_high"] = geometric_ratio(
                        x[measure].to_numpy(), y[measure].to_numpy())
                rows.append(row)
    return pd.DataFrame(rows)


def scorecard_rows(ratios: pd.DataFrame) -> list:
    """``adaptive.*`` quantities: over every clean held-out run, the RMS error of each adaptive SMC over its
    fixed counterpart, and of the consistent and calibrated fixed SMCs over the fixed SMC."""
    allr = ratios[(ratios["condition"] == "clean") & (ratios["family"] == "all")].set_index(["controller", "versus"])
    picks = {"adaptive.ratio_rms": ("adaptive SMC", "fixed SMC"),
             "adaptive.ratio_rms_consistent": ("adaptive SMC, consistent", "fixed SMC, consistent"),
             "adaptive.ratio_rms_calibrated": ("adaptive SMC, calibrated", "fixed SMC, calibrated"),
             "adaptive.consistent_over_fixed_rms": ("fixed SMC, consistent", "fixed SMC"),
             "adaptive.calibrated_over_fixed_rms": ("fixed SMC, calibrated", "fixed SMC")}
    return [(q, *allr.loc[key, ["rms_ratio", "rms_low", "rms_high"]].tolist()) for q, key in picks.items()]


@pipeline.step("adaptive_smc", needs=["gms_identified", "identification", "tuning", "v1_law", "v1_closed_loop"], produces=[
    RUNS, FAMILIES,
    RATIOS,
    "scorecard_adaptive.csv"])
def produce_adaptive_smc(config) -> None:
    """Chapter 8: every controller on the held-out references, both conditions, and the paired statistics."""
    settings = load_settings(config)
    setup = controller_setup(config, settings, controller_inputs(config, settings))
    runs = held_out_runs(config, settings, setup)
    ratios = ratio_table(runs)
    config.results.write_csv(RUNS, runs)
    config.results.write_csv(FAMILIES, family_table(runs))
    config.results.write_csv(RATIOS, ratios)
    config.results.write_csv("scorecard_adaptive.csv", quantity_table(scorecard_rows(ratios)))


@dataclass(frozen=True, eq=False)
class HeldOutResults:
    """The products of the step ``adaptive_smc`` (per-run table, family statistics, ratios)."""

    runs: pd.DataFrame
    families: pd.DataFrame
    ratios: pd.DataFrame

    def ratio(self, controller: str, versus: str = BASELINE, family: str = "all", condition: str = "clean",
              measure: str = "rms") -> tuple[float, float, float]:
        r = self.ratios
        row = r[(r["condition"] == condition) & (r["family"] == family) & (r["controller"] == controller)
                & (r["versus"] == versus)]
        if len(row) != 1:
            raise KeyError(f"no ratio {controller!r} / {versus!r} for {condition}, {family}")
        row = row.iloc[0]
        return float(row[f"{measure}_ratio"]), float(row[f"{measure}_low"]), float(row[f"{measure}_high"])


def load_results(config) -> HeldOutResults:
    """The products of ``adaptive_smc`` (a missing one names the step and ``make results``)."""
    r = config.results
    return HeldOutResults(runs=r.read_csv(RUNS), families=r.read_csv(FAMILIES), ratios=r.read_csv(RATIOS))
