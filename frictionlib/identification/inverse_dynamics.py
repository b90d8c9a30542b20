"""The moving mass of a record, estimated jointly with its friction (inverse dynamics).

:func:`estimate_mass`, for a record with a drive force and no given mass:
inverse-dynamics least squares, as for robot manipulators, ::

    K[u] = m S2[x] + sum_d [d] (Fc_d + sigma2_d |v|)

over the moving samples at least one smoothing window past the transitions
(``[d]``: 1 on the samples moving in direction ``d``; with a Stribeck map of
the record, its term per direction too), with the regimes of a
first pass of :func:`~frictionlib.identification.records.segment_record` that
neglects inertia; the friction basis is Coulomb + viscous per direction.
``K[u]`` is ``S2`` of ``u`` integrated twice (exactly, for ``u`` held over each
sample as a digital controller applies it): the filter that ``S2[x]`` applies
to the acceleration, so both sides are filtered alike (with ``S0[u]`` instead
the two kernels differ at every speed change, and the mass of a simulated
record came out several per cent off). The interval is a cluster bootstrap
over the strokes (the noise and the strokes' spread, not the choice of the
smoothing or of the friction basis). The basis is the static map: a friction
whose dynamics matter in the speed changes (a lag of a LuGre at slow
plateaus with a steep Stribeck curve: 10 % and more on a simulated sweep)
biases the mass; give it then. A record whose accelerations outside
the transitions do not identify ``m`` (the interval reaches 0, or the estimate is negative while
the friction coefficients oppose the motion: distorted accelerations, such
as an averaged velocity) is refused with :class:`MassNotIdentified` saying
so; a negative estimate with friction along the motion means ``u`` and ``x``
disagree in sign (the force or the position sign is flipped), and an estimate whose inertial force ``m S2[x]``
exceeds the drive force many times (:data:`IMPLAUSIBLE_INERTIA`) means a
unit is wrong: both are refused with a ``ValueError`` that says so. A
direction without rows drops out of the estimate with an
:class:`~frictionlib.identification.outcomes.IdentificationWarning`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.signal

from .outcomes import warn
from .records import MotionRecord, RecordSettings, Segmentation, check_settings, segment_record
from .bootstrap import Estimate

__all__ = ["MassEstimate", "estimate_mass", "MassNotIdentified", "check_inertia", "MASS_STREAM",
           "IMPLAUSIBLE_INERTIA"]

#: bootstrap stream id (with the caller's seed) of the mass estimate
MASS_STREAM = 1
#: an inertial force ``m S2[x]`` this many times the drive force (95th percentiles of their magnitudes) is
#: not physical for a record of ``u = m a + F``: a unit (of the position, the time or the mass) is wrong
IMPLAUSIBLE_INERTIA = 10.0


class MassNotIdentified(ValueError):
    """The record's accelerations do not identify the mass (it is not wrong, only not known)."""


def check_inertia(record: MotionRecord, seg: Segmentation, mass: float, what: str) -> None:
    """Refuse a mass whose inertial force exceeds the record's drive force :data:`IMPLAUSIBLE_INERTIA` times."""
    inertial = float(np.quantile(np.abs(mass * seg.acceleration), 0.95))
    drive = float(np.quantile(np.abs(record.drive_force), 0.95))
    if inertial > IMPLAUSIBLE_INERTIA * drive:
        raise ValueError(f"record {record.name!r}: {what} {mass:.4g} {record.mass_unit} makes the inertial force m*a "
                         f"{inertial / max(drive, 1e-300):.3g} times the drive force (95th percentiles "
                         f"{inertial:.3g} against {drive:.3g} {record.force_unit}), impossible for u = m a + F: check "
                         f"the mass and its unit ({record.mass_unit}), and the units of the position "
                         f"({record.position_unit}), the time (s) and the force ({record.force_unit})")


