"""Chapter 1 (``chapters/01_derivation.ipynb``): the SMC law derived, checked and drawn.

- :mod:`.experiments`: the numerical check of the reaching condition on a grid, the errata, the
  switching-law curves of the paper's Figure 1 (pipeline step ``derivation``);
- :mod:`.figures`: the chapter's drawing.
"""

__all__ = []
