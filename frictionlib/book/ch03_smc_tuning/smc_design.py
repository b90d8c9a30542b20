"""The SMC's friction estimate, uncertainty band and regime limit, derived from the plant's friction.

:func:`derive_smc_variables` states the rule once, from measurements any
plant can supply (the v1 law, the design references, a steady-sliding
experiment, the quasi-static break-away capacity):

- ``v1``: the design law of chapter 4 (``v1_law.json``) evaluated at each
  design reference's equivalent sinusoid
  (:func:`frictionlib.uncertainty_band.design_v1`, method ``"rms"``); the
  largest over the design seeds, so one ``v1`` covers every design run;
- ``F_s``, ``f_p``: over the reference's sliding speeds
  ``v1 <= |v| <= max|xdot_d|`` (after the transient) the steady-sliding
  friction with its junction fluctuation, ``mean +- fluctuation_sigmas*std``,
  spans an interval; ``F_s`` is its centre and ``f_p`` its half-width, so
  ``|f - F_s| <= f_p`` over that range with the smallest ``f_p``;
- ``f_s``: the largest presliding friction, the quasi-static break-away
  capacity plus the viscous force at ``v1``.

:func:`plant_smc_variables` runs those experiments on the asperity plant.
``lambda`` and ``eta`` are chosen by the tuning (:mod:`.tuning`):
:func:`choose_bandwidth` takes the least-error swept ``lambda*T`` inside the
stated range; ``eta`` is the stated reaching rate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.controllers import SlidingModeParams
from frictionlib.friction.base import FrictionModel
from frictionlib.params import jsonable
from frictionlib.references import Reference
from frictionlib.uncertainty_band import V1Law, design_v1
from frictionlib.validation import instance, nonnegative, positive, positive_int
from frictionlib.book.ch02_friction_models.phenomena import SteadySliding, steady_sliding

__all__ = ["SMCVariables", "sliding_mode_params", "sliding_speeds", "FrictionVariables",
           "friction_variables", "derive_smc_variables", "plant_smc_variables", "choose_bandwidth"]

#: the fields of :class:`SMCVariables` stored as arrays
_ARRAYS = ("designed_v1", "speed", "force", "fluctuation", "envelope_low", "envelope_high")


@dataclass(frozen=True, eq=False)
class SMCVariables:
    """The SMC's friction variables and how they were obtained (SI units).

    static_friction ``F_s``, sliding_uncertainty ``f_p``, presliding_uncertainty ``f_s`` [N];
    presliding_velocity ``v1`` [m/s]; design_seeds and designed_v1 (per seed) [m/s];
    law_coefficient: the law's kappa; speed_range ``(v1, max|xdot_d|)`` [m/s];
    speed, force, fluctuation: the steady-sliding experiment (signed speeds) [m/s, N, N];
    envelope_low/high: ``|F| -+ fluctuation_sigmas*std`` per speed [N];
    static_force: the quasi-static break-away capacity [N]; viscous [N s/m].
    """

    static_friction: float
    sliding_uncertainty: float
    presliding_uncertainty: float
    presliding_velocity: float
    design_seeds: tuple
    designed_v1: np.ndarray
    law_coefficient: float
    speed_range: tuple
    fluctuation_sigmas: float
    speed: np.ndarray
    force: np.ndarray
    fluctuation: np.ndarray
    envelope_low: np.ndarray
    envelope_high: np.ndarray
    static_force: float
    viscous: float

    def to_dict(self) -> dict:
        return {name: jsonable(getattr(self, name)) for name in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, d: dict, source: str = "smc_variables.json") -> "SMCVariables":
        missing = sorted(set(cls.__dataclass_fields__) - set(d))
        if missing:
            raise ValueError(f"{source}: missing field(s) {missing}")
        values = {name: d[name] for name in cls.__dataclass_fields__}
        for name in _ARRAYS:
            values[name] = np.asarray(values[name], dtype=float)
        values["design_seeds"] = tuple(values["design_seeds"])
        values["speed_range"] = tuple(values["speed_range"])
        return cls(**values)

    def params(self, mass: float, bandwidth, reaching_rate, boundary_layer=None) -> SlidingModeParams:
        """The SMC parameter set with these friction variables (``bandwidth``/``reaching_rate`` may be (B,) arrays)."""
        return sliding_mode_params(self, mass, bandwidth, reaching_rate, boundary_layer)


def sliding_mode_params(variables, mass: float, bandwidth, reaching_rate, boundary_layer=None) -> SlidingModeParams:
    """The SMC parameter set of the chapter's design from any object holding the four friction variables
    (``static_friction``, ``sliding_uncertainty``, ``presliding_uncertainty``, ``presliding_velocity``):
    the regime decided by the measured velocity, as in the paper."""
    return SlidingModeParams(mass=mass, bandwidth=bandwidth, reaching_rate=reaching_rate,
                             static_friction=variables.static_friction,
                             presliding_uncertainty=variables.presliding_uncertainty,
                             sliding_uncertainty=variables.sliding_uncertainty,
                             presliding_velocity=variables.presliding_velocity,
                             boundary_layer=boundary_layer, regime_velocity="measured")


def sliding_speeds(law: V1Law, reference: Reference, transient: float, points: int) -> tuple[np.ndarray, float, float]:
    """The designed ``v1`` per reference run, the chosen ``v1`` (largest) and the speed grid up to ``max|xdot_d|``."""
    instance("law", law, V1Law)
    instance("reference", reference, Reference)
    points = positive_int("points", points)
    designed = design_v1(law, reference.position, reference.period, reference.velocity, reference.acceleration,
                         method="rms")
    v1 = float(np.max(designed))
    window = reference.t >= nonnegative("transient", transient)
    v_max = float(np.abs(reference.velocity[:, window]).max())
    if not v_max > v1:
        raise ValueError(f"the reference never slides faster than v1 = {v1:.4g} m/s (max |xdot_d| = {v_max:.4g})")
    return designed, v1, v_max


@dataclass(frozen=True)
class FrictionVariables:
    """The SMC's four friction variables: ``F_s, f_p, f_s`` [N] and ``v1`` [m/s]."""

    static_friction: float
    sliding_uncertainty: float
    presliding_uncertainty: float
    presliding_velocity: float


