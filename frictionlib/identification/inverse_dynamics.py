"""The moving mass of a record, estimated jointly with its friction (inverse dynamics).

:func:`estimate_mass`, for a record with a drive force and no given mass:
inverse-dynamics least squares, as for robot manipulators,

    K[u] = m S2[x] + sum_d [d] (Fc_d + sigma2_d |v|)

over the moving samples at least one smoothing window past the transitions
(``[d]``: 1 on the samples moving in direction ``d``), with the regimes of a
first pass of :func:`~frictionlib.identification.records.segment_record` that
neglects inertia; the friction basis is Coulomb + viscous per direction.
``K[u]`` is ``S2`` of ``u`` integrated twice (exactly, for ``u`` held over each
sample as a digital controller applies it): the filter that ``S2[x]`` applies
to the acceleration, so both sides are filtered alike (with ``S0[u]`` instead
the two kernels differ at every speed change, and the mass of a simulated
record came out several per cent off). The interval is a cluster bootstrap
over the strokes. A record whose accelerations outside the transitions do not
identify ``m`` (the interval reaches 0) is refused with a message saying so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.signal

from .records import MotionRecord, RecordSettings, Segmentation, check_settings, segment_record
from .smc_variables import Estimate

#: bootstrap stream id (with the caller's seed) of the mass estimate
MASS_STREAM = 1


@dataclass(frozen=True, eq=False)
class MassEstimate:
    """The moving mass from inverse-dynamics least squares (module docstring).

    estimate : :class:`~frictionlib.identification.smc_variables.Estimate` of ``m``
    coefficients : the friction basis coefficients (``Fc+``, ``Fc-``, ``sigma2+``, ``sigma2-``)
    n_rows : samples used; relative_excitation : ``std(m S2[x]) / std(S0[u])`` over them
    """

    estimate: Estimate
    coefficients: dict
    n_rows: int
    relative_excitation: float

    def table(self, unit: str = "kg") -> pd.DataFrame:
        e = self.estimate
        return pd.DataFrame([{"variable": "mass", "value": e.value, "bootstrap std": e.std, "ci low": e.ci_low,
                              "ci high": e.ci_high, "unit": unit}]).astype({"variable": object, "unit": object})


def _mass_rows(seg: Segmentation):
    use = np.zeros(seg.velocity.size, dtype=bool)
    cluster = np.full(seg.velocity.size, -1)
    s = seg.strokes
    half = seg.window // 2
    for k in range(s.n):
        # one window clear of the transition: the filters would otherwise mix its friction into the rows
        a, b = int(s.transition_end[k]) + seg.window, int(s.stop[k])
        use[a:b] = True
        cluster[a:b] = k
    use[:half] = use[-half:] = False
    use &= np.abs(seg.velocity) > seg.moving_speed
    return np.flatnonzero(use), cluster


def _mass_design(seg: Segmentation, rows: np.ndarray) -> np.ndarray:
    v = seg.velocity[rows]
    up, down = (v > 0).astype(float), (v < 0).astype(float)
    # friction resists motion: -(Fc- + sigma2-|v|) when moving backwards, so the coefficients are magnitudes
    return np.column_stack([seg.acceleration[rows], up, -down, up * np.abs(v), -down * np.abs(v)])


def _matched_force(record: MotionRecord, settings: RecordSettings) -> np.ndarray:
    """The drive force through the filter that ``S2[x]`` applies to the acceleration: ``S2`` of ``u``
    integrated twice, ``u`` held over each sample (``S2`` ignores the integration constants, a straight line)."""
    T = record.period
    u = np.asarray(record.drive_force, dtype=float)
    # exact double integral of u held over each sample (zero-order hold, as a digital controller applies it)
    v = np.concatenate([[0.0], np.cumsum(u[:-1]) * T])
    u2 = np.concatenate([[0.0], np.cumsum(v[:-1] * T + 0.5 * T * T * u[:-1])])
    w = settings.window_samples(T)
    return scipy.signal.savgol_filter(u2, w, settings.smoothing_order, deriv=2, delta=T, mode="interp")


def estimate_mass(record: MotionRecord, settings: RecordSettings | None = None) -> MassEstimate:
    """The moving mass of a record with a drive force (module docstring); refuses one that does not identify it."""
    settings = check_settings(settings)
    if record.drive_force is None:
        raise ValueError(f"record {record.name!r} has no drive force: the mass is estimated from u = m*a + F")
    seg = segment_record(record, settings, mass=None)        # first pass: inertia neglected
    rows, cluster = _mass_rows(seg)
    X = _mass_design(seg, rows)
    keep = np.any(X[:, 1:3] != 0, axis=0)
    X = np.column_stack([X[:, 0], X[:, 1:3][:, keep], X[:, 3:][:, keep]])
    y = _matched_force(record, settings)[rows]
    if rows.size < 10 * X.shape[1] or np.linalg.matrix_rank(X) < X.shape[1]:
        raise ValueError(f"record {record.name!r} does not identify the mass: {rows.size} moving samples outside the "
                         "transitions, too few or without acceleration; give settings.mass")
    coef = np.linalg.lstsq(X, y, rcond=None)[0]
    clusters = np.unique(cluster[rows])
    rng = np.random.default_rng((settings.bootstrap_seed, MASS_STREAM))
    members = [np.flatnonzero(cluster[rows] == c) for c in clusters]
    boot = np.empty(settings.n_bootstrap)
    for b in range(settings.n_bootstrap):
        pick = np.concatenate([members[i] for i in rng.integers(0, clusters.size, clusters.size)])
        sol = np.linalg.lstsq(X[pick], y[pick], rcond=None)[0]
        boot[b] = sol[0]
    estimate = Estimate.from_replicates(coef[0], boot, settings.confidence)
    excitation = float(np.std(coef[0] * X[:, 0]) / max(np.std(y), 1e-300))
    if not estimate.value > 0 or not estimate.ci_low > 0:
        raise ValueError(f"record {record.name!r} does not identify the mass: estimate {estimate.value:.4g}, "
                         f"{settings.confidence:.0%} interval [{estimate.ci_low:.4g}, {estimate.ci_high:.4g}] "
                         "reaches 0 (the accelerations outside the transitions are too small); give settings.mass")
    names = ["Fc+", "Fc-"]
    names = [nm for nm, k in zip(names, keep) if k]
    names += [f"sigma2{nm[2:]}" for nm in names]
    return MassEstimate(estimate=estimate, coefficients=dict(zip(names, map(float, coef[1:]))), n_rows=int(rows.size),
                        relative_excitation=excitation)

