"""``v1`` designed for a reference: its equivalent sinusoid, the law evaluated there (with the law's bootstrap
replicates), the book's one tolerance and the closed-loop calibration of the design."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import ParameterSet
from ..validation import one_of, positive, positive_int
from .laws import V1Law
from .measure import _batch_2d

__all__ = ["DESIGN_METHODS", "equivalent_sinusoid", "design_v1", "design_v1_replicates", "v1_tolerance",
           "V1Calibration"]

#: the methods of :func:`equivalent_sinusoid` / :func:`design_v1`
DESIGN_METHODS = ("rms", "reversal")

def _reversal_acceleration(velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
    """Median |acceleration| at the velocity reversals of each run (linear interpolation at the sign change)."""
    out = np.empty(velocity.shape[0])
    for b in range(velocity.shape[0]):
        v, a = velocity[b], acceleration[b]
        k = np.nonzero(v[:-1] * v[1:] < 0)[0]
        exact = np.nonzero(v[1:-1] == 0)[0] + 1
        if k.size + exact.size == 0:
            raise ValueError(f"reference_position run {b} has no velocity reversal: "
                             "the 'reversal' estimator needs at least one")
        w = v[k] / (v[k] - v[k + 1])
        at_reversal = np.concatenate([a[k] + w * (a[k + 1] - a[k]), a[exact]])
        out[b] = np.median(np.abs(at_reversal))
    return out


def equivalent_sinusoid(reference_position, period: float, velocity=None, acceleration=None,
                        method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
    """Amplitude ``A`` [m] and frequency ``f`` [Hz] of the sinusoid that stands for a reference, each ``(B,)``.

    Both methods take ``A = sqrt(2) * std(position)`` (the amplitude of a
    sinusoid with the same RMS about its mean).

    - ``method="rms"``: ``f = std(velocity) / (2 pi std(position))``, the
      velocity-weighted mean frequency ``sqrt(m2/m0)`` of the position
      spectrum (Rice's mean zero-crossing frequency): by Parseval the two are
      the same number for the sampled record.
    - ``method="reversal"``: ``f`` such that the sinusoid's acceleration at a
      turning point, ``A (2 pi f)^2``, equals the median ``|acceleration|`` at
      the reference's velocity reversals. This matches the kinematic
      argument (near a reversal with acceleration ``a`` the speed at
      distance ``d`` is ``sqrt(2 a d)``), and differs from ``rms`` when the
      spectrum is broad.

    ``velocity``/``acceleration`` (same shape as the position) default to
    second-order central differences (``numpy.gradient``) of the position.
    """
    x = _batch_2d("reference_position", reference_position)
    period = positive("period", period)
    one_of("method", method, DESIGN_METHODS)
    v = np.gradient(x, period, axis=1) if velocity is None else _batch_2d("velocity", velocity)
    if v.shape != x.shape:
        raise ValueError(f"velocity must have the shape of reference_position {x.shape}, got {v.shape}")
    std_x = np.std(x, axis=1)
    if np.any(std_x <= 0):
        raise ValueError("reference_position must move (its standard deviation is 0 in some run)")
    amplitude = np.sqrt(2.0) * std_x
    if method == "rms":
        frequency = np.std(v, axis=1) / (2.0 * np.pi * std_x)
    else:
        a = np.gradient(v, period, axis=1) if acceleration is None else _batch_2d("acceleration", acceleration)
        if a.shape != x.shape:
            raise ValueError(f"acceleration must have the shape of reference_position {x.shape}, got {a.shape}")
        frequency = np.sqrt(_reversal_acceleration(v, a) / amplitude) / (2.0 * np.pi)
    return amplitude, frequency


def design_v1(law: V1Law, reference_position, period: float, velocity=None, acceleration=None,
              method: str = "rms") -> np.ndarray:
    """Designed ``v1`` [m/s] for a reference, ``(B,)``: the law at the reference's equivalent sinusoid.

    ``reference_position`` is ``(n,)`` or ``(B, n)`` [m] sampled every
    ``period`` s (pass ``Reference.position`` and, for exact derivatives,
    ``Reference.velocity``/``acceleration``). See :func:`equivalent_sinusoid`
    for ``method``.
    """
    if not callable(law):
        raise ValueError(f"law must be a V1Law (callable as law(A, f)), got {law!r}")
    amplitude, frequency = equivalent_sinusoid(reference_position, period, velocity, acceleration, method)
    if np.any(frequency <= 0):
        raise ValueError("the reference's equivalent frequency is 0 in some run (no motion content)")
    return np.asarray(law(amplitude, frequency), dtype=float)


def design_v1_replicates(law: V1Law, replicates: dict, reference_position, period: float, velocity=None,
                         acceleration=None, method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
    """Designed ``v1`` for a reference with the law's fitted coefficients, and with each bootstrap replicate of them.

    The rule of :func:`design_v1` (the law at the reference's equivalent
    sinusoid), evaluated once with ``law`` and once per replicate: replicate
    ``b`` gives ``kappa[b] * f**p[b] * A**q[b]``, where an exponent the
    replicates do not hold is the law's own (a fixed-form law fixes them).

    Parameters
    ----------
    law : V1Law
        The law fitted to the data.
    replicates : dict
        ``"kappa"``: the bootstrap replicates of ``kappa``, shape ``(n_bootstrap,)``; optionally
        ``"frequency_exponent"`` and ``"amplitude_exponent"`` of the same shape (the power form's
        replicates). NaN replicates give NaN.
    reference_position, period, velocity, acceleration, method
        The reference and the equivalent-sinusoid method, as for :func:`design_v1`.

    Returns
    -------
    v1 : numpy.ndarray
        ``(B,)`` [m/s], the designed ``v1`` of every reference run (:func:`design_v1`).
    replicated : numpy.ndarray
        ``(n_bootstrap, B)`` [m/s], the designed ``v1`` with every replicate of the law.

    Raises
    ------
    ValueError
        If ``law`` is not a :class:`~frictionlib.uncertainty_band.laws.V1Law`, or the replicates have no
        ``"kappa"`` or arrays of other shapes; and for a reference :func:`design_v1` refuses.
    """
    if not isinstance(law, V1Law):
        raise ValueError(f"law must be a V1Law, got {type(law).__name__}")
    if not isinstance(replicates, dict) or "kappa" not in replicates:
        raise ValueError("replicates must be a dict holding the bootstrap replicates of 'kappa'")
    kappa = np.asarray(replicates["kappa"], dtype=float)
    if kappa.ndim != 1:
        raise ValueError(f"replicates['kappa'] must be 1-D (one value per replicate), got shape {kappa.shape}")
    exponents = []
    for name in ("frequency_exponent", "amplitude_exponent"):
        value = np.asarray(replicates.get(name, np.full_like(kappa, getattr(law, name))), dtype=float)
        if value.shape != kappa.shape:
            raise ValueError(f"replicates[{name!r}] must have the shape of replicates['kappa'] {kappa.shape}, "
                             f"got {value.shape}")
        exponents.append(value)
    v1 = design_v1(law, reference_position, period, velocity, acceleration, method)
    amplitude, frequency = equivalent_sinusoid(reference_position, period, velocity, acceleration, method)
    p, q = exponents
    replicated = kappa[:, None] * frequency[None, :] ** p[:, None] * amplitude[None, :] ** q[:, None]
    return v1, replicated


# ---------------------------------------------------------------------------------------------
# the book's one tolerance, the closed-loop calibration

def v1_tolerance(config) -> float:
    """The tolerance of the ``v1`` definition [N]: ``"tolerance"`` of ``data/v1_design.json``.

    The one value every chapter measures ``v1`` with (pass it to :func:`measure_v1`);
    read it from the book's configuration, never copy it.
    """
    return positive("tolerance", config.section("v1_design", key="tolerance"))


@dataclass(frozen=True)
class V1Calibration(ParameterSet):
    """The closed-loop calibration of the design rule (chapter 4, pipeline step ``v1_closed_loop``).

    The SMC's switching speed is ``factor * design_v1(law, reference, method=design_method)``:
    ``factor`` is the one of the swept factors with the least mean RMS tracking error over
    ``n_seeds`` reference seeds (``criterion``). ``rms_ratio`` (with its 95 % interval
    ``rms_ratio_low``, ``rms_ratio_high``) is the paired ratio of the RMS error at ``factor``
    to the RMS error at the design itself (factor 1).
    """

    factor: float
    design_method: str = "rms"
    criterion: str = "least mean RMS error over the seeds"
    n_seeds: int = 0
    rms_ratio: float = 1.0
    rms_ratio_low: float = 1.0
    rms_ratio_high: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "factor", positive("factor", self.factor))
        one_of("design_method", self.design_method, DESIGN_METHODS)
        if not isinstance(self.criterion, str) or not self.criterion:
            raise ValueError(f"criterion must be a non-empty string, got {self.criterion!r}")
        object.__setattr__(self, "n_seeds", positive_int("n_seeds", self.n_seeds))
        for name in ("rms_ratio", "rms_ratio_low", "rms_ratio_high"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if not self.rms_ratio_low <= self.rms_ratio <= self.rms_ratio_high:
            raise ValueError(f"rms_ratio {self.rms_ratio} must lie in its interval "
                             f"[{self.rms_ratio_low}, {self.rms_ratio_high}]")

    def switching_speed(self, law: V1Law, reference_position, period: float, velocity=None,
                        acceleration=None) -> np.ndarray:
        """The calibrated switching speed [m/s] per reference run: ``factor * design_v1(...)``."""
        return self.factor * design_v1(law, reference_position, period, velocity, acceleration,
                                       method=self.design_method)
