"""Measured position, estimated velocity: the schemes behind a sensor and a velocity estimator.

The position is measured with white noise and quantised to the encoder
resolution (:class:`frictionlib.disturbances.Measurement`, the sensor of
``data/noise.json`` times each of ``sensor_scales``; 0 = the exact position,
which isolates what the estimator itself does). The SMC, whose sliding
variable and regime switch use the velocity, gets it from each source of
:data:`VELOCITY_SOURCES`; the P+FF gets the backward difference (with the
tuned ``K_d = 0`` it uses no velocity, so only the position noise reaches
it). The chosen white disturbance stays on. The bound is the true state
(exact position and velocity), run on the same pairs with the same
disturbance. :func:`estimator_comparison` runs it all (one batch per sensor,
since a batch shares its sensor) on the sweep pairs; :func:`velocity_traces`
reruns the SMC on the example pair for the figure. The pipeline step
``noise_estimators`` writes the summary.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib.book.display import interval_cell
from frictionlib.estimators import BackwardDifference, KalmanVelocity, StateEstimator
from frictionlib.units import UM
from frictionlib.book.ch05_noise_robustness.common import SCHEMES, WHITE, NoiseLoop, RunBlock, labels, noise_loop, paired_ratios, run_blocks, summarise

__all__ = ["ESTIMATORS_FILE", "TRUE_STATE", "BACKWARD", "KALMAN_2", "KALMAN_3", "VELOCITY_SOURCES",
           "MEASURES", "RECORD", "make_estimator", "scaled_sensor", "estimator_runs", "estimator_comparison",
           "sensor_label", "estimator_table", "VelocityTraces", "velocity_traces",
           "produce_estimator_comparison"]

ESTIMATORS_FILE = "estimators.csv"
#: velocity sources, in table order
TRUE_STATE, BACKWARD, KALMAN_2, KALMAN_3 = ("true state", "backward difference", "Kalman (x, v)",
                                            "Kalman (x, v, force)")
VELOCITY_SOURCES = (TRUE_STATE, BACKWARD, KALMAN_2, KALMAN_3)
#: the measures of the summary (means with their 95 % intervals)
MEASURES = ("velocity_error_m_per_s", "regime_misjudged", "rms_error_m", "rms_ratio")
RECORD = ("velocity", "feedback_velocity")


def make_estimator(source: str, noise, mass: float) -> StateEstimator | None:
    """The estimator of a velocity source (None for the true state); the Kalman noise rules from ``noise``."""
    if source == TRUE_STATE:
        return None
    if source == BACKWARD:
        return BackwardDifference()
    if source in (KALMAN_2, KALMAN_3):
        return KalmanVelocity.from_noise(noise, mass, unmodelled_force_state=source == KALMAN_3)
    raise ValueError(f"source must be one of {VELOCITY_SOURCES}, got {source!r}")


def scaled_sensor(noise, scale: float):
    """``noise`` with its position noise and encoder resolution multiplied by ``scale``."""
    import dataclasses

    return dataclasses.replace(noise, position_noise_std=scale * noise.position_noise_std,
                               encoder_resolution=scale * noise.encoder_resolution)


def _filter_noise(noise, scale: float):
    # the filters' R: the sensor's, but never below the stored sensor's. With R = 0 (the exact
    # position) the Kalman filter of the mass becomes a differentiator with its pole near z = -1
    # and the SMC loop diverges
    return scaled_sensor(noise, max(scale, 1.0))


def _white(loop: NoiseLoop) -> np.ndarray:
    return loop.disturbance_std * loop.unit_disturbance(np.arange(loop.n_pairs), WHITE)


def _block(loop: NoiseLoop, scheme: str, source: str, sensor_scale: float, disturbance, estimator):
    lab = labels(loop.n_pairs, scheme=scheme, sensor_scale=sensor_scale, source=source,
                 pair=np.arange(loop.n_pairs), reference_seed=np.array(loop.reference_seeds))
    return RunBlock(loop.controller(scheme), lab, disturbance.copy(), estimator)


def estimator_runs(loop: NoiseLoop) -> pd.DataFrame:
    """Every (scheme, sensor, source) on every pair of ``loop`` with the chosen white disturbance; one row per run.

    ``sensor_scale`` is NaN for the true state. Measures: ``velocity_error_m_per_s``,
    ``regime_misjudged`` (SMC), ``rms_error_m``, ``max_error_m``, and ``rms_ratio``: the
    RMS error over that of the true state for the same scheme on the same pair.
    """
    disturbance = _white(loop)
    mass = float(np.max(loop.plant.mass))
    parts = []
    bound = [_block(loop, label, TRUE_STATE, np.nan, disturbance, None) for label in SCHEMES.values()]
    parts.append(run_blocks(loop, bound, record=RECORD)[1])
    for scale in loop.settings.sensor_scales:
        sensor = scaled_sensor(loop.noise, scale)
        filters = _filter_noise(loop.noise, scale)
        blocks = [_block(loop, "P+FF", BACKWARD, scale, disturbance, make_estimator(BACKWARD, filters, mass))]
        blocks += [_block(loop, "SMC", source, scale, disturbance, make_estimator(source, filters, mass))
                   for source in VELOCITY_SOURCES[1:]]
        parts.append(run_blocks(loop, blocks, measurement=(sensor.position_noise_std, sensor.encoder_resolution),
                                record=RECORD)[1])
    runs = pd.concat(parts, ignore_index=True)
    return paired_ratios(runs, ["scheme"], runs.source == TRUE_STATE, measures=("rms",))


def estimator_comparison(loop: NoiseLoop) -> pd.DataFrame:
    """:func:`estimator_runs` summarised per (scheme, sensor_scale, source): means with 95 % intervals."""
    runs = estimator_runs(loop)
    runs["sensor_key"] = runs.sensor_scale.fillna(-1.0)     # groupby keeps NaN keys apart poorly
    summary = summarise(runs, ["scheme", "sensor_key", "source"], MEASURES)
    summary.insert(1, "sensor_scale", summary.pop("sensor_key").replace(-1.0, np.nan))
    return summary


def sensor_label(scale: float, noise) -> str:
    """A sensor ``scale`` times the stored noise and resolution, as the reader reads it."""
    if np.isnan(scale):
        return "true state"
    if scale == 0:
        return "exact position"
    return (f"×{scale:g}: {scale * noise.position_noise_std * UM:.3g} µm noise, "
            f"{scale * noise.encoder_resolution * UM:.3g} µm counts")


def estimator_table(summary: pd.DataFrame, noise, scheme: str = "SMC") -> pd.DataFrame:
    """The comparison for one scheme as the reader reads it (velocity in mm/s, errors in µm)."""
    s = summary[summary.scheme == scheme]
    text = lambda r, m, f=1.0: interval_cell(f * r[m], f * r[m + "_low"], f * r[m + "_high"])  # noqa: E731
    sensors = [sensor_label(v, noise) for v in s.sensor_scale]
    return pd.DataFrame({
        "sensor": sensors,  # on every row: a blank would read as no sensor (display.table shows a dash)
        "velocity": s.source.to_numpy(),
        "velocity error RMS (mm/s)": (1e3 * s.velocity_error_m_per_s).to_numpy(),
        "regime misjudged (%)": (100 * s.regime_misjudged).to_numpy(),
        "RMS error (µm)": (UM * s.rms_error_m).to_numpy(),
        "RMS error / true state's (95 % interval)": ["1 (the bound)" if r.source == TRUE_STATE
                                                     else text(r, "rms_ratio") for _, r in s.iterrows()],
    }).astype({"sensor": object, "velocity": object, "RMS error / true state's (95 % interval)": object})


# ---------------------------------------------------------------------------------------------
# the traces of the figure

@dataclass(frozen=True, eq=False)
class VelocityTraces:
    """The SMC on the example pair with the stored sensor: true velocity and its estimate per source [m/s]."""

    t: np.ndarray
    reference_velocity: np.ndarray
    true_velocity: dict
    estimate: dict
    presliding_velocity: float
    transient: float


def velocity_traces(loop: NoiseLoop) -> VelocityTraces:
    """The SMC runs of :func:`estimator_runs` with the stored sensor on the example pair, one batch."""
    example = loop.example_loop()
    disturbance = _white(example)
    mass = float(np.max(example.plant.mass))
    sources = VELOCITY_SOURCES[1:]
    blocks = [_block(example, "SMC", source, 1.0, disturbance, make_estimator(source, example.noise, mass))
              for source in sources]
    noise = example.noise
    result, _ = run_blocks(example, blocks, measurement=(noise.position_noise_std, noise.encoder_resolution),
                           record=RECORD)
    return VelocityTraces(t=result.t.copy(), reference_velocity=example.references.velocity[0].copy(),
                          true_velocity={s: result.velocity[i].copy() for i, s in enumerate(sources)},
                          estimate={s: result.feedback_velocity[i].copy() for i, s in enumerate(sources)},
                          presliding_velocity=float(np.max(example.params["SMC"].presliding_velocity)),
                          transient=example.transient)


# ---------------------------------------------------------------------------------------------
# the pipeline step

@pipeline.step("noise_estimators", produces=[ESTIMATORS_FILE],
               needs=["gms_identified", "tuning"])
def produce_estimator_comparison(config) -> None:
    """Velocity estimators under measurement noise (chapter 5); needs the tuned sets of chapter 3 too."""
    loop = noise_loop(config, config.results.tuned_controllers(), config.results.identified_gms())
    config.results.write_csv(ESTIMATORS_FILE, estimator_comparison(loop.sweep_loop()))
