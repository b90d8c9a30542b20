"""Linear analysis of the sampled loop with python-control: ZOH plant model, P/PD loop, poles, M_s, margins.

The linear plant is the mass with only its viscous friction, ``m*xddot = w - c*xdot``,
the force ``w`` held over each control period ``T`` (zero-order hold). Two
discrete models of it:

- :func:`zoh_model`: python-control's exact ZOH discretisation
  (``control.c2d(..., "zoh")``) of the continuous mass, state ``(x, v)``;
- :func:`sampled_plant`: the exact one-period map of the *simulated* plant,
  :func:`frictionlib.plant.period_map` (``substeps`` semi-implicit Euler
  steps with the friction lagged one step), state ``(x, v, F)``.

They differ by the integrator's own error, of order ``h = T/substeps``:
under a held force the sub-stepped scheme moves the mass by
``T^2/(2m) * (1 + 1/substeps)`` per period instead of ``T^2/(2m)`` (the
velocity update comes before the position update), and the viscous force
acts one plant step late. ``tests/test_stability.py`` states the size. The
loop analysis uses :func:`sampled_plant`, because it is the plant the book
simulates.

The P/PD loop is ``w = -Kp*x - Kd*v`` (the reference does not change the
poles). :func:`spectral_radius` < 1 means stable; :func:`sensitivity_peak`
``M_s = max_w |1/(1 + L(e^{jwT}))|`` with ``L(z) = [Kp, Kd, 0] (zI - A)^-1 B``
(``1/M_s`` is the smallest distance of the Nyquist curve to -1, so
``M_s <= 2`` gives a gain margin >= 2 and a phase margin >= 29 deg);
:func:`margins` gives python-control's gain and phase margins.
"""
from __future__ import annotations

import control
import numpy as np

from .plant import period_map
from .validation import allocation, as_finite_array, finite, nonnegative, positive, positive_int

__all__ = ["zoh_model", "sampled_plant", "loop_gain", "closed_loop_poles", "spectral_radius", "sensitivity_peak",
           "margins", "linear_margin_ok", "LOOP_ARGUMENTS"]

#: the keyword arguments (``**loop``) that describe the sampled linear loop to the functions below
LOOP_ARGUMENTS = ("mass", "viscous", "period", "substeps")


def zoh_model(mass: float, viscous: float, period: float) -> control.StateSpace:
    """python-control's ZOH discretisation of ``m*xddot = w - c*xdot``; state ``(x, v)``, outputs ``(x, v)``."""
    mass, period = positive("mass", mass), positive("period", period)
    viscous = nonnegative("viscous", viscous)
    continuous = control.ss([[0.0, 1.0], [0.0, -viscous / mass]], [[0.0], [1.0 / mass]], np.eye(2), np.zeros((2, 1)))
    with np.errstate(over="ignore", invalid="ignore"):
        discrete = control.c2d(continuous, period, "zoh")
    if not (np.all(np.isfinite(discrete.A)) and np.all(np.isfinite(discrete.B))):
        raise ValueError(f"the ZOH model overflows for mass = {mass:g} kg, viscous = {viscous:g} N s/m and "
                         f"period = {period:g} s: out of any physical range")
    return discrete


def sampled_plant(mass: float, viscous: float, period: float, substeps: int) -> control.StateSpace:
    """The simulated plant over one control period as a discrete python-control system; state ``(x, v, F)``.

    Every function below takes these four loop arguments as keywords (``**loop``).
    """
    A, B = period_map(mass, viscous, period, substeps)
    return control.ss(A, B[:, None], np.eye(3)[:2], np.zeros((2, 1)), period)


def loop_gain(proportional_gain: float, derivative_gain: float = 0.0, **loop) -> control.StateSpace:
    """``L(z) = [Kp, Kd, 0] (zI - A)^-1 B`` of the PD loop on :func:`sampled_plant` (``loop``: mass, viscous, ...)."""
    K = np.array([[finite("proportional_gain", proportional_gain), finite("derivative_gain", derivative_gain), 0.0]])
    plant = sampled_plant(**loop)
    return control.ss(plant.A, plant.B, K, np.zeros((1, 1)), plant.dt)


def closed_loop_poles(proportional_gain: float, derivative_gain: float = 0.0, **loop) -> np.ndarray:
    """Poles of the sampled PD loop (python-control ``feedback`` of the loop gain)."""
    return control.feedback(loop_gain(proportional_gain, derivative_gain, **loop), 1).poles()


