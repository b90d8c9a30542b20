"""Figures: the drawing of the book, kept apart from the computing in :mod:`frictionlib.experiments`.

- :mod:`frictionlib.figures.style`: the one figure style (size matched to the HTML column,
  fonts of at least 9 pt as shown, 2x PNG, µm and mathtext symbols), used by every figure.
- one drawing module per chapter, e.g. :mod:`frictionlib.figures.derivation` for chapter 1.

A drawing function takes the result of an experiment, makes its figure with
:func:`frictionlib.figures.style.figure`, ends with :func:`frictionlib.plotting.show`
(which checks the style and prints the figure's fingerprint for nbval) and
returns None.
"""
