"""The sampled closed loop: digital controller, zero-order hold, plant sub-steps.

Per control step ``k`` (time ``t_k = k*T``), for every run of the batch at once:

1. measure: the true position plus optional noise, then optional quantisation
   (:class:`~frictionlib.disturbances.Measurement`);
2. estimate: ``estimator.update(measured_position, u[k-1])`` if an estimator
   is given (``u[-1] = 0``), else the measured position and the *true*
   velocity;
3. ``u[k] = controller(k, position, velocity, reference)``;
4. apply ``u[k] + d[k]`` (``d`` = the optional input disturbance, (B, n) [N]),
   held over ``substeps`` plant steps of ``h = T/substeps`` (the plant step
   :func:`frictionlib.plant.plant_step`: semi-implicit Euler, friction lagged
   one plant step).

Two engines run this loop. ``"compiled"`` (:mod:`frictionlib.loop`) runs the
whole loop in numba; it serves every library controller (P/PD, P(D) +
feedforward, switching and boundary-layer SMC, adaptive SMC, the divergence
guard, stacked controllers), estimator (backward difference, Kalman, stacked)
and friction model. ``"python"`` is the loop below, the readable reference,
which also runs user-written controllers and estimators. ``engine="auto"``
picks the compiled one when every part supports it; the two agree (tested).

Batch size: the largest of the reference batch, the plant's mass / friction
parameter rows, the controller's parameter rows, the disturbance rows and the
measurement seeds; each of them must be 1 (shared) or that size. A single
reference is repeated over the batch (e.g. for a gain sweep).
"""
from __future__ import annotations

import concurrent.futures
from dataclasses import dataclass, field

import numpy as np

from .controllers import Controller
from .disturbances import Measurement
from .estimators import EstimatorTable, StateEstimator
from .loop import LOOP_RECORDS, compiled_loop
from .plant import Plant, advance, check_step
from .references import Reference
from .validation import as_finite_array, positive_int, steps

__all__ = ["Plant", "Measurement", "SimulationResult", "simulate", "RECORDS", "ENGINES"]

#: arrays a :class:`SimulationResult` can hold (``record=`` picks a subset; the error is always kept)
RECORDS = ("reference", "reference_velocity") + LOOP_RECORDS
#: the engines :func:`simulate` can run the loop with (``engine=``)
ENGINES = ("auto", "compiled", "python")


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Closed-loop record; every array is (B, n), sampled at the control instants ``t_k = k*T``.

    An array not asked for with ``simulate(..., record=...)`` is None.

    Attributes
    ----------
    t
        (n,) sample times [s]
    reference
        reference position x_d [m]
    reference_velocity
        xdot_d [m/s]
    position
        true plant position at t_k (before the step k is applied) [m]
    velocity
        true plant velocity at t_k [m/s]
    feedback_position
        the position the controller received at t_k (measured or estimated) [m]
    feedback_velocity
        the velocity the controller received at t_k (estimated; the true one without an estimator) [m/s]
    control
        commanded force u[k], held over [t_k, t_k+1) [N]
    applied_force
        u[k] + input disturbance d[k] [N]
    friction
        plant friction force at t_k (the value the integrator applies
        on the first sub-step of the interval) [N]
    sliding_variable
        the controller's s at t_k [m/s]; NaN if it has none
    tracking_error
        ``x - x_d`` (always kept, see :attr:`error`)
    """

    t: np.ndarray
    reference: np.ndarray | None
    reference_velocity: np.ndarray | None
    position: np.ndarray | None
    velocity: np.ndarray | None
    feedback_position: np.ndarray | None
    feedback_velocity: np.ndarray | None
    control: np.ndarray | None
    applied_force: np.ndarray | None
    friction: np.ndarray | None
    sliding_variable: np.ndarray | None
    tracking_error: np.ndarray | None = field(default=None)

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``x - x_d`` (B, n) [m]."""
        if self.tracking_error is not None:
            return self.tracking_error
        return self.position - self.reference

    @property
    def batch(self) -> int:
        """The number of runs ``B``."""
        return self.error.shape[0]

    @property
    def period(self) -> float:
        """The control period ``T`` [s]."""
        return float(self.t[1] - self.t[0])

    def take(self, runs) -> "SimulationResult":
        """The given runs only (int or sequence of indices)."""
        idx = np.atleast_1d(np.asarray(runs, dtype=int))
        return SimulationResult(self.t, **{name: None if getattr(self, name) is None else getattr(self, name)[idx]
                                           for name in _RUN_FIELDS})


