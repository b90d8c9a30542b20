"""Chapter 6 (``chapters/06_boundary_layer.ipynb``): the boundary layer against chattering and precision.

- :mod:`.experiments`: the width sweep, the comparison at the paper's width, the bound
  ``|e| <= Phi/lambda`` (pipeline step ``boundary_layer``);
- :mod:`.report`: the products read back for the chapter; :mod:`.figures`: the drawing.
"""

__all__ = []
