"""Chapter 2 (``chapters/02_friction_models.ipynb``): the asperity-level plant and the friction models.

- :mod:`.phenomena`: each friction phenomenon of the asperity plant (presliding memory, Stribeck curve,
  frictional lag, break-away, dwell, stick-slip), the plant's presliding range, the paper's Figure 2
  (pipeline step ``friction_phenomena``);
- :mod:`.gms_identification`: the GMS identified from the book's plant (step ``gms_identified``) and what
  the GMS clamp changes;
- :mod:`.figures` and :mod:`.figures_gms`: the chapter's drawing.
"""

__all__ = []