def friction_variables(magnitude, fluctuation, fluctuation_sigmas: float, static_force: float, viscous: float,
                       v1: float) -> FrictionVariables:
    """The rule of the module docstring for ``F_s, f_p, f_s`` [N] at the band ``v1``, from the steady sliding.

    magnitude, fluctuation : ``|F|`` and its junction fluctuation (standard deviation) at the sliding
    speeds ``v1 <= |v| <= max|xdot_d|`` [N] (a deterministic model: fluctuation 0);
    static_force : the quasi-static break-away capacity [N]; viscous [N s/m]; v1 [m/s].
    ``|F| -+ fluctuation_sigmas*std`` spans an interval: ``F_s`` is its centre, ``f_p`` its half-width
    (at least 1e-9 N, so a flat curve still gives a band); ``f_s = static_force + viscous*v1``.
    """
    magnitude = np.asarray(magnitude, dtype=float)
    sigmas = nonnegative("fluctuation_sigmas", fluctuation_sigmas)
    low = magnitude - sigmas * np.asarray(fluctuation, dtype=float)
    high = magnitude + sigmas * np.asarray(fluctuation, dtype=float)
    return FrictionVariables(
        static_friction=float(0.5 * (high.max() + low.min())),
        sliding_uncertainty=max(float(0.5 * (high.max() - low.min())), 1e-9),
        presliding_uncertainty=float(positive("static_force", static_force) + nonnegative("viscous", viscous) * v1),
        presliding_velocity=float(positive("v1", v1)))


