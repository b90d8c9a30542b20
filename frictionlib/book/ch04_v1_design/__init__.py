"""Chapter 4 (``chapters/04_v1_design.ipynb``): the band ``v1`` of sinusoidal motions, its law and its design.

- :mod:`.design`: the sinusoid sweeps, the law fits, the design for the reference (step ``v1_law``);
- :mod:`.closed_loop`: the SMC around the designed ``v1`` and the calibration (step ``v1_closed_loop``);
- :mod:`.report`: the products read back for the chapter; :mod:`.figures`: the drawing.
"""

__all__ = []
