"""The book's one closed loop: the plant built from the configuration, guarded batched runs.

:class:`TrackingLoop` holds everything a run needs, explicitly: the plant
(:class:`~frictionlib.plant.Plant`, the book's mass on the book's friction
model, :meth:`frictionlib.book.config.BookConfig.book_plant`), the
feedforward's friction estimate (the GMS identified in chapter 2, read by the
caller from ``config.results``), the reference parameters and the loop timing
of ``config.setup``, and the divergence limit of the loop settings
(``data/tracking.json``, entry ``loop``). Every chapter's experiment takes a
loop (chapter 5's Monte Carlo pairs, chapter 6's layer sweep, chapter 8's
held-out references, chapter 9's real friction, the study's setups), so
another plant runs through the same code. The compared schemes are
:mod:`frictionlib.book.schemes`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from frictionlib.controllers import Controller, DivergenceGuard, PFeedforwardParams, build_controller
from frictionlib.friction.base import FrictionModel
from frictionlib.metrics import max_error, rms_error
from frictionlib.params import ParameterSet
from frictionlib.plant import Plant
from frictionlib.references import FilteredRandomParams, Reference, filtered_random
from frictionlib.simulate import SimulationResult, simulate
from frictionlib.validation import instance, positive, positive_int

__all__ = ["SETTINGS", "LoopSettings", "TrackingLoop", "run_guarded", "error_measures", "loop_settings"]

#: the section of the loop settings (``data/tracking.json``)
SETTINGS = "tracking"


@dataclass(frozen=True)
class LoopSettings(ParameterSet):
    """divergence_limit : ``|x - x_d|`` [m] beyond which a run counts as diverged;
    threads : threads of each batched simulation (results do not depend on it)."""

    divergence_limit: float
    threads: int

    def __post_init__(self):
        object.__setattr__(self, "divergence_limit", positive("divergence_limit", self.divergence_limit))
        object.__setattr__(self, "threads", positive_int("threads", self.threads))


@dataclass(frozen=True, eq=False)
class TrackingLoop:
    """The sampled tracking loop of the chapter (see the module docstring).

    plant : the plant; friction_estimate : the feedforward's friction model;
    reference_params : the filtered random reference (its seeds are the design seeds);
    period : control period T [s]; substeps : plant steps per period;
    divergence_limit [m]; threads : threads per batched simulation
    """

    plant: Plant
    friction_estimate: FrictionModel
    reference_params: FilteredRandomParams
    period: float
    substeps: int
    divergence_limit: float
    threads: int = 1

    def __post_init__(self):
        instance("plant", self.plant, Plant)
        instance("friction_estimate", self.friction_estimate, FrictionModel)
        instance("reference_params", self.reference_params, FilteredRandomParams)
        object.__setattr__(self, "period", positive("period", self.period))
        object.__setattr__(self, "substeps", positive_int("substeps", self.substeps))
        object.__setattr__(self, "divergence_limit", positive("divergence_limit", self.divergence_limit))
        object.__setattr__(self, "threads", positive_int("threads", self.threads))

    @classmethod
    def from_config(cls, config, friction_estimate: FrictionModel, substeps: int | None = None,
                    plant: Plant | None = None) -> "TrackingLoop":
        """The book's loop: the book's plant (or ``plant``) on ``config.setup``'s timing (``substeps`` overrides)."""
        settings = loop_settings(config)
        return cls(plant=config.book_plant() if plant is None else instance("plant", plant, Plant),
                   friction_estimate=friction_estimate, reference_params=config.reference,
                   period=config.setup.control_period,
                   substeps=config.setup.substeps if substeps is None else substeps,
                   divergence_limit=settings.divergence_limit, threads=settings.threads)

    @property
    def mass(self) -> float:
        """The plant mass [kg] (one mass for every run)."""
        if self.plant.mass.size != 1:
            raise ValueError("the tracking loop needs one plant mass for every run")
        return float(self.plant.mass[0])

    @property
    def viscous(self) -> float:
        """The plant's viscous friction coefficient [N s/m] (what the linear loop analysis keeps of the friction)."""
        viscous = self.plant.friction.viscous_coefficient()
        if viscous is None or np.size(viscous) != 1:
            raise ValueError(f"{type(self.plant.friction).__name__} states no single viscous coefficient "
                             "(FrictionModel.viscous_coefficient)")
        return float(np.ravel(viscous)[0])

    @property
    def linear_loop(self) -> dict:
        """The keyword arguments of :mod:`frictionlib.stability` for this loop (mass, viscous, period, substeps)."""
        return {"mass": self.mass, "viscous": self.viscous, "period": self.period, "substeps": self.substeps}

    @property
    def transient(self) -> float:
        """The start window left out of every error measure [s]."""
        return self.reference_params.transient

    @property
    def design_seeds(self) -> tuple:
        return self.reference_params.seeds

    def reference(self, seeds) -> Reference:
        """The filtered random reference, one run per seed."""
        return filtered_random(self.reference_params, seeds=seeds, period=self.period)

    def controller(self, params) -> Controller:
        """The controller of a parameter set (the registry's); a feedforward gets this loop's friction estimate."""
        context = {"friction_estimate": self.friction_estimate} if isinstance(params, PFeedforwardParams) else {}
        return build_controller(params, **context)

    def with_substeps(self, substeps: int) -> "TrackingLoop":
        return dataclasses.replace(self, substeps=substeps)

    def run(self, controller: Controller, reference: Reference, record=(), initial_position=None
            ) -> tuple[SimulationResult, np.ndarray]:
        """One batched, guarded simulation: (result, diverged (B,))."""
        return run_guarded(self.plant, controller, reference, self.divergence_limit, self.substeps,
                           record=record, initial_position=initial_position, threads=self.threads)

    def errors(self, result: SimulationResult, diverged) -> tuple[np.ndarray, np.ndarray]:
        """RMS and maximum error (B,) [m] after the transient, +inf for diverged runs."""
        return error_measures(result, diverged, self.transient)


def loop_settings(config) -> LoopSettings:
    """The loop settings of the configuration (``tracking.json``, entry ``loop``): the one divergence limit."""
    return config.section(SETTINGS, LoopSettings, key="loop")


def run_guarded(plant: Plant, controller: Controller, reference: Reference, limit: float, substeps: int,
                **simulate_options) -> tuple[SimulationResult, np.ndarray]:
    """Simulate ``controller`` on ``plant`` behind a :class:`~frictionlib.controllers.DivergenceGuard`.

    Returns ``(result, diverged)`` with ``diverged`` (B,) the runs whose error
    exceeded ``limit`` [m] (their control is 0 from then on).
    """
    guard = DivergenceGuard(controller, limit)
    result = simulate(plant, guard, reference, substeps=substeps, **simulate_options)
    return result, guard.diverged.copy()


def error_measures(result: SimulationResult, diverged, transient: float) -> tuple[np.ndarray, np.ndarray]:
    """RMS and maximum error (B,) [m] after the transient; +inf for diverged runs."""
    rms = rms_error(result.error, result.period, transient)
    mx = max_error(result.error, result.period, transient)
    return np.where(diverged, np.inf, rms), np.where(diverged, np.inf, mx)
