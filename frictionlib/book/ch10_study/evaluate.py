"""One chunk of setups evaluated as the book does it: two batched simulations per chunk.

Every setup of a chunk shares its control period (the plant step and the
sample count follow from it), so a chunk is one batch:

1. **Tuning** (bounded). The admissible gains of P and P+FF are those whose
   sampled linear loop (:func:`frictionlib.stability.zoh_model`: the setup's
   mass, its plant's viscous coefficient, the control period) stays stable
   with ``gain_margin`` times the gain (``settings.gain_bound``): ``Kp <=
   gain_bound_of(setup)``. The tuning grid is ``points`` gains with ratio
   ``ratio`` ending at that bound; each grid gain runs on the tuning seeds
   (one batched simulation for every setup and both schemes) and the tuned gain
   is the grid gain of least mean RMS error among those whose runs stay
   bounded. A setup whose linear loop admits no gain, or whose every grid gain
   diverges, has **no admissible gain** for that scheme: its runs are not
   evaluated (their measures are NaN, so every claim on them has no number).
2. **Evaluation**: on the evaluation seeds, P, P+FF and the switching SMC
   without noise (the paper's Table 2), P+FF and SMC with the setup's input
   disturbance (Table 3), and the SMC with the paper's 0.02 mm boundary layer
   (``Phi = lambda * 0.02 mm``, Figure 9's comparison): one batched simulation.

Every loop's force is saturated at the setup's actuator limit
(:func:`force_limit`, ``settings.actuator``), simulated in the loop
(:class:`frictionlib.controllers.ForceLimit`).

The SMC's variables follow the book's rule on the setup's own plant: ``v1``
is the book's design law (``v1 = kappa f sqrt(A)`` at each reference's
equivalent sinusoid, the largest over the seeds) times the setup's
``v1_factor``; ``F_s``/``f_p`` the centre and half-width of the plant's
steady-sliding friction over ``v1 .. max|xdot_d|``; ``f_s`` the break-away
level plus the viscous force at ``v1``. ``lambda = (lambda*T)/T``, ``eta`` as sampled.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from frictionlib import stats
from frictionlib.controllers import PD, ForceLimit, PDParams, PFeedforward, PFeedforwardParams, SlidingMode, SlidingModeParams, StackedController
from frictionlib.disturbances import gaussian_input_disturbance
from frictionlib.book.loop import error_measures, run_guarded
from frictionlib.book.ch03_smc_tuning.smc_design import friction_variables, sliding_mode_params
from frictionlib.book.schemes import label
from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.friction.gms import GMS, GMSParams
from frictionlib.metrics import total_variation_rate
from frictionlib.stability import zoh_model
from frictionlib.plant import Plant
from frictionlib.references import FilteredRandomParams, Reference, filtered_random
from frictionlib.uncertainty_band import V1Law, design_v1
from frictionlib.book.ch03_smc_tuning.steps import read_smc_variables
from frictionlib.book.ch03_smc_tuning.tuning import TuningProtocol
from frictionlib.book.loop import SETTINGS, LoopSettings

__all__ = ["StudyBase", "AsperityStudyBase", "VALIDATION_ONLY", "base_from_config", "substeps_for",
           "gain_bound_of", "gain_grid", "force_limit", "plant_params", "asperity_params", "plant_friction", "feedforward_params",
           "reference_params", "smc_params", "tune", "P", "PFF", "SMC", "RUNS", "evaluate_chunk",
           "quantities"]


@dataclass(frozen=True)
class StudyBase:
    """What every setup shares, read once from the book's configuration (picklable, sent to the workers).

    gms : the GMS identified in chapter 2 (the study plant before scaling);
    v1_coefficient : kappa of the book's v1 law [m^0.5]; reference_order, ramp_duration : the reference's filter;
    divergence_limit [m]; gain_margin : the book's P margin factor; layer_thickness [m] : the paper's layer;
    settings : the space file's settings.
    """

    gms: GMSParams
    v1_coefficient: float
    reference_order: int
    ramp_duration: float
    divergence_limit: float
    gain_margin: float
    layer_thickness: float
    settings: dict


@dataclass(frozen=True)
class AsperityStudyBase(StudyBase):
    """A :class:`StudyBase` whose loops run on the asperity plant instead of the scaled GMS (the validation).

    asperity : the book's asperity plant (chapter 2, ``data/plant_asperity.json``) before scaling. Each setup's
    plant is it with the setup's factors applied (:func:`asperity_params`); every controller is designed
    exactly as on the GMS plant (the SMC's variables and the feedforward's model from the scaled identified
    GMS, the study's model of the plant), so only the simulated friction changes. A subclass, not a field
    of :class:`StudyBase`, so the study's own record keys (a hash of the base) stay what they were.
    """

    asperity: AsperityParams | None = None


#: settings of the space file that only the validation and the inverse search read (kept out of the base: they do not change a record)
VALIDATION_ONLY = ("validation", "inverse")


def base_from_config(config, space) -> StudyBase:
    """The study's shared inputs from the book's configuration and the space's settings."""

    protocol = TuningProtocol.from_config(config)
    return StudyBase(gms=config.results.identified_gms(),
                     v1_coefficient=read_smc_variables(config.results).law_coefficient,
                     reference_order=config.reference.order, ramp_duration=config.reference.ramp_duration,
                     divergence_limit=config.section(SETTINGS, LoopSettings, key="loop").divergence_limit,
                     gain_margin=protocol.gain_margin, layer_thickness=protocol.layer_error_bound,
                     settings={k: v for k, v in space.settings.items() if k not in VALIDATION_ONLY})


def substeps_for(period: float, plant_step: float) -> int:
    """Plant steps per control period so that ``h`` is about the target plant step (at least 1)."""
    return max(1, int(round(period / plant_step)))


#: the bound search of :func:`gain_bound_of`: candidate gains in units of m/T^2 (ratio about 1.06)
_BOUND_SEARCH = np.geomspace(1e-9, 10.0, 400)


def gain_bound_of(setup: dict, base: StudyBase) -> float:
    """The largest Kp [N/m] whose sampled linear loop (ZOH mass with the plant's viscous term, the setup's
    period) is stable with ``gain_margin`` x Kp, to the search's resolution; 0 if no gain is (no admissible gain)."""
    period, mass = setup["control_period"], setup["mass"]
    margin = float(base.settings["gain_bound"]["gain_margin"])
    z = zoh_model(mass, plant_params(setup, base).sigma2, period)
    A, B = np.asarray(z.A), np.asarray(z.B)
    gains = mass / period ** 2 * _BOUND_SEARCH
    closed = A[None] - B[None, :, :1] * np.stack([margin * gains, np.zeros_like(gains)], axis=1)[:, None, :]
    stable = np.abs(np.linalg.eigvals(closed)).max(axis=1) < 1.0
    if not stable[0]:
        return 0.0
    return float(gains[-1] if stable.all() else gains[int(np.argmin(stable)) - 1])


def gain_grid(base: StudyBase, setup: dict) -> np.ndarray:
    """The tuning grid of Kp [N/m]: ``points`` gains of ratio ``ratio`` ending at :func:`gain_bound_of`
    (empty when no gain is admissible)."""
    bound = gain_bound_of(setup, base)
    g = base.settings["gain_bound"]
    n = int(g["points"])
    if bound <= 0:
        return np.zeros(0)
    return bound * float(g["ratio"]) ** (np.arange(n) - (n - 1.0))


def force_limit(setup: dict, base: StudyBase, reference: Reference) -> float:
    """The setup's actuator limit [N]: ``factor`` x the largest force the reference demands of its plant,
    ``m max|xddot_d| + F_s + c max|xdot_d|`` over the evaluation references (``settings.actuator``)."""
    plant = plant_params(setup, base)
    window = reference.t >= 0.0
    demand = (setup["mass"] * float(np.abs(reference.acceleration[:, window]).max()) + float(np.max(plant.Fs))
              + float(plant.sigma2) * float(np.abs(reference.velocity[:, window]).max()))
    return float(base.settings["actuator"]["factor"]) * demand


def plant_params(setup: dict, base: StudyBase) -> GMSParams:
    g = base.gms
    return dataclasses.replace(g, k=g.k * setup["presliding_stiffness"], Fc=g.Fc * setup["friction_level"],
                               Fs=g.Fs * setup["friction_level"], sigma2=g.sigma2 * setup["viscous"])


def asperity_params(setup: dict, base: AsperityStudyBase) -> AsperityParams:
    """The setup's asperity plant: the book's with its junction stiffnesses times ``presliding_stiffness``,
    every junction length (yield deflections, contact size, gap) times ``friction_level /
    presliding_stiffness`` and the viscous term times ``viscous``.

    Then the presliding stiffness scales by ``presliding_stiffness`` and the static and steady-sliding
    levels by ``friction_level`` (force = stiffness x length in every junction), as the GMS factors scale
    the GMS plant; unlike the GMS, the velocity of the Stribeck-like weakening moves with the lengths
    (it is set by the contact lifetimes, length / speed).
    """
    a = base.asperity
    stiffness, length = setup["presliding_stiffness"], setup["friction_level"] / setup["presliding_stiffness"]
    return dataclasses.replace(a, stiffness_total=a.stiffness_total * stiffness,
                               yield_deflection_min=a.yield_deflection_min * length,
                               yield_deflection_max=a.yield_deflection_max * length,
                               contact_size=a.contact_size * length, gap_mean=a.gap_mean * length,
                               sigma2=a.sigma2 * setup["viscous"])


def plant_friction(setups, base: StudyBase, owners):
    """The friction of the batch's plant, run ``b`` on setup ``owners[b]``: the scaled GMS, or the
    scaled asperity plant for an :class:`AsperityStudyBase`."""
    if getattr(base, "asperity", None) is not None:
        plants = [asperity_params(s, base) for s in setups]
        return AsperityModel([plants[i] for i in owners])
    plants = [plant_params(s, base) for s in setups]
    return GMS([plants[i] for i in owners])


def feedforward_params(setup: dict, base: StudyBase) -> GMSParams:
    """The P+FF's friction model: the plant's own, the identified GMS, or the plant's perturbed."""
    own = plant_params(setup, base)
    model = setup["feedforward_model"]
    if model == "plant":
        return own
    if model == "identified":
        return base.gms
    if model == "perturbed":
        p = float(base.settings["feedforward_perturbation"])
        return dataclasses.replace(own, k=own.k * (1 - p), Fc=own.Fc * (1 + p), Fs=own.Fs * (1 + p))
    raise ValueError(f"feedforward_model must be 'plant', 'identified' or 'perturbed', got {model!r}")


def reference_params(setup: dict, base: StudyBase) -> FilteredRandomParams:
    s = base.settings
    return FilteredRandomParams(cutoff_frequency=setup["reference_cutoff"], order=base.reference_order,
                                rms_amplitude=setup["reference_amplitude"], duration=s["duration"],
                                transient=s["transient"], ramp_duration=base.ramp_duration,
                                seeds=tuple(s["evaluation_seeds"]))


def smc_params(setup: dict, base: StudyBase, reference: Reference, boundary_layer=None) -> SlidingModeParams:
    """The SMC of the module docstring for one setup (``reference``: its evaluation references)."""
    plant = plant_params(setup, base)
    v1 = setup["v1_factor"] * float(np.max(design_v1(V1Law(kappa=base.v1_coefficient), reference.position,
                                                     reference.period, reference.velocity,
                                                     reference.acceleration, method="rms")))
    window = reference.t >= base.settings["transient"]
    v_max = max(float(np.abs(reference.velocity[:, window]).max()), v1)
    force = plant.steady_sliding(np.geomspace(v1, v_max, 64))
    variables = friction_variables(force, 0.0, 1.0, plant.Fs, plant.sigma2, v1)
    lam = setup["bandwidth_period"] / setup["control_period"]
    return sliding_mode_params(variables, setup["mass"], lam, setup["reaching_rate"], boundary_layer)


def _stack_refs(refs, layout) -> Reference:
    """One reference of the rows ``[(setup, row), ...]`` of the per-setup references."""
    take = lambda name: np.stack([getattr(refs[i], name)[r] for i, r in layout])  # noqa: E731
    return Reference(refs[0].t, take("position"), take("velocity"), take("acceleration"))


def _simulate(setups, base, parts, refs, layout, limits, disturbance=None, record=()):
    """One guarded batched simulation of the stacked ``parts`` [(controller, runs)] on the per-run plant,
    every run's force saturated at its ``limits`` [N] (one per run)."""
    period = setups[0]["control_period"]
    owners = [i for i, _ in layout]
    plant = Plant(np.array([setups[i]["mass"] for i in owners]), plant_friction(setups, base, owners))
    controller = ForceLimit(StackedController([c for c, _ in parts], [n for _, n in parts]), np.asarray(limits))
    result, diverged = run_guarded(plant, controller, _stack_refs(refs, layout), base.divergence_limit,
                                   substeps_for(period, base.settings["plant_step"]), record=record,
                                   input_disturbance=disturbance)
    rms, mx = error_measures(result, diverged, base.settings["transient"])
    return result, rms, mx


def _feedforward(setups, base, owners, gains, period):
    substeps = substeps_for(period, base.settings["plant_step"])
    ff = [feedforward_params(s, base) for s in setups]
    return PFeedforward(PFeedforwardParams(np.asarray(gains, dtype=float), 0.0,
                                           mass=np.array([setups[i]["mass"] for i in owners]),
                                           friction_substeps=substeps), GMS([ff[i] for i in owners]))


def tune(setups, base, limits) -> list[dict]:
    """Stage 1 of the module docstring for a chunk (``limits``: each setup's actuator limit [N]).

    Per setup: ``bound`` (:func:`gain_bound_of`) and per scheme ``<scheme>`` the tuned Kp (NaN: no admissible
    gain), ``<scheme>.admissible``, ``<scheme>.grid_index`` (-1 without a gain; ``points - 1`` is the bound).
    """
    period = setups[0]["control_period"]
    seeds = list(base.settings["tuning_seeds"])
    S = len(seeds)
    grids = [gain_grid(base, s) for s in setups]
    layout, gains, starts = [], [], []
    for i, g in enumerate(grids):
        starts.append(len(layout))
        for k in g:
            layout += [(i, r) for r in range(S)]
            gains += [k] * S
    n = len(layout)
    rms = np.zeros(0)
    if n:
        refs = [filtered_random(dataclasses.replace(reference_params(s, base), seeds=tuple(seeds)), period=period)
                for s in setups]
        owners = [i for i, _ in layout]
        gains = np.array(gains)
        run_limits = np.array([limits[i] for i in owners])
        parts = [(PD(PDParams(gains, 0.0)), n), (_feedforward(setups, base, owners, gains, period), n)]
        _, rms, _ = _simulate(setups, base, parts, refs, layout + layout, np.concatenate([run_limits, run_limits]))
    out = []
    for i, s in enumerate(setups):
        G = grids[i].size
        pick = {"bound": gain_bound_of(s, base)}
        for j, scheme in enumerate((P, PFF)):
            k = -1
            if G:
                block = rms[j * n + starts[i]: j * n + starts[i] + G * S].reshape(G, S)
                bounded = np.isfinite(block).all(axis=1)
                if bounded.any():
                    k = int(np.argmin(np.where(bounded, block.mean(axis=1), np.inf)))
            pick[scheme] = float(grids[i][k]) if k >= 0 else math.nan
            pick[f"{scheme}.admissible"] = k >= 0
            pick[f"{scheme}.grid_index"] = k
        out.append(pick)
    return out


#: the runs of the evaluation stage, per setup, in order (name, scheme, disturbed)
#: the study's schemes by their labels in the scheme table (the names of the record's runs and quantities)
P, PFF, SMC = (label(key) for key in ("P", "P_feedforward", "SMC"))
RUNS = ((P, P, False), (PFF, PFF, False), (SMC, SMC, False),
        (f"{PFF}.noisy", PFF, True), (f"{SMC}.noisy", SMC, True), (f"{SMC}.layer", SMC, False))


def _nominal_force(setup, base, ref: Reference) -> np.ndarray:
    """Mean |nominal control force| per evaluation run: the setup's inverse model ``m xddot_d + f(x_d)`` [N]."""
    c = _feedforward([setup], base, [0] * ref.batch, np.zeros(ref.batch), ref.period)
    c.reset(ref.batch, ref)
    window = ref.t >= base.settings["transient"]
    return np.mean(np.abs(c.feedforward[:, window]), axis=1)


def evaluate_chunk(setups, base: StudyBase) -> list[dict]:
    """Both stages for a chunk of setups of one control period: one record of measures per setup."""
    periods = {s["control_period"] for s in setups}
    if len(periods) != 1:
        raise ValueError(f"a chunk must share one control period, got {sorted(periods)}")
    period = periods.pop()
    seeds = list(base.settings["evaluation_seeds"])
    S = len(seeds)
    refs = [filtered_random(reference_params(s, base), period=period) for s in setups]
    limits = [force_limit(s, base, r) for s, r in zip(setups, refs)]
    tuned = tune(setups, base, limits)
    n = refs[0].n_samples
    smc = [smc_params(s, base, r) for s, r in zip(setups, refs)]
    parts, layout, noise = [], [], []
    for i, s in enumerate(setups):
        std = s["noise_fraction"] * _nominal_force(s, base, refs[i])
        bandwidth = None if s["noise_bandwidth"] >= 0.25 / period else s["noise_bandwidth"]
        d = gaussian_input_disturbance(std, n, period, base.settings["disturbance_seeds"], bandwidth=bandwidth)
        for name, scheme, disturbed in RUNS:
            gain = tuned[i].get(scheme, 0.0)
            gain = gain if math.isfinite(gain) else 0.0        # no admissible gain: run, then drop (NaN)
            if scheme == P:
                c = PD(PDParams(np.full(S, gain), 0.0))
            elif scheme == PFF:
                c = _feedforward([s], base, [0] * S, np.full(S, gain), period)
            else:
                layer = smc[i].bandwidth * base.layer_thickness if name == "SMC.layer" else None
                c = SlidingMode(dataclasses.replace(smc[i], boundary_layer=layer))
            parts.append((c, S))
            layout += [(i, r) for r in range(S)]
            noise.append(d if disturbed else np.zeros_like(d))
    result, rms, mx = _simulate(setups, base, parts, refs, layout, [limits[i] for i, _ in layout],
                                disturbance=np.concatenate(noise), record=("control",))
    tv = total_variation_rate(result.control, period, base.settings["transient"])
    records = []
    per = len(RUNS) * S
    for i, s in enumerate(setups):
        runs = {}
        for j, (name, scheme, _) in enumerate(RUNS):
            a = i * per + j * S
            runs[name] = {"rms": rms[a:a + S].tolist(), "max": mx[a:a + S].tolist(), "tv": tv[a:a + S].tolist()}
            if scheme in (P, PFF) and not tuned[i][f"{scheme}.admissible"]:
                runs[name] = {m: [math.nan] * S for m in ("rms", "max", "tv")}
        records.append({"tuned": tuned[i], "force_limit": limits[i], "v1": float(smc[i].presliding_velocity),
                        "static_friction": float(smc[i].static_friction), "runs": runs})
    return records


# ---------------------------------------------------------------------------------------------
# the scorecard's quantities of one setup

def _interval(values) -> tuple:
    x = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(x)):
        return (math.inf, math.nan, math.nan)
    return stats.interval(x)