def derive_smc_variables(law: V1Law, reference: Reference, seeds, transient: float, steady: SteadySliding,
                         static_force: float, viscous: float, fluctuation_sigmas: float) -> SMCVariables:
    """The rule of the module docstring, from the experiments' results (``steady`` over the sliding speeds)."""
    designed, v1, v_max = sliding_speeds(law, reference, transient, 2)
    instance("steady", steady, SteadySliding)
    sigmas = positive("fluctuation_sigmas", fluctuation_sigmas)
    seeds = tuple(int(s) for s in seeds)
    if len(seeds) != reference.batch:
        raise ValueError(f"seeds must name the {reference.batch} reference runs, got {len(seeds)}")
    # fold both signs onto |F| (the friction is odd in v), then the envelope with the junction fluctuation
    magnitude = np.abs(steady.force)
    low = magnitude - sigmas * steady.fluctuation
    high = magnitude + sigmas * steady.fluctuation
    rule = friction_variables(magnitude, steady.fluctuation, sigmas, static_force, viscous, v1)
    return SMCVariables(static_friction=rule.static_friction, sliding_uncertainty=rule.sliding_uncertainty,
                        presliding_uncertainty=rule.presliding_uncertainty, presliding_velocity=v1, design_seeds=seeds, designed_v1=designed,
                        law_coefficient=float(law.kappa), speed_range=(v1, v_max), fluctuation_sigmas=sigmas,
                        speed=steady.speed, force=steady.force, fluctuation=steady.fluctuation,
                        envelope_low=low, envelope_high=high, static_force=float(static_force),
                        viscous=float(viscous))


def plant_smc_variables(plant: FrictionModel, law: V1Law, reference: Reference, seeds, transient: float,
                        speed_points: int, fluctuation_sigmas: float) -> SMCVariables:
    """:func:`derive_smc_variables` with the plant's own experiments (chapter 2's steady sliding).

    ``plant`` : the book's friction model (``config.friction_model()``, one surface);
    ``speed_points`` log-spaced speeds per sign from ``v1`` to ``max|xdot_d|``;
    the break-away capacity is the model's quasi-static one
    (:meth:`~frictionlib.friction.base.FrictionModel.break_away_force`).
    """
    model = instance("plant", plant, FrictionModel)
    static, viscous = model.break_away_force(), model.viscous_coefficient()
    if static is None or viscous is None:
        raise ValueError(f"{type(model).__name__} states no break-away force or viscous coefficient, which the "
                         "SMC's design rule needs (FrictionModel.break_away_force, .viscous_coefficient)")
    _, v1, v_max = sliding_speeds(law, reference, transient, speed_points)
    magnitudes = np.geomspace(v1, v_max, positive_int("speed_points", speed_points))
    steady = steady_sliding(model, speeds=np.concatenate([-magnitudes[::-1], magnitudes]))
    return derive_smc_variables(law, reference, seeds, transient, steady, float(static[0]), float(viscous[0]),
                                fluctuation_sigmas)


def choose_bandwidth(values, mean_rms, period: float, admissible_range) -> float:
    """The swept ``lambda`` [1/s] of least mean RMS error among those with ``lambda*T`` inside ``admissible_range``."""
    values, mean_rms = np.asarray(values, dtype=float), np.asarray(mean_rms, dtype=float)
    if values.shape != mean_rms.shape or values.ndim != 1:
        raise ValueError(f"values {values.shape} and mean_rms {mean_rms.shape} must be 1-D of one length")
    lo, hi = admissible_range
    products = values * positive("period", period)
    inside = np.flatnonzero((products >= lo - 1e-12) & (products <= hi + 1e-12))
    if not inside.size:
        raise ValueError(f"no swept bandwidth has lambda*T inside {tuple(admissible_range)}")
    return float(values[inside[np.argmin(mean_rms[inside])]])
