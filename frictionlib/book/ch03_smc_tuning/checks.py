"""The chapter's smaller experiments: the run behind the paper's Figure 7, the initial-offset check,
the feedforward check, and the linear loop at the tuned gains.

- :func:`figure_run`: every scheme on one reference (the paper's Figure 7 shows one run);
- :func:`offset_sweep`: the tuned loops started off the reference. The P and
  P+FF loops are linearly unstable at their tuned gains (the hold's lag beats
  the viscous damping), so the dry friction bounds them only near the
  reference: this finds how far off a run may start and still settle;
- :func:`feedforward_check`: PD+FF with the plant's own friction model, the
  identified GMS, and no friction estimate, to show the feedforward at work;
- :func:`pure_p_linear_stability`, :func:`tuned_parameter_table`: the sampled
  linear loop (:mod:`frictionlib.stability`) at a range of P gains and at the tuned gains.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import stability
from frictionlib.controllers import PFeedforward, PFeedforwardParams, SlidingModeParams, StackedController
from frictionlib.friction.base import FrictionModel
from frictionlib.validation import positive, positive_int, seed as check_seed
from frictionlib.book.loop import TrackingLoop
from frictionlib.book.schemes import parameters, table2_keys

__all__ = ["FigureRun", "figure_run", "offset_sweep", "largest_settling_offset", "FeedforwardCheck",
           "feedforward_check", "pure_p_linear_stability", "p_stability_limit", "tuned_parameter_table"]


@dataclass(frozen=True, eq=False)
class FigureRun:
    """Every scheme on one reference: ``t`` (n,), the reference position (n,), and per scheme its error (n,) [m],
    its RMS and maximum error after the transient [m]."""

    seed: int
    transient: float
    t: np.ndarray
    reference: np.ndarray
    errors: dict
    rms: dict
    max: dict

    @property
    def p_largest(self) -> bool:
        """True if P has the largest RMS error of the paper's three schemes (what the paper's Figure 7 shows)."""
        return bool(self.rms["P"] > max(self.rms["P_feedforward"], self.rms["SMC"]))


def figure_run(loop: TrackingLoop, tuned, seed: int, schemes=None) -> FigureRun:
    """Each scheme on the reference of ``seed``, in one batched simulation (a stacked controller)."""
    schemes = table2_keys() if schemes is None else tuple(schemes)
    seed = check_seed("seed", seed)
    controllers = [loop.controller(parameters(k, tuned)) for k in schemes]
    reference = loop.reference([seed]).broadcast(len(schemes))
    result, diverged = loop.run(StackedController(controllers, [1] * len(schemes)), reference)
    rms, mx = loop.errors(result, diverged)
    return FigureRun(seed=seed, transient=loop.transient, t=reference.t, reference=reference.position[0],
                     errors={k: result.error[i] for i, k in enumerate(schemes)},
                     rms={k: float(rms[i]) for i, k in enumerate(schemes)},
                     max={k: float(mx[i]) for i, k in enumerate(schemes)})


def offset_sweep(loop: TrackingLoop, tuned, offsets, seeds, window: float, schemes=None) -> pd.DataFrame:
    """The tuned loops started ``offset`` above the reference, one batched simulation for every scheme.

    Returns one row per (scheme, offset, seed): ``diverged`` (the error passed
    the divergence limit), ``envelope`` the largest ``|e|`` over the last
    ``window`` seconds [m] (inf if diverged), ``rms`` after the transient [m].
    """
    schemes = table2_keys() if schemes is None else tuple(schemes)
    offsets = np.asarray([positive(f"offsets[{i}]", o) for i, o in enumerate(offsets)])
    seeds = tuple(check_seed(f"seeds[{i}]", s) for i, s in enumerate(seeds))
    window = positive("window", window)
    reference = loop.reference(seeds)
    n_runs = offsets.size * len(seeds)
    rows = np.tile(np.arange(len(seeds)), offsets.size * len(schemes))
    batch = reference.take(rows)
    start = batch.position[:, 0] + np.tile(np.repeat(offsets, len(seeds)), len(schemes))
    controller = StackedController([loop.controller(parameters(k, tuned)) for k in schemes], [n_runs] * len(schemes))
    result, diverged = loop.run(controller, batch, initial_position=start)
    rms, _ = loop.errors(result, diverged)
    last = result.t >= result.t[-1] - window
    envelope = np.where(diverged, np.inf, np.abs(result.error[:, last]).max(axis=1))
    return pd.DataFrame({"scheme": np.repeat(schemes, n_runs),
                         "offset": np.tile(np.repeat(offsets, len(seeds)), len(schemes)),
                         "seed": np.asarray(seeds)[rows], "diverged": diverged, "envelope": envelope, "rms": rms})


def largest_settling_offset(sweep: pd.DataFrame) -> pd.DataFrame:
    """Per scheme: the largest offset of the sweep from which every seed settled, and the smallest that diverged.

    "Settled" means no seed diverged at that offset and at every smaller one.
    NaN where no offset settled (or none diverged).
    """
    rows = []
    for key in [k for k in table2_keys() if k in set(sweep["scheme"])]:
        s = sweep[sweep["scheme"] == key]
        by_offset = s.groupby("offset")["diverged"].any().sort_index()
        bad = by_offset.to_numpy()
        offsets = by_offset.index.to_numpy()
        first_bad = int(np.argmax(bad)) if bad.any() else bad.size
        rows.append({"scheme": key,
                     "largest_settled": offsets[first_bad - 1] if first_bad > 0 else np.nan,
                     "smallest_diverged": offsets[bad].min() if bad.any() else np.nan})
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class FeedforwardCheck:
    """PD+FF with three friction estimates on the same seeds: RMS / max error (E, S) [m]."""

    estimates: tuple
    seeds: tuple
    gains: tuple
    rms: np.ndarray
    max: np.ndarray

    def table(self) -> pd.DataFrame:
        """Means over the seeds [m] and the RMS relative to the identified GMS."""
        base = self.estimates.index("identified GMS")
        return pd.DataFrame({"friction estimate": list(self.estimates), "rms": self.rms.mean(axis=1),
                             "max": self.max.mean(axis=1),
                             "rms_ratio": self.rms.mean(axis=1) / self.rms[base].mean()})


def feedforward_check(loop: TrackingLoop, params: PFeedforwardParams, plant_model: FrictionModel,
                      seeds) -> FeedforwardCheck:
    """The feedforward gains ``params`` with the plant's own model, the identified GMS, and no friction estimate.

    The plant's own model as the estimate (no mismatch) must track far better
    than the identified GMS if the feedforward is really used. One batched
    simulation for the three estimates.
    """
    if not isinstance(params, PFeedforwardParams):
        raise TypeError(f"params must be PFeedforwardParams, got {type(params).__name__}")
    seeds = tuple(check_seed(f"seeds[{i}]", s) for i, s in enumerate(seeds))
    estimates = {"plant's own model": plant_model, "identified GMS": loop.friction_estimate,
                 "none (inertia only)": None}
    n = len(seeds)
    controller = StackedController([PFeedforward(params, e) for e in estimates.values()], [n] * len(estimates))
    reference = loop.reference(seeds)
    result, diverged = loop.run(controller, reference.take(np.tile(np.arange(n), len(estimates))))
    rms, mx = loop.errors(result, diverged)
    shape = (len(estimates), n)
    return FeedforwardCheck(estimates=tuple(estimates), seeds=seeds,
                            gains=(params.proportional_gain, params.derivative_gain),
                            rms=rms.reshape(shape), max=mx.reshape(shape))


def pure_p_linear_stability(loop: TrackingLoop, proportional_gains) -> pd.DataFrame:
    """The sampled linear P loop (mass + viscous term, zero-order hold): spectral radius and growth rate per gain.

    ``growth rate = ln(radius)/T`` [1/s]: > 0 means an oscillation that grows
    as ``exp(rate*t)`` until the dry friction limits it.
    """
    kp = np.asarray(proportional_gains, dtype=float)
    radius = stability.spectral_radius(kp, 0.0, **loop.linear_loop)
    return pd.DataFrame({"proportional_gain": kp, "spectral_radius": radius,
                         "growth_rate": np.log(radius) / loop.period,
                         "natural_frequency": np.sqrt(kp / loop.mass) / (2 * np.pi)})


def p_stability_limit(loop: TrackingLoop, bracket=(1.0, 1e6)) -> float:
    """The P gain [N/m] above which the sampled linear P loop is unstable (spectral radius 1; ``scipy.optimize.brentq``)."""
    import scipy.optimize

    lo, hi = (positive("bracket", b) for b in bracket)

    def excess(kp):
        return float(stability.spectral_radius(kp, 0.0, **loop.linear_loop)) - 1.0

    if not excess(lo) < 0 < excess(hi):
        raise ValueError(f"bracket {tuple(bracket)} does not hold the stability limit of the P loop")
    return float(scipy.optimize.brentq(excess, lo, hi, xtol=1e-9 * hi, rtol=1e-12))


def tuned_parameter_table(loop: TrackingLoop, tuned, frequency_points: int) -> pd.DataFrame:
    """The tuned sets side by side, with the sampled linear loop's spectral radius and (if stable) M_s."""
    frequency_points = positive_int("frequency_points", frequency_points)
    rows = []
    for key in table2_keys():
        p = parameters(key, tuned)
        row = {"scheme": key}
        if isinstance(p, SlidingModeParams):
            row.update({"bandwidth": p.bandwidth, "bandwidth_period": p.bandwidth * loop.period,
                        "reaching_rate": p.reaching_rate})
        else:
            radius = float(stability.spectral_radius(p.proportional_gain, p.derivative_gain, **loop.linear_loop))
            row.update({"proportional_gain": p.proportional_gain, "derivative_gain": p.derivative_gain,
                        "spectral_radius": radius,
                        "sensitivity_peak": (float(stability.sensitivity_peak(
                            p.proportional_gain, p.derivative_gain, frequency_points, **loop.linear_loop))
                            if radius < 1 else np.nan)})
        rows.append(row)
    return pd.DataFrame(rows)
