"""Digital controllers behind one interface: measured state and reference in, force out.

Modules: :mod:`.base` (the :class:`~frictionlib.controllers.base.Controller` interface, the registry, the
compiled form of a law), :mod:`.pd` (P/PD), :mod:`.feedforward` (P(D) plus the
inverse model), :mod:`.sliding_mode` (switching and boundary-layer SMC),
:mod:`.adaptive` (the SMC whose band follows the reference), :mod:`.guard`
(the divergence guard of the tuning, the actuator's force limit), :mod:`.stacked` (several controllers
in one batch).

Parameters are frozen dataclasses (:class:`~frictionlib.params.ParameterSet`)
stored as JSON with their ``"type"`` (:func:`~frictionlib.controllers.base.load_parameter_sets`). Gains may be scalars or 1-D arrays of
length ``B``, so one batched simulation sweeps gains.
"""
from .base import (Controller, LawTable, _gain, _param_rows, build_controller, load_parameter_sets,
                   parameter_class, register, registered_types)
from .pd import P, PD, PDParams
from .feedforward import PFeedforward, PFeedforwardParams, hermite_upsample
from .sliding_mode import REGIME_VELOCITIES, SlidingMode, SlidingModeParams
from .adaptive import AdaptiveSlidingMode, AdaptiveSlidingModeParams
from .guard import DivergenceGuard, ForceLimit
from .stacked import StackedController

__all__ = ["Controller", "LawTable", "build_controller", "load_parameter_sets", "parameter_class",
           "register", "registered_types", "P", "PD", "PDParams", "PFeedforward", "PFeedforwardParams",
           "hermite_upsample", "REGIME_VELOCITIES", "SlidingMode", "SlidingModeParams", "AdaptiveSlidingMode",
           "AdaptiveSlidingModeParams", "DivergenceGuard", "ForceLimit", "StackedController"]