_RUN_FIELDS = RECORDS + ("tracking_error",)


def _batch_size(**sizes: int) -> int:
    batch = max(sizes.values())
    bad = {name: s for name, s in sizes.items() if s not in (1, batch)}
    if bad:
        raise ValueError(f"inconsistent batch sizes (each must be 1 or {batch}): {sizes}")
    return batch


def _initial(name: str, value, default: np.ndarray, batch: int) -> np.ndarray:
    if value is None:
        return np.broadcast_to(default, (batch,)).astype(float).copy()
    arr = np.atleast_1d(as_finite_array(name, value))
    if arr.ndim != 1 or arr.shape[0] not in (1, batch):
        raise ValueError(f"{name} must be a scalar or of shape ({batch},), got {arr.shape}")
    return np.broadcast_to(arr, (batch,)).astype(float).copy()


def _records(record) -> tuple:
    if record is None:
        return RECORDS
    if isinstance(record, str):
        record = (record,)
    try:
        names = tuple(record)
    except TypeError:
        raise TypeError(f"record must be None or a sequence of names from {RECORDS}, got {record!r}") from None
    unknown = [r for r in names if r not in RECORDS + ("error",)]
    if unknown:
        raise ValueError(f"record: unknown name(s) {unknown}; choose from {RECORDS} (the error is always kept)")
    return tuple(r for r in RECORDS if r in names)


def simulate(plant: Plant, controller: Controller, reference: Reference, substeps: int = 10,
             estimator=None, input_disturbance=None, measurement: Measurement | None = None,
             initial_position=None, initial_velocity=None, engine: str = "auto",
             record=None, threads: int = 1) -> SimulationResult:
    """Run the sampled closed loop for every run of the batch (see the module docstring).

    Parameters
    ----------
    plant, controller, reference
        the loop's parts (the controller is reset here)
    substeps
        plant steps per control period (h = T/substeps); h must satisfy the
        integrator's stability limit ``h*sqrt(k/m) < 2`` (:func:`frictionlib.plant.check_step`)
    estimator
        a :class:`~frictionlib.estimators.StateEstimator` or None (true state)
    input_disturbance
        (B, n) or (1, n) force added to u [N], or None
    measurement
        a :class:`~frictionlib.disturbances.Measurement` applied to the position, or None
    initial_position, initial_velocity
        plant start (scalar or (B,));
        default the reference's first sample. The friction starts virgin, at rest.
    engine
        ``"auto"`` (compiled when every part supports it), ``"compiled"`` or ``"python"``
    record
        None (every array of :data:`RECORDS`) or the names to keep; the
        tracking error is always kept, so a large batch need not store 10 arrays
    threads
        compiled engine only: split the batch into this many chunks run in
        parallel threads (the compiled loop releases the GIL); results are identical
    """
    if not isinstance(plant, Plant):
        raise ValueError(f"plant must be a Plant, got {type(plant).__name__}")
    if not isinstance(controller, Controller):
        raise ValueError(f"controller must be a Controller, got {type(controller).__name__}")
    if not isinstance(reference, Reference):
        raise ValueError(f"reference must be a Reference, got {type(reference).__name__}")
    if measurement is not None and not isinstance(measurement, Measurement):
        raise ValueError(f"measurement must be a Measurement or None, got {type(measurement).__name__}")
    if estimator is not None and not (isinstance(estimator, StateEstimator)
                                      or (callable(getattr(estimator, "reset", None))
                                          and callable(getattr(estimator, "update", None)))):
        raise TypeError(f"estimator must be a StateEstimator (reset/update) or None, got {type(estimator).__name__}")
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    names = _records(record)
    substeps = positive_int("substeps", substeps)
    threads = positive_int("threads", threads)
    n = reference.n_samples
    steps(f"a run of {n} control periods with substeps = {substeps}", float(n) * substeps * reference.batch,
          "fewer substeps or a shorter reference")
    sizes = dict(reference=reference.batch, plant_mass=plant.mass.shape[0],
                 plant_friction=plant.friction.n_param_rows, controller=controller.n_param_rows)
    if input_disturbance is not None:
        input_disturbance = np.atleast_2d(as_finite_array("input_disturbance", input_disturbance))
        if input_disturbance.ndim != 2 or input_disturbance.shape[1] != n:
            raise ValueError(f"input_disturbance must have shape (B, {n}), got {input_disturbance.shape}")
        sizes["input_disturbance"] = input_disturbance.shape[0]
    if measurement is not None:
        sizes["measurement_seeds"] = measurement.n_param_rows
    batch = _batch_size(**sizes)
    T = reference.period
    h = T / substeps
    check_step(plant.friction, plant.mass, h)

    x = _initial("initial_position", initial_position, reference.position[:, 0], batch)
    v = _initial("initial_velocity", initial_velocity, reference.velocity[:, 0], batch)
    noise = measurement.noise(batch, n) if measurement is not None else None
    if estimator is not None:
        y0 = x if measurement is None else measurement.quantise(x + noise[:, 0])
        estimator.reset(batch, T, y0.copy())
    laws = estimators = None
    if engine != "python":
        # the compiled loop reads a single reference row for every run: no (B, n) copies for a gain sweep
        controller.reset(batch, reference)
        laws = controller.law_table()
        if estimator is None:
            estimators = EstimatorTable.uniform(batch, 0)
        elif isinstance(estimator, StateEstimator):
            estimators = estimator.estimator_table(n)
        if engine == "compiled" and (laws is None or estimators is None):
            part = "controller" if laws is None else "estimator"
            raise ValueError(f"{part} {type(controller if laws is None else estimator).__name__} has no compiled "
                             "form: use engine='python'")
    if laws is not None and estimators is not None:
        ref = reference
        arrays = _compiled_loop(plant, laws, estimators, ref, substeps, input_disturbance, measurement, noise,
                                x, v, names, threads)
    else:
        ref = reference.broadcast(batch)
        controller.reset(batch, ref)
        arrays = _python_loop(plant, controller, estimator, ref, substeps, input_disturbance, measurement, noise,
                              x, v, names)
    if "reference" in names:
        arrays["reference"] = np.broadcast_to(ref.position, (batch, n))
    if "reference_velocity" in names:
        arrays["reference_velocity"] = np.broadcast_to(ref.velocity, (batch, n))
    return SimulationResult(reference.t, **{name: arrays.get(name) for name in RECORDS},
                            tracking_error=arrays["error"])