@dataclass(frozen=True, eq=False)
class MassEstimate:
    """The moving mass from inverse-dynamics least squares (module docstring).

    Parameters
    ----------
    estimate
        :class:`~frictionlib.identification.bootstrap.Estimate` of ``m``
    coefficients
        the coefficients of the mass fit's own friction basis (``Fc+``, ``Fc-``, ``sigma2+``, ``sigma2-``;
        fitted over every moving sample with the mass): not the static maps, which are fitted to the sliding
        points and are the record's friction
    n_rows
        samples used
    relative_excitation
        ``std(m S2[x]) / std(S0[u])`` over them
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


def _mass_design(seg: Segmentation, rows: np.ndarray, stribeck: dict | None = None,
                 delta: float = 2.0) -> np.ndarray:
    v = seg.velocity[rows]
    up, down = (v > 0).astype(float), (v < 0).astype(float)
    # friction resists motion: -(Fc- + sigma2-|v|) when moving backwards, so the coefficients are magnitudes
    cols = [seg.acceleration[rows], up, -down, up * np.abs(v), -down * np.abs(v)]
    for sign, ind, d in ((1.0, up, "+"), (-1.0, down, "-")):
        vs = (stribeck or {}).get(d)
        cols.append(sign * ind * np.exp(-(np.abs(v) / vs) ** delta) if vs else np.zeros_like(v))
    return np.column_stack(cols)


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


def estimate_mass(record: MotionRecord, settings: RecordSettings | None = None,
                  stribeck_speeds: dict | None = None) -> MassEstimate:
    """The moving mass of a record with a drive force (module docstring); refuses one that does not identify it.

    ``stribeck_speeds``: ``{"+": Vs, "-": Vs}`` of a Stribeck map found on the record (``stribeck_delta`` of
    the settings); the friction basis then holds its term ``(Fs_d - Fc_d) exp(-(|v|/Vs_d)^delta)`` too, as
    :func:`~frictionlib.identification.record_smc.identify_record` does in a second pass.
    """
    settings = check_settings(settings)
    if record.drive_force is None:
        raise ValueError(f"record {record.name!r} has no drive force: the mass is estimated from u = m*a + F")
    seg = segment_record(record, settings, mass=None)        # first pass: inertia neglected
    rows, cluster = _mass_rows(seg)
    X = _mass_design(seg, rows, stribeck_speeds, settings.stribeck_delta)
    keep = np.any(X[:, 1:3] != 0, axis=0)
    if rows.size and not keep.all():
        missing = "+" if not keep[0] else "-"
        warn(f"record {record.name!r}: direction {missing} has no moving samples outside the transitions; the mass "
             f"is estimated from direction {'-' if missing == '+' else '+'} only")
    extra = keep & np.any(X[:, 5:7] != 0, axis=0)
    X = np.column_stack([X[:, 0], X[:, 1:3][:, keep], X[:, 3:5][:, keep], X[:, 5:7][:, extra]])
    y = _matched_force(record, settings)[rows]
    if rows.size < 10 * X.shape[1] or np.linalg.matrix_rank(X) < X.shape[1]:
        raise MassNotIdentified(f"record {record.name!r} does not identify the mass: {rows.size} moving samples "
                                f"outside the transitions ({seg.strokes.n} strokes, "
                                f"{int(seg.strokes.reaches_sliding.sum())} reaching steady sliding), too few or "
                                "without acceleration; give settings.mass")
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
    interval = (f"estimate {estimate.value:.4g} {record.mass_unit}, {settings.confidence:.0%} interval "
                f"[{estimate.ci_low:.4g}, {estimate.ci_high:.4g}]")
    coulomb = coef[1:1 + int(keep.sum())]
    if estimate.value < 0 and estimate.ci_high < 0 and np.all(coulomb > 0):
        raise MassNotIdentified(f"record {record.name!r} does not identify the mass: the estimate is negative "
                                f"({interval}) while the friction opposes the motion, so the signs agree and the "
                                "accelerations are distorted (a filtered, averaged or delayed velocity or force, or "
                                "sampling too coarse for the speed changes); give settings.mass")
    if estimate.value < 0 and estimate.ci_high < 0:
        raise ValueError(f"record {record.name!r}: the mass estimate is negative ({interval}): the force or the "
                         "position sign looks flipped (u = m a + F needs the drive force positive in the direction "
                         "of positive position); negate one of them")
    if not estimate.value > 0 or not estimate.ci_low > 0:
        raise MassNotIdentified(f"record {record.name!r} does not identify the mass: {interval} includes 0 (the "
                                "accelerations outside the transitions are too small against the noise); give "
                                "settings.mass")
    check_inertia(record, seg, estimate.value, "the estimated mass")
    names = ["Fc+", "Fc-"]
    names = [nm for nm, k in zip(names, keep) if k]
    names += [f"sigma2{nm[2:]}" for nm in names] + [f"Fs-Fc{d}" for d, k in zip("+-", extra) if k]
    return MassEstimate(estimate=estimate, coefficients=dict(zip(names, map(float, coef[1:]))), n_rows=int(rows.size),
                        relative_excitation=excitation)