def _gains(proportional_gain, derivative_gain):
    kp = as_finite_array("proportional_gain", proportional_gain)
    kd = as_finite_array("derivative_gain", derivative_gain)
    try:
        kp, kd = np.broadcast_arrays(kp, kd)
    except ValueError:
        raise ValueError(f"proportional_gain {kp.shape} and derivative_gain {kd.shape} must broadcast") from None
    return kp, kd


def spectral_radius(proportional_gain, derivative_gain=0.0, **loop) -> np.ndarray:
    """Spectral radius of the sampled PD loop ``w = -Kp*x - Kd*v`` (< 1: stable), broadcast over the gains."""
    kp, kd = _gains(proportional_gain, derivative_gain)
    plant = sampled_plant(**loop)
    K = np.stack([kp.ravel(), kd.ravel(), np.zeros(kp.size)], axis=1)
    closed = plant.A[None] - plant.B[None, :, :1] * K[:, None, :]
    return np.abs(np.linalg.eigvals(closed)).max(axis=1).reshape(kp.shape)


def sensitivity_peak(proportional_gain, derivative_gain=0.0, frequency_points: int = 4000, **loop) -> np.ndarray:
    """``M_s = max_w |1/(1 + L(e^{jwT}))|`` of the sampled PD loop, broadcast over the gains.

    On ``frequency_points`` log-spaced frequencies from 1e-3/T to the Nyquist
    frequency pi/T, ``L`` from python-control's frequency response of the
    plant. Meaningful for a stable loop only (check :func:`spectral_radius`).
    """
    plant = sampled_plant(**loop)
    period = plant.dt
    frequency_points = positive_int("frequency_points", frequency_points)
    allocation(f"a frequency response on frequency_points = {frequency_points}", frequency_points, "fewer points")
    w = np.geomspace(1e-3 / period, np.pi / period, frequency_points)
    response = plant(np.exp(1j * w * period))                 # (2 outputs, 1 input, nw): x and v per unit force
    G = response[:, 0, :]
    kp, kd = _gains(proportional_gain, derivative_gain)
    L = G[0][None, :] * kp.ravel()[:, None] + G[1][None, :] * kd.ravel()[:, None]
    return np.abs(1.0 / (1.0 + L)).max(axis=1).reshape(kp.shape)


def margins(proportional_gain: float, derivative_gain: float = 0.0, **loop) -> dict:
    """python-control's ``stability_margins`` of the loop gain: gain margin, phase margin [deg], their frequencies.

    The plant's pole at ``z = 1`` (the free mass) puts a spurious phase
    crossover at ``w = 0``; the smallest margins over the crossovers above 0 are returned (inf if none).
    Margins are those of a P/PD loop: ``proportional_gain`` must be > 0 and ``derivative_gain`` >= 0 (with a
    gain <= 0 the loop on the free mass is unstable and has no margin to state).

    Raises
    ------
    TypeError, ValueError
        a gain not a finite number or out of these ranges; a loop argument out of range
    """
    positive("proportional_gain", proportional_gain)
    nonnegative("derivative_gain", derivative_gain)
    try:
        gm, pm, sm, wpc, wgc, wms = control.stability_margins(loop_gain(proportional_gain, derivative_gain, **loop),
                                                              returnall=True)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"no margins for proportional_gain = {proportional_gain:g} and derivative_gain = "
                         f"{derivative_gain:g} on this loop ({exc}): out of any physical range") from None
    gm, wpc = np.atleast_1d(gm), np.atleast_1d(wpc)
    pm, wgc = np.atleast_1d(pm), np.atleast_1d(wgc)
    keep_g, keep_p = wpc > 0, wgc > 0
    gain = float(np.min(gm[keep_g])) if keep_g.any() else float("inf")
    phase = float(np.min(pm[keep_p])) if keep_p.any() else float("inf")
    return {"gain_margin": gain, "phase_margin_deg": phase, "stability_margin": float(np.min(sm)) if np.size(sm) else float("inf"),
            "phase_crossover_rad_s": float(wpc[keep_g][np.argmin(gm[keep_g])]) if keep_g.any() else float("nan"),
            "gain_crossover_rad_s": float(wgc[keep_p][np.argmin(pm[keep_p])]) if keep_p.any() else float("nan")}


def linear_margin_ok(proportional_gain, derivative_gain, max_sensitivity: float, frequency_points: int = 4000,
                     **loop) -> np.ndarray:
    """True where the sampled linear PD loop is stable with a sensitivity peak ``M_s <= max_sensitivity``."""
    stable = spectral_radius(proportional_gain, derivative_gain, **loop) < 1.0
    peak = sensitivity_peak(proportional_gain, derivative_gain, frequency_points, **loop)
    return stable & (peak <= max_sensitivity)