def _writable(a, dtype=float) -> np.ndarray:
    """A C-contiguous writable array: one array type per argument, so the loop compiles once per friction model."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()


def _rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Runs ``start:stop`` of a per-run array (an array with one shared row stays whole)."""
    return a if a.shape[0] == 1 else a[start:stop]


def _compiled_loop(plant, laws, estimators, ref, substeps, input_disturbance, measurement, noise, x, v, names,
                   threads=1):
    batch, n = x.shape[0], ref.n_samples
    T = ref.period
    kept = [name for name in LOOP_RECORDS if name in names]
    index = np.array([kept.index(name) if name in kept else -1 for name in LOOP_RECORDS], dtype=np.int64)
    empty = np.zeros((1, 1))
    has_noise = noise is not None and measurement.noise_std != 0
    friction = plant.friction
    # per-run arrays (sliced for a chunk of runs), then arrays shared by all runs
    per_run = dict(state=friction.initial_state(batch), mass=np.array(plant.mass, dtype=float),
                   ref_x=ref.position, ref_v=ref.velocity, ref_a=ref.acceleration,
                   real=_writable(laws.real), flags=_writable(laws.flags, np.int64),
                   kind=_writable(estimators.kind, np.int64), smoothing=_writable(estimators.smoothing),
                   kalman_row=_writable(estimators.kalman_row, np.int64),
                   kalman_dim=_writable(estimators.kalman_dim, np.int64), kalman_B=_writable(estimators.kalman_B),
                   est_state=np.array(estimators.kalman_state, dtype=float),
                   noise=_writable(noise) if has_noise else empty,
                   disturbance=empty if input_disturbance is None else _writable(input_disturbance),
                   x=x, v=v, force=np.zeros(batch), error=np.empty((batch, n)),
                   diverged=np.zeros(batch, dtype=np.bool_), last_sliding=np.full(batch, np.nan))
    feedforward = empty if laws.feedforward is None else _writable(laws.feedforward)
    band = empty if laws.band is None else _writable(laws.band)
    kalman_F, kalman_gain = _writable(estimators.kalman_F), _writable(estimators.kalman_gain)
    run = compiled_loop(friction)
    params = friction.params_tuple()

    def chunk(start, stop):
        r = {k: (tuple(a[start:stop] for a in value) if k == "state" else
                 value if value is empty else _rows(value, start, stop)) for k, value in per_run.items()}
        record = np.empty((len(kept), stop - start, n))
        status = np.full(2, -1, dtype=np.int64)
        run(tuple(_rows(p, start, stop) for p in params), r["state"], r["mass"], T / substeps, substeps,
            r["ref_x"], r["ref_v"], r["ref_a"], r["real"], r["flags"], feedforward, band,
            r["kind"], r["smoothing"], r["kalman_row"], kalman_F, kalman_gain, r["kalman_dim"], r["kalman_B"],
            r["est_state"], measurement is not None, r["noise"], has_noise,
            0.0 if measurement is None else float(measurement.resolution), r["disturbance"],
            input_disturbance is not None, T, r["x"], r["v"], r["force"], record, index, r["error"],
            r["diverged"], r["last_sliding"], status)
        return record, status + np.array([0, start])

    edges = np.linspace(0, batch, min(threads, batch) + 1).astype(int)
    if len(edges) == 2:
        parts = [chunk(0, batch)]
    else:
        with concurrent.futures.ThreadPoolExecutor(len(edges) - 1) as pool:
            parts = list(pool.map(chunk, edges[:-1], edges[1:]))
    for _, status in parts:
        if status[0] >= 0:
            raise ValueError(f"controller returned a non-finite control for runs {[int(status[1])]} at step "
                             f"{int(status[0])} (an unstable loop overflowed?)")
    record = parts[0][0] if len(parts) == 1 else np.concatenate([p[0] for p in parts], axis=1)
    for owner, a, b in laws.owners:
        owner.finish_compiled(per_run["diverged"][a:b], per_run["last_sliding"][a:b])
    for owner, a, b in estimators.owners:
        owner.finish_compiled(per_run["est_state"][a:b])
    out = {name: record[i] for i, name in enumerate(kept)}
    out["error"] = per_run["error"]
    return out


