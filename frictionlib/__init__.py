"""frictionlib: friction models, closed-loop simulation and friction compensation.

Layout (SI units everywhere inside; mm and um only in tables and axis labels):

- ``frictionlib.friction``: friction models behind one stepping interface
  (:class:`frictionlib.friction.base.FrictionModel`): static maps (Coulomb + viscous,
  Stribeck), the generalized Maxwell-slip model (GMS), LuGre, and the
  asperity-level plant model. All vectorised over a batch of runs.
- ``frictionlib.plant``: the mass on the frictional surface, the one plant step
  (semi-implicit Euler) and its exact linear map, open-loop and spring-driven runs.
- ``frictionlib.simulate``: the sampled closed loop (zero-order hold, plant
  sub-steps, disturbance and measurement-noise hooks) and its result object;
  ``frictionlib.loop`` is the same loop compiled with numba (used automatically).
- ``frictionlib.stability``: the sampled linear loop with python-control (ZOH
  model, poles, sensitivity peak, margins).
- ``frictionlib.references``: reference trajectories (filtered random, sinusoids).
- ``frictionlib.controllers``: P/PD, P + feedforward, sliding mode (switching
  and boundary layer), the adaptive SMC whose band ``v1`` follows a
  sliding-window estimate of the reference, the divergence guard; one
  interface (measured state and reference in, force out) and a registry of types.
- ``frictionlib.estimators``: state estimators (velocity from position): backward
  difference and a vectorised Kalman filter (filterpy designs its process noise
  and is the test oracle).
- ``frictionlib.disturbances``: seeded input disturbances; the measurement model
  (position noise, quantisation).
- ``frictionlib.uncertainty_band``: the presliding band ``v1``: its measurement from a
  friction-velocity loop, the fitted laws ``v1(A, f)`` and the design rule for a reference.
- ``frictionlib.metrics``: tracking-error, chattering and effort measures.
- ``frictionlib.identification``: fitting a GMS to friction experiments
  (``gms_fit``), the SMC variables ``F_s, f_p, f_s, v1(A, f)`` to measured
  time series (``smc_variables``), and identification from an arbitrary
  record (``identify_record``; the command ``python -m frictionlib.identify``).
- ``frictionlib.datasets``: loaders of the real measured data sets.
- ``frictionlib.lockstep``: independent searches whose evaluations are batched together.
- ``frictionlib.units`` and ``frictionlib.stats``: the display units and the interval estimates.
- ``frictionlib.params`` and ``frictionlib.validation``: parameter sets (frozen,
  validated dataclasses read from and written to JSON) and their checks.

The library knows nothing of the book: the book's machinery (its configuration,
pipeline, chapters' experiments and figures, scorecard, study) is the package
``frictionlib.book`` beside it, which uses the library and is never used by it.
"""

__version__ = "0.1.0"

#: the package itself re-exports nothing: import the subpackages and modules named above
__all__: list[str] = []
