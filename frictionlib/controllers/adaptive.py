"""Adaptive sliding-mode control: the band ``v1`` re-designed online from the recent reference (issue 8).

The fixed sliding-mode controller (:class:`frictionlib.controllers.sliding_mode.SlidingMode`)
takes its presliding band ``v1`` from the design rule of the v1 chapter once,
for a whole reference: the reference is reduced to an equivalent sinusoid
``(A, f)`` (:func:`frictionlib.uncertainty_band.equivalent_sinusoid`) and the
fitted law :class:`~frictionlib.uncertainty_band.V1Law` is evaluated there
(:func:`~frictionlib.uncertainty_band.design_v1`). The adaptive controller
applies the *same* rule over a sliding window of the reference's recent past:

``A_k, f_k`` = the equivalent sinusoid of the reference samples ``k-N+1 .. k``
(``N = round(window / T)``, the samples of ``(t_k - window, t_k]``; causal),

``v1_k = clip(law(A_k, f_k), minimum_presliding_velocity, maximum_presliding_velocity)``.

The estimator is the one of ``design_v1`` restricted to the window, for both
methods: ``method="rms"`` (``A = sqrt(2) std(x)``, ``f = std(v) / (2 pi std(x))``,
computed from running sums) and ``method="reversal"`` (``A`` as above, ``f``
from the median ``|acceleration|`` at the velocity reversals that lie inside
the window). It is fed the reference's own velocity and acceleration.

Hold rules (stated, not tuned):

- until the window is full (``t_k < window - T``) the controller uses the
  SMC's own ``presliding_velocity``, i.e. it starts as the fixed design;
- a window that is at rest (``A_k < rest_amplitude``, e.g. a dwell longer than
  the window) or, for ``"reversal"``, that holds no reversal, says nothing
  about the band: ``v1`` keeps its last value.

The control law itself is :class:`~frictionlib.controllers.sliding_mode.SlidingMode`'s,
evaluated each period with ``v1_k`` (there is no second copy of the law).

The gain is not adapted. ``K = Delta_f + m*eta`` bounds the friction estimate
error in each regime; that bound belongs to the friction (the plant), and the
v1 chapter's rule says nothing about how it depends on the reference, so
there is no design rule to adapt it by. Only the regime limit moves with the
reference, and with it which of the two gains applies.

Because the reference is known to the controller (it is passed to ``reset``),
the causal schedule ``v1_k`` is computed once in ``reset`` for the whole
record (vectorised); ``v1_k`` uses only samples up to ``k``, exactly as an
online implementation would (tested).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..params import ParameterSet
from ..references import Reference
from ..uncertainty_band import V1Law
from ..validation import as_finite_array, nonnegative, positive
from .base import Controller, _gain, _param_rows, register
from .sliding_mode import SlidingMode, SlidingModeParams

__all__ = ["ESTIMATOR_METHODS", "AdaptiveSlidingModeParams", "AdaptiveSlidingMode", "AdaptationRecord",
           "adaptive_presliding_velocity", "sliding_window_equivalent_sinusoid"]

#: the equivalent-sinusoid estimators of the sliding window (``method=``)
ESTIMATOR_METHODS = ("rms", "reversal")


# ---------------------------------------------------------------------------------------------
# the causal sliding-window equivalent sinusoid

def _window_samples(window, period: float, batch: int, n: int) -> np.ndarray:
    """Samples per window, one per run (B,), checked against the record length."""
    w = np.broadcast_to(np.atleast_1d(as_finite_array("window", window)), (batch,))
    if np.any(w <= 0):
        raise ValueError(f"window must be > 0 s, got {window!r}")
    samples = np.rint(w / period).astype(np.int64)
    if np.any(samples < 2):
        raise ValueError(f"window must hold at least 2 samples of the period {period} s, got {window!r}")
    if np.any(samples > n):
        raise ValueError(f"window ({float(np.max(w))} s) is longer than the reference record "
                         f"({(n - 1) * period} s): v1 would never adapt")
    return samples


def _windowed_std(signal: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """Population standard deviation of the last ``samples[b]`` values at each k (B, n); NaN before the window fills.

    Running sums of the signal minus its first sample (a causal offset, so
    nothing after ``k`` enters value ``k``; it keeps the cancellation in
    ``E[y^2] - E[y]^2`` small for a signal far from zero).
    """
    batch, n = signal.shape
    y = signal - signal[:, :1]
    s1 = np.concatenate([np.zeros((batch, 1)), np.cumsum(y, axis=1)], axis=1)
    s2 = np.concatenate([np.zeros((batch, 1)), np.cumsum(y * y, axis=1)], axis=1)
    k = np.arange(n)[None, :]
    start = np.maximum(k + 1 - samples[:, None], 0)
    sum1 = s1[:, 1:] - np.take_along_axis(s1, start, axis=1)
    sum2 = s2[:, 1:] - np.take_along_axis(s2, start, axis=1)
    mean = sum1 / samples[:, None]
    var = np.maximum(sum2 / samples[:, None] - mean * mean, 0.0)
    out = np.sqrt(var)
    out[k.repeat(batch, axis=0) < samples[:, None] - 1] = np.nan
    return out


@numba.njit(cache=True)
def _windowed_reversal_acceleration(velocity, acceleration, samples, out):
    """Median |acceleration| at the reversals inside each window (NaN: window not full or no reversal).

    Reversals as in ``uncertainty_band.design._reversal_acceleration``: a sign change
    between samples j-1 and j (acceleration interpolated linearly at the zero
    of v) needs both samples in the window; an exact zero at j needs j-1 and
    j+1 (it must be interior).
    """
    batch, n = velocity.shape
    first = np.empty(n, dtype=np.int64)
    last = np.empty(n, dtype=np.int64)
    value = np.empty(n)
    buffer = np.empty(n)
    for b in range(batch):
        m = 0
        for j in range(1, n):
            v0 = velocity[b, j - 1]
            v1 = velocity[b, j]
            if v0 * v1 < 0.0:
                w = v0 / (v0 - v1)
                a0 = acceleration[b, j - 1]
                first[m] = j - 1
                last[m] = j
                value[m] = abs(a0 + w * (acceleration[b, j] - a0))
                m += 1
            elif v1 == 0.0 and j + 1 < n:
                first[m] = j - 1
                last[m] = j + 1
                value[m] = abs(acceleration[b, j])
                m += 1
        lo = 0
        for k in range(n):
            start = k + 1 - samples[b]
            if start < 0:
                out[b, k] = np.nan
                continue
            while lo < m and first[lo] < start:
                lo += 1
            count = 0
            i = lo
            while i < m and first[i] <= k:
                if last[i] <= k:
                    buffer[count] = value[i]
                    count += 1
                i += 1
            out[b, k] = np.median(buffer[:count]) if count > 0 else np.nan


def sliding_window_equivalent_sinusoid(reference_position, period: float, window, velocity=None,
                                       acceleration=None, method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
    """Causal sliding-window version of :func:`~frictionlib.uncertainty_band.equivalent_sinusoid`.

    Value ``k`` of the returned amplitude ``A`` [m] and frequency ``f`` [Hz]
    (each ``(B, n)``) is ``equivalent_sinusoid`` of the samples ``k-N+1 .. k``
    with ``N = round(window/period)``: NaN before the window is full, ``f``
    NaN where the window is at rest (``A = 0``) or, for ``"reversal"``, holds
    no velocity reversal. ``window`` [s] is a scalar or one value per run.
    Velocity and acceleration default to ``numpy.gradient`` of the position
    (which looks one sample ahead; pass the reference's own derivatives for a
    strictly causal estimate).
    """
    x = np.atleast_2d(as_finite_array("reference_position", reference_position))
    if x.ndim != 2 or x.shape[1] < 2:
        raise ValueError(f"reference_position must have shape (n,) or (B, n) with n >= 2, "
                         f"got {np.shape(reference_position)}")
    period = positive("period", period)
    if method not in ESTIMATOR_METHODS:
        raise ValueError(f"method must be one of {ESTIMATOR_METHODS}, got {method!r}")
    batch, n = x.shape
    samples = _window_samples(window, period, batch, n)
    v = np.gradient(x, period, axis=1) if velocity is None else np.atleast_2d(as_finite_array("velocity", velocity))
    if v.shape != x.shape:
        raise ValueError(f"velocity must have the shape of reference_position {x.shape}, got {v.shape}")
    std_x = _windowed_std(x, samples)
    amplitude = np.sqrt(2.0) * std_x
    moving = std_x > 0
    if method == "rms":
        std_v = _windowed_std(v, samples)
        frequency = np.full_like(std_x, np.nan)
        frequency[moving] = std_v[moving] / (2.0 * np.pi * std_x[moving])
    else:
        a = np.gradient(v, period, axis=1) if acceleration is None else np.atleast_2d(
            as_finite_array("acceleration", acceleration))
        if a.shape != x.shape:
            raise ValueError(f"acceleration must have the shape of reference_position {x.shape}, got {a.shape}")
        at_reversal = np.empty_like(x)
        _windowed_reversal_acceleration(np.ascontiguousarray(v), np.ascontiguousarray(a), samples, at_reversal)
        frequency = np.full_like(std_x, np.nan)
        ok = moving & np.isfinite(at_reversal)
        frequency[ok] = np.sqrt(at_reversal[ok] / amplitude[ok]) / (2.0 * np.pi)
    return amplitude, frequency


# ---------------------------------------------------------------------------------------------
# parameters

@dataclass(frozen=True, eq=False)
class AdaptiveSlidingModeParams(ParameterSet):
    """Variables of the adaptive sliding-mode controller.

    Parameters
    ----------
    sliding_mode
        the SMC variables (:class:`~frictionlib.controllers.sliding_mode.SlidingModeParams`,
        or a dict of them); its ``presliding_velocity`` is the band used until
        the first window is full (normally the fixed design)
    law
        the design law ``v1(A, f)`` (:class:`~frictionlib.uncertainty_band.V1Law`, or a dict)
    window
        sliding-window length [s], scalar or one value per run
    method
        equivalent-sinusoid estimator, ``"rms"`` or ``"reversal"`` (as in ``design_v1``)
    minimum_presliding_velocity, maximum_presliding_velocity
        clip of the
        adapted band [m/s] (``None`` = no upper clip)
    rest_amplitude
        a window whose equivalent amplitude is below this [m]
        counts as at rest, and ``v1`` keeps its last value
    """

    sliding_mode: SlidingModeParams
    law: V1Law
    window: object = 2.0
    method: str = "rms"
    minimum_presliding_velocity: float = 0.0
    maximum_presliding_velocity: float | None = None
    rest_amplitude: float = 1e-6

    def __post_init__(self):
        if isinstance(self.sliding_mode, dict):
            object.__setattr__(self, "sliding_mode", SlidingModeParams.from_dict(self.sliding_mode))
        if not isinstance(self.sliding_mode, SlidingModeParams):
            raise ValueError(f"sliding_mode must be SlidingModeParams (or a dict of them), "
                             f"got {type(self.sliding_mode).__name__}")
        if isinstance(self.law, dict):
            object.__setattr__(self, "law", V1Law.from_dict(self.law))
        if not isinstance(self.law, V1Law):
            raise ValueError(f"law must be a V1Law (or a dict of one), got {type(self.law).__name__}")
        object.__setattr__(self, "window", _gain("window", self.window, "s", strictly_positive=True))
        if self.method not in ESTIMATOR_METHODS:
            raise ValueError(f"method must be one of {ESTIMATOR_METHODS}, got {self.method!r}")
        object.__setattr__(self, "minimum_presliding_velocity",
                           nonnegative("minimum_presliding_velocity", self.minimum_presliding_velocity))
        if self.maximum_presliding_velocity is not None:
            upper = positive("maximum_presliding_velocity", self.maximum_presliding_velocity)
            if upper < self.minimum_presliding_velocity:
                raise ValueError(f"maximum_presliding_velocity ({upper}) must be >= "
                                 f"minimum_presliding_velocity ({self.minimum_presliding_velocity})")
            object.__setattr__(self, "maximum_presliding_velocity", upper)
        object.__setattr__(self, "rest_amplitude", positive("rest_amplitude", self.rest_amplitude))
        rows = {_param_rows(self.sliding_mode), _param_rows(self)} - {1}
        if len(rows) > 1:
            raise ValueError(f"window has {np.size(self.window)} values and sliding_mode {sorted(rows)} "
                             "parameter rows; each must be 1 or the same B")

    @property
    def n_param_rows(self) -> int:
        """1, or the B of the per-run arrays (window or SMC variables)."""
        return max(_param_rows(self.sliding_mode), _param_rows(self))


@dataclass(frozen=True, eq=False)
class AdaptationRecord:
    """The causal schedule of the band for a reference, every array ``(B, n)``.

    Attributes
    ----------
    t
        (n,) sample times [s]
    amplitude
        amplitude of the sliding-window equivalent sinusoid [m] (NaN: no estimate)
    frequency
        its frequency [Hz] (NaN: no estimate)
    presliding_velocity
        the band ``v1_k`` the controller uses [m/s]
    adapted
        True where ``v1_k`` comes from the window at ``k`` (False: initial value or held)
    """

    t: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    presliding_velocity: np.ndarray
    adapted: np.ndarray


def adaptive_presliding_velocity(params: AdaptiveSlidingModeParams, reference: Reference) -> AdaptationRecord:
    """The band schedule ``v1_k`` of the adaptive controller along ``reference`` (see the module docstring)."""
    if not isinstance(params, AdaptiveSlidingModeParams):
        raise ValueError(f"params must be AdaptiveSlidingModeParams, got {type(params).__name__}")
    if not isinstance(reference, Reference):
        raise ValueError(f"reference must be a Reference, got {type(reference).__name__}")
    rows = params.n_param_rows
    if rows not in (1, reference.batch):
        reference = reference.broadcast(rows)
    batch, n = reference.batch, reference.n_samples
    amplitude, frequency = sliding_window_equivalent_sinusoid(
        reference.position, reference.period, params.window, reference.velocity, reference.acceleration,
        params.method)
    adapted = np.isfinite(frequency) & (amplitude >= params.rest_amplitude) & (frequency > 0)
    designed = np.full((batch, n), np.nan)
    designed[adapted] = params.law(amplitude[adapted], frequency[adapted])
    upper = np.inf if params.maximum_presliding_velocity is None else params.maximum_presliding_velocity
    designed = np.clip(designed, params.minimum_presliding_velocity, upper)
    # hold: the last adapted value, or the initial band before the first one
    initial = np.broadcast_to(np.atleast_1d(params.sliding_mode.presliding_velocity), (batch,))
    index = np.where(adapted, np.arange(n)[None, :], -1)
    last = np.maximum.accumulate(index, axis=1)
    held = np.take_along_axis(designed, np.maximum(last, 0), axis=1)
    schedule = np.where(last >= 0, held, initial[:, None])
    return AdaptationRecord(reference.t, amplitude, frequency, schedule, adapted)


# ---------------------------------------------------------------------------------------------
# the controller

@register("AdaptiveSlidingMode", AdaptiveSlidingModeParams)
class AdaptiveSlidingMode(Controller):
    """Sliding-mode control whose band ``v1`` follows the recent reference (module docstring).

    It composes a :class:`~frictionlib.controllers.sliding_mode.SlidingMode`
    (``sliding_mode``) and calls its public
    :meth:`~frictionlib.controllers.sliding_mode.SlidingMode.law` with the band
    of each period. After :meth:`~frictionlib.controllers.base.Controller.reset`:
    ``adaptation`` (an :class:`AdaptationRecord` for the whole record) and, after
    each call, ``presliding_velocity`` (the ``v1`` of that period, (B,)) and
    :attr:`~frictionlib.controllers.base.Controller.sliding_variable`.
    """

    def __init__(self, params: AdaptiveSlidingModeParams):
        if not isinstance(params, AdaptiveSlidingModeParams):
            raise ValueError(f"params must be AdaptiveSlidingModeParams, got {type(params).__name__}")
        super().__init__(params)
        self.n_param_rows = params.n_param_rows
        self.sliding_mode = SlidingMode(params.sliding_mode)
        self.adaptation: AdaptationRecord | None = None
        self.presliding_velocity: np.ndarray | None = None
        self.sliding_variable = None

    def reset(self, batch, reference):
        super().reset(batch, reference)
        ref = reference.broadcast(batch)
        self.adaptation = adaptive_presliding_velocity(self.params, ref)
        self.sliding_mode.reset(batch, ref)
        self.sliding_variable = self.sliding_mode.sliding_variable

    def _control(self, k, x, v, reference):
        band = self.adaptation.presliding_velocity[:, k]
        u = self.sliding_mode.law(k, x, v, reference, presliding_velocity=band)
        self.presliding_velocity = band
        self.sliding_variable = self.sliding_mode.sliding_variable
        return u

    def law_table(self):
        if not self._own_law(AdaptiveSlidingMode):
            return None
        table = self.sliding_mode.law_table(band=self.adaptation.presliding_velocity)
        table.owners.append((self, 0, self._batch))
        return table

    def finish_compiled(self, diverged, sliding_variable):
        self.presliding_velocity = self.adaptation.presliding_velocity[:, -1].copy()
        self.sliding_variable = self.sliding_mode.sliding_variable