def _python_loop(plant, controller, estimator, ref, substeps, input_disturbance, measurement, noise, x, v, names):
    batch, n = x.shape[0], ref.n_samples
    h = ref.period / substeps
    force = np.zeros(batch)
    state = plant.friction.initial_state(batch)
    mass = np.array(plant.mass, dtype=float)  # writable copy for the compiled integrator
    disturbance = (np.zeros((batch, n)) if input_disturbance is None
                   else np.ascontiguousarray(np.broadcast_to(input_disturbance, (batch, n)), dtype=float))
    rec = {name: np.empty((batch, n)) for name in LOOP_RECORDS if name in names}
    error = np.empty((batch, n))
    u_previous = np.zeros(batch)
    for k in range(n):
        y = x.copy() if measurement is None else measurement.quantise(x + noise[:, k])
        if estimator is None:
            x_fb, v_fb = y, v.copy()
        else:
            x_fb, v_fb = estimator.update(y, u_previous.copy())
            x_fb = np.asarray(x_fb, dtype=float).reshape(batch)
            v_fb = np.asarray(v_fb, dtype=float).reshape(batch)
        u = np.asarray(controller(k, x_fb, v_fb, ref), dtype=float)
        if u.shape != (batch,):
            raise ValueError(f"controller returned shape {u.shape} at step {k}, expected ({batch},)")
        if not np.all(np.isfinite(u)):
            runs = np.flatnonzero(~np.isfinite(u)).tolist()
            raise ValueError(f"controller returned a non-finite control for runs {runs} at step {k} "
                             "(an unstable loop overflowed?)")
        s = getattr(controller, "sliding_variable", None)
        applied = u + disturbance[:, k]
        error[:, k] = x - ref.position[:, k]
        for name, value in (("position", x), ("velocity", v), ("feedback_position", x_fb),
                            ("feedback_velocity", v_fb), ("control", u), ("applied_force", applied),
                            ("friction", force), ("sliding_variable", np.nan if s is None else s)):
            if name in rec:
                rec[name][:, k] = value
        advance(plant.friction, state, x, v, force, applied, mass, h, substeps)
        u_previous = u
    rec["error"] = error
    return rec
