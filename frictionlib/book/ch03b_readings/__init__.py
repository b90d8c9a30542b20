"""Chapter 3b: the paper's open points read in several ways, every verdict stated per reading.

The paper leaves open what decides some of its verdicts: how its P loop was
sampled and what damped it, what its "5 %" noise was, and what drove its
feedforward. This package declares the readings (``data/readings.json``,
:mod:`.readings`), runs each through the book's own Table 2, Table 3 and
layer comparison (:mod:`.experiments`, pipeline step ``readings``), states
each claim's verdict per reading with the across-readings summary
(:mod:`.numbers`), and reads the paper's own numbers as evidence about its
setup (:mod:`.forensics`). The drawing is :mod:`.figures`.
"""
from frictionlib.book.ch03b_readings.readings import BOOK, POINTS, Reading, Readings, families, gain_margin_gain, load_readings, loop_variant, parse_readings
from frictionlib.book.ch03b_readings.experiments import MeasuredFeedforwardLoop, produce_readings, reading_loop, run_all, run_reading

__all__ = [name for name in dir() if not name.startswith("_")]
