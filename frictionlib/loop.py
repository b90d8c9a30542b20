"""The compiled closed loop: the whole sample loop of :func:`frictionlib.simulate.simulate` in one numba function.

Per control step ``k`` and run ``b`` it does what the Python reference loop
(:mod:`frictionlib.simulate`) does, with the same floating-point operations in
the same order: measure (noise, then quantisation), estimate (true state,
backward difference with its low-pass, or the 2-/3-state Kalman filter with
the shared precomputed gain sequence), control (the two laws of
:class:`~frictionlib.controllers.base.LawTable`: P/PD plus a precomputed
feedforward, and switching/boundary-layer SMC with an optional per-sample
band; the actuator's force saturation; the divergence guard), add the input disturbance, record, then hold the
force over ``substeps`` plant steps (:func:`frictionlib.plant.plant_step`
and the friction kernel).

Design:

- The friction kernel (common signature ``kernel(params, state, dx, v, h,
  force_out)``) is bound into a copy of the loop as a compile-time global
  (:func:`frictionlib.friction.base.specialise`): one compilation per friction
  model type, cached on disk (``cache=True``), so a fresh process (a new
  chapter kernel) loads it instead of compiling. (Passing the kernel as a
  dispatcher argument compiles the same code, but numba 0.68 cannot reload
  such a function from its cache in a new process: the argument's type is
  tied to the process, so it recompiles every time.)
- Everything that depends only on the reference is precomputed outside the
  loop by the controllers' own ``reset`` (the GMS feedforward, the adaptive
  band schedule), and the Kalman gains by the estimator's covariance
  recursion, which does not depend on the data. Inside the loop each run
  reads its row of per-run numbers, so a batch mixes gains, masses, friction
  rows, laws and estimators freely.
- Only the requested records are stored (``record_index``); the tracking
  error is always stored.
"""
from __future__ import annotations

import numpy as np

from .controllers.base import FC, PD_LAW, RC
from .estimators import BACKWARD_DIFFERENCE, KALMAN
from .friction.base import specialise
from .plant import plant_step

__all__ = ["compiled_loop", "closed_loop", "LOOP_RECORDS"]

#: recordable arrays of the compiled loop, in the order of ``record_index``
LOOP_RECORDS = ("position", "velocity", "feedback_position", "feedback_velocity", "control", "applied_force",
                "friction", "sliding_variable")

_KP, _KD, _M, _LAM, _ETA = RC["proportional_gain"], RC["derivative_gain"], RC["mass"], RC["bandwidth"], \
    RC["reaching_rate"]
_FS, _FSU, _FPU, _V1, _PHI, _LIM = RC["static_friction"], RC["presliding_uncertainty"], \
    RC["sliding_uncertainty"], RC["presliding_velocity"], RC["boundary_layer"], RC["divergence_limit"]
_SAT = RC["force_limit"]
_LAW, _FF, _BAND, _REFREG = FC["law"], FC["feedforward_row"], FC["band_row"], FC["reference_regime"]


