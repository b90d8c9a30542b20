"""Tracking-error, chattering and effort measures of closed-loop runs.

Every measure takes a signal sampled at the control period ``T``, shape
``(B, n)`` (or ``(n,)``), works along the last axis and returns one value per
run (shape ``(B,)``, or a scalar for a 1-D signal). The first ``transient``
seconds are left out: only samples with ``t_k = k*T >= transient`` count.

- :func:`rms_error`, :func:`max_error`: RMS and maximum of ``|e|`` [m].
- :func:`control_effort`: RMS of the control ``u`` [N].
- :func:`total_variation_rate`: ``sum |u[k+1] - u[k]|`` divided by the window
  length [N/s]; a sign-switching control of amplitude ``K`` that flips every
  sample scores ``2K/T``.
- :func:`high_frequency_power`: the mean-square of ``u`` above a stated
  frequency [N^2], from Welch's power spectral density (Hann window,
  segments of ``segment_length`` samples, default 1024 = 1.024 s at 1 kHz,
  50 % overlap, mean removed per segment), integrated over the bins strictly
  above the frequency.
- :func:`summary`: all of them for every run of a
  :class:`~frictionlib.simulate.SimulationResult`, as a pandas DataFrame.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import scipy.signal

from .validation import as_finite_array, instance, nonnegative, positive, positive_int

__all__ = ["rms_error", "max_error", "control_effort", "total_variation_rate", "high_frequency_power", "summary",
           "CHATTER_FREQUENCY", "SEGMENT_LENGTH"]

#: default frequency above which control power counts as chattering [Hz]
#: (25 times the 2 Hz reference bandwidth, a tenth of the 500 Hz Nyquist frequency at 1 kHz)
CHATTER_FREQUENCY = 50.0
#: default Welch segment length [samples]
SEGMENT_LENGTH = 1024
#: the largest magnitude a signal may hold here (its square, in an RMS or a PSD, must not overflow)
LARGEST_VALUE = 1e150


def _window(name: str, signal, period: float, transient: float) -> tuple[np.ndarray, float]:
    x = as_finite_array(name, signal)
    if x.ndim not in (1, 2):
        raise ValueError(f"{name} must have shape (n,) or (B, n), got {x.shape}")
    if x.shape[-1] < 2 or (x.ndim == 2 and x.shape[0] == 0):
        raise ValueError(f"{name} must hold at least 2 samples per run, got shape {x.shape}")
    if np.max(np.abs(x)) > LARGEST_VALUE:
        raise ValueError(f"{name} holds {np.max(np.abs(x)):.3g}, beyond the {LARGEST_VALUE:.0e} these measures "
                         "can square without overflow")
    period = positive("period", period)
    transient = nonnegative("transient", transient)
    n = x.shape[-1]
    skipped = transient / period                 # inf for a period that underflows: refused below
    start = int(np.ceil(skipped - 1e-9)) if skipped < n else n
    if n - start < 2:
        raise ValueError(f"transient ({transient} s) must leave at least 2 of the {n} samples "
                         f"(record length {(n - 1) * period} s)")
    return x[..., start:], period


def rms_error(error, period: float, transient: float = 0.0):
    """RMS of the tracking error after the transient [m]."""
    e, _ = _window("error", error, period, transient)
    return np.sqrt(np.mean(e ** 2, axis=-1))


def max_error(error, period: float, transient: float = 0.0):
    """Maximum absolute tracking error after the transient [m]."""
    e, _ = _window("error", error, period, transient)
    return np.max(np.abs(e), axis=-1)


def control_effort(control, period: float, transient: float = 0.0):
    """RMS of the control force after the transient [N]."""
    u, _ = _window("control", control, period, transient)
    return np.sqrt(np.mean(u ** 2, axis=-1))


def total_variation_rate(control, period: float, transient: float = 0.0):
    """Total variation of the control per second after the transient [N/s]."""
    u, T = _window("control", control, period, transient)
    return np.sum(np.abs(np.diff(u, axis=-1)), axis=-1) / ((u.shape[-1] - 1) * T)


def high_frequency_power(control, period: float, frequency: float = CHATTER_FREQUENCY,
                         transient: float = 0.0, segment_length: int = SEGMENT_LENGTH):
    """Mean-square of the control above ``frequency`` [N^2] (Welch PSD integrated over f > frequency)."""
    u, T = _window("control", control, period, transient)
    frequency = positive("frequency", frequency)
    if not frequency * T > np.finfo(float).tiny:
        raise ValueError(f"frequency ({frequency:g} Hz) times period ({T:g} s) underflows")
    if frequency >= 0.5 / T:
        raise ValueError(f"frequency must be below the Nyquist frequency {0.5 / T} Hz (period {T} s), got {frequency}")
    segment_length = positive_int("segment_length", segment_length)
    nperseg = min(segment_length, u.shape[-1])
    f, psd = scipy.signal.welch(u, fs=1.0 / T, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
                                detrend="constant", scaling="density", axis=-1)
    df = f[1] - f[0]
    return np.sum(psd[..., f > frequency], axis=-1) * df


def summary(result, transient: float, chatter_frequency: float = CHATTER_FREQUENCY) -> pd.DataFrame:
    """One row per run of ``result``: error, effort and chattering measures (SI units, named in the columns).

    Columns: ``rms_error_m``, ``max_error_m``, ``control_rms_N``,
    ``control_tv_N_per_s``, ``control_hf_power_N2`` (above ``chatter_frequency``).

    Raises
    ------
    TypeError
        ``result`` not a :class:`~frictionlib.simulate.SimulationResult`
    """
    from .simulate import SimulationResult

    instance("result", result, SimulationResult)
    T = result.period
    e, u = result.error, result.control
    return pd.DataFrame({
        "rms_error_m": rms_error(e, T, transient),
        "max_error_m": max_error(e, T, transient),
        "control_rms_N": control_effort(u, T, transient),
        "control_tv_N_per_s": total_variation_rate(u, T, transient),
        "control_hf_power_N2": high_frequency_power(u, T, chatter_frequency, transient),
    }, index=pd.RangeIndex(result.batch, name="run"))