def _ratio(a, b) -> tuple:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(b > 0)):
        return (math.nan, math.nan, math.nan)
    return stats.paired_ratio(a, b)


def quantities(record: dict) -> dict:
    """The scorecard quantities (the names of ``data/scorecard.json``'s ``ours``) of one evaluated setup."""
    r = record["runs"]
    q = {}
    for name in (P, PFF, SMC):
        for m in ("rms", "max"):
            q[f"table2.{name}.{m}"] = _interval(r[name][m])
    q[f"table2.ratio.{P}/{SMC}.rms"] = _ratio(r[P]["rms"], r[SMC]["rms"])
    q[f"table2.ratio.{PFF}/{SMC}.rms"] = _ratio(r[PFF]["rms"], r[SMC]["rms"])
    for name in (PFF, SMC):
        for m in ("rms", "max"):
            q[f"table3.{name}.ratio_{m}"] = _ratio(r[f"{name}.noisy"][m], r[name][m])
            q[f"table3.{name}.{m}"] = _interval(r[f"{name}.noisy"][m])
    with np.errstate(invalid="ignore", divide="ignore"):        # NaN: no admissible P+FF gain
        a = np.asarray(r[f"{PFF}.noisy"]["rms"]) / np.asarray(r[PFF]["rms"])
        b = np.asarray(r[f"{SMC}.noisy"]["rms"]) / np.asarray(r[SMC]["rms"])
        both = a / b
    q[f"table3.ratio.{PFF}/{SMC}"] = _interval(both) if np.all(np.isfinite(both)) else (math.nan,) * 3
    layer = f"{SMC}.layer"
    q["bl.rms"] = _interval(r[layer]["rms"])
    q["bl.max"] = _interval(r[layer]["max"])
    q["bl.ratio_rms"] = _ratio(r[layer]["rms"], r[SMC]["rms"])
    q["bl.ratio_max"] = _ratio(r[layer]["max"], r[SMC]["max"])
    q["bl.chattering_ratio"] = _ratio(r[layer]["tv"], r[SMC]["tv"])
    first = {k: r[k]["rms"][0] for k in (P, PFF, SMC)}
    no_gain = any(math.isnan(x) for x in first.values())          # a scheme without an admissible gain
    q["fig7.drawn"] = (math.nan,) if no_gain else (float(first[P] >= max(first.values()) and math.isfinite(first[P])),)
    ff, smc = r[f"{PFF}.noisy"]["rms"][0] / r[PFF]["rms"][0], r[f"{SMC}.noisy"]["rms"][0] / r[SMC]["rms"][0]
    q["fig8.drawn"] = (math.nan,) if math.isnan(ff) else (float(bool(ff > smc)),)
    return {k: tuple(float(x) for x in v) + (math.nan,) * (3 - len(v)) for k, v in q.items()}
