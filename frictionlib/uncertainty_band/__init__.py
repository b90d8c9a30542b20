"""The uncertainty band ``v1``: measure it, fit its laws, design it for a reference (issue 5).

The sliding mode controller switches its friction estimate and gain at the
speed ``v1``. Below it the friction is in the presliding regime (a function
of the displacement since the last reversal, not of velocity); above it the
friction follows its steady sliding curve within ``f_p``.

Measured v1 (:func:`measure_v1`), defined so it can be read off a
friction-velocity plot:

1. Mark the samples that *depart* from the sliding curve:
   ``|F - F_sliding(v)| > tolerance`` (absolute, N) or
   ``> tolerance*|F_sliding(v)|`` (``relative=True``).
2. Split the motion at velocity reversals (sign changes of ``v``; with
   ``hysteresis`` > 0 a new sign counts only once ``|v|`` exceeds it). A
   *branch* is the stretch between two consecutive reversals. The stretch
   before the first reversal (which starts from rest on the virgin curve)
   and the one after the last reversal (cut by the end of the record) are
   not branches.
3. The branch's ``v1`` is the largest ``|v|`` among its departing samples,
   taken over the accelerating part only (from the reversal to the branch's
   speed peak, ``part="accelerating"``, the default) or over the whole
   branch (``part="whole"``). Restricting it to the accelerating part keeps
   the deceleration lag of a dynamic friction model, a sliding-regime effect
   (``f_p``), out of ``v1``. A branch with no departing sample has ``v1 = 0``;
   a branch that departs at its own peak speed never reached the sliding
   curve (``v1`` is then at least that peak).
4. ``v1`` of the run is the median (default), mean or max over its branches;
   NaN when the run has no complete branch.

On the plot: draw the tolerance tube around the sliding curve. ``v1`` is the
speed beyond which the loop's leaving-reversal parts stay inside the tube.

Kinematics: for ``x = A sin(2 pi f t)`` the speed at distance ``d`` from a
turning point is ``2 pi f sqrt(d (2A - d))``, about ``2 pi f sqrt(2 A d)`` for
``d << A``. If the presliding regime spans a fixed displacement ``d`` after
each reversal, ``v1 = kappa f sqrt(A)`` with ``kappa = 2 pi sqrt(2 d)``
(:func:`law_coefficient_from_presliding_distance`), i.e.
``d = kappa^2 / (8 pi^2)`` (:func:`presliding_distance_from_law`).

Presliding range (:func:`presliding_range`): the displacement a friction
model needs after a reversal at constant speed until its force is back within
the tolerance of its sliding level; the book states the plant's value once
(chapter 2, the pipeline product ``presliding_range.json``, read with
``frictionlib.book.results.ResultStore.presliding_range``).

Design (:func:`design_v1`): an arbitrary reference is reduced to an
equivalent sinusoid (amplitude ``A`` and frequency ``f``, see
:func:`equivalent_sinusoid`) and the fitted law is evaluated there.

One definition, three names. ``v1`` is the *measured band* of a motion,
:func:`measure_v1` with the one tolerance of the book (:func:`v1_tolerance`,
``data/v1_design.json`` "tolerance"); every chapter that measures a band
calls it. Two other quantities carry a ``v1`` in their name but are not
measurements: the *designed band* of a reference, :func:`design_v1` (the
fitted law at the reference's equivalent sinusoid, a prediction of the
measured band), and the controller's *switching speed*
``SlidingModeParams.presliding_velocity``, which the book sets to the
designed band times a closed-loop calibration factor (:class:`V1Calibration`,
chapter 4: the factor with the least mean RMS error).
"""
from .design import (DESIGN_METHODS, V1Calibration, design_v1, design_v1_replicates, equivalent_sinusoid,
                     v1_tolerance)
from .laws import (V1Law, V1LineFit, fit_v1_amplitude, fit_v1_frequency, fit_v1_law,
                   law_coefficient_from_presliding_distance, presliding_distance_from_law,
                   speed_at_distance_from_reversal)
from .measure import STATISTICS, PreslidingRange, measure_v1, presliding_range

__all__ = ["measure_v1", "V1LineFit", "fit_v1_frequency", "fit_v1_amplitude", "V1Law", "fit_v1_law",
           "presliding_distance_from_law", "law_coefficient_from_presliding_distance",
           "speed_at_distance_from_reversal", "PreslidingRange", "presliding_range", "equivalent_sinusoid",
           "design_v1", "design_v1_replicates", "v1_tolerance", "V1Calibration", "DESIGN_METHODS", "STATISTICS"]
