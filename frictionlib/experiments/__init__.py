"""Experiments: one function per figure or table of the book, returning data.

Each module belongs to a chapter and pairs every experiment function with a
plot helper (ending with :func:`frictionlib.plotting.show`), so a chapter
holds one call per experiment and no simulation logic. Modules:

- :mod:`frictionlib.experiments.derivation`: chapter 1, numerical checks of
  the sliding-mode derivation.
- :mod:`frictionlib.experiments.friction_phenomena`: chapter 2 (a package,
  computation only; drawing in :mod:`frictionlib.figures.friction_phenomena`),
  the friction phenomena of the asperity-level plant (presliding memory,
  Stribeck curve, frictional lag, break-away, dwell time, stick-slip), the
  plant's presliding range, friction vs velocity at small displacement (the
  paper's Figure 2), step-size convergence; pipeline step ``friction_phenomena``.
- :mod:`frictionlib.experiments.gms_identification`: chapter 2, the GMS
  identified from the asperity plant (pipeline step ``gms_identified``), its
  report and what the GMS clamp changes (drawing in
  :mod:`frictionlib.figures.gms_identification`).
- :mod:`frictionlib.experiments.tracking` (a package): chapter 3, the tuning of
  P/PD, P(D)+FF and SMC (pipeline step ``tuning``), the paper's Table 2 over many
  references and its Figure 7 (step ``table2``), the step-size and offset checks.
- :mod:`frictionlib.experiments.v1_design`: chapter 4, the band ``v1`` of
  sinusoidal motions (the paper's Figures 5 and 6), its law, the design for the
  reference and the closed-loop sweep (pipeline steps ``v1_law``, ``v1_closed_loop``);
  :mod:`~frictionlib.experiments.v1_report` reads them back for the chapter
  (drawing: :mod:`frictionlib.figures.v1_design`).
- :mod:`frictionlib.experiments.noise_robustness`: chapter 5, the input
  disturbance (the paper's Table 3 and Figure 8), velocity estimators, Monte Carlo.
- :mod:`frictionlib.experiments.boundary_layer`: chapter 6, the boundary-layer
  width sweep against chattering (the paper's Figure 9) and the error bound
  (pipeline step ``boundary_layer``); :mod:`~frictionlib.experiments.boundary_layer_report`
  reads it back for the chapter (drawing: :mod:`frictionlib.figures.boundary_layer`).
- :mod:`frictionlib.experiments.identification`: chapter 7, identifying
  ``F_s, f_p, f_s`` and the ``v1`` law from simulated measurements.
- :mod:`frictionlib.experiments.adaptive_smc`: chapter 8, the adaptive SMC on
  held-out references.
"""