def closed_loop(friction_params, friction_state, mass, h, substeps,
                ref_x, ref_v, ref_a,
                law_real, law_flags, feedforward, band,
                est_kind, est_smoothing, kalman_row, kalman_F, kalman_gain, kalman_dim, kalman_B, est_state,
                measured, noise, has_noise, resolution, disturbance, has_disturbance, period,
                x, v, force, record, record_index, error, diverged, last_sliding, status):
    """Run the loop in place (``x, v, force, est_state, diverged, last_sliding`` updated; ``record``/``error`` filled).

    ``kernel`` is the friction kernel, bound by :func:`compiled_loop`.
    ``status`` (2,) ends as ``[-1, -1]``, or ``[k, b]`` of the first non-finite control (the loop stops there).
    """
    batch = x.shape[0]
    n = ref_x.shape[1]
    u_previous = np.zeros(batch)
    applied = np.empty(batch)
    dx = np.empty(batch)
    predicted = np.empty(3)
    for k in range(n):
        for b in range(batch):
            r = b if ref_x.shape[0] > 1 else 0
            xd = ref_x[r, k]
            vd = ref_v[r, k]
            # measure
            y = x[b]
            if measured:
                if has_noise:
                    y = y + noise[b, k]
                else:
                    y = y + 0.0
                if resolution != 0.0:
                    y = resolution * np.rint(y / resolution)
            # estimate
            kind = est_kind[b]
            if kind == BACKWARD_DIFFERENCE:
                raw = 0.0 if k == 0 else (y - est_state[b, 0]) / period
                a = est_smoothing[b]
                est_state[b, 1] = a * est_state[b, 1] + (1.0 - a) * raw
                est_state[b, 0] = y
                x_fb = y
                v_fb = est_state[b, 1]
            elif kind == KALMAN:
                g = kalman_row[b]
                dim = kalman_dim[b]
                for i in range(dim):
                    acc = kalman_F[g, i, 0] * est_state[b, 0]
                    for j in range(1, dim):
                        acc = acc + kalman_F[g, i, j] * est_state[b, j]
                    predicted[i] = acc + kalman_B[b, i] * u_previous[b]
                residual = y - predicted[0]
                for i in range(dim):
                    est_state[b, i] = predicted[i] + residual * kalman_gain[g, k, i]
                x_fb = est_state[b, 0]
                v_fb = est_state[b, 1]
            else:
                x_fb = y
                v_fb = v[b]
            # control
            p = law_real[b]
            s = np.nan
            if law_flags[b, _LAW] == PD_LAW:
                u = p[_KP] * (xd - x_fb) + p[_KD] * (vd - v_fb)
                row = law_flags[b, _FF]
                if row >= 0:
                    u = u + feedforward[row, k]
            else:
                e = x_fb - xd
                edot = v_fb - vd
                s = edot + p[_LAM] * e
                w = vd if law_flags[b, _REFREG] == 1 else v_fb
                row = law_flags[b, _BAND]
                v1 = band[row, k] if row >= 0 else p[_V1]
                if np.abs(w) >= v1:
                    estimate = p[_FS] * np.sign(w)
                    gain = p[_FPU] + p[_M] * p[_ETA]
                else:
                    estimate = 0.0
                    gain = p[_FSU] + p[_M] * p[_ETA]
                if p[_PHI] == 0.0:
                    switch = np.sign(s)
                else:
                    switch = min(max(s / p[_PHI], -1.0), 1.0)
                u = p[_M] * (ref_a[r, k] - p[_LAM] * edot) + estimate - gain * switch
            # the actuator's saturation (an infinite limit leaves u as it is)
            if u > p[_SAT]:
                u = p[_SAT]
            elif u < -p[_SAT]:
                u = -p[_SAT]
            if np.abs(x_fb - xd) > p[_LIM]:
                diverged[b] = True
            if diverged[b]:
                u = 0.0
            if not np.isfinite(u):
                status[0] = k
                status[1] = b
                return
            d = 0.0
            if has_disturbance:
                d = disturbance[b if disturbance.shape[0] > 1 else 0, k]
            applied[b] = u + d
            # record
            error[b, k] = x[b] - xd
            values = (x[b], v[b], x_fb, v_fb, u, applied[b], force[b], s)     # in the order of LOOP_RECORDS
            for i in range(8):
                if record_index[i] >= 0:
                    record[record_index[i], b, k] = values[i]
            u_previous[b] = u
            last_sliding[b] = s
        # hold the force over the plant sub-steps
        for _ in range(substeps):
            for b in range(batch):
                m = mass[b] if mass.shape[0] > 1 else mass[0]
                x[b], v[b], dx[b] = plant_step(x[b], v[b], force[b], applied[b], m, h)
            kernel(friction_params, friction_state, dx, v, h, force)  # noqa: F821 (bound by specialise)


def compiled_loop(model):
    """:func:`closed_loop` compiled for the friction model's kernel."""
    return specialise(closed_loop, type(model).kernel, nogil=True,
                      depends_on=(__name__, "frictionlib.plant", "frictionlib.controllers.base", "frictionlib.estimators"))
