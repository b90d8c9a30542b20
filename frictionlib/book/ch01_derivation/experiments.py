"""Chapter 1: numerical checks of the sliding-mode derivation.

:func:`reaching_condition_check` evaluates :class:`frictionlib.controllers.SlidingMode`
on a grid of states and true friction forces inside the uncertainty band and
computes ``sign(s)*sdot + eta`` from the plant equation; the reaching condition
``s*sdot <= -eta*|s|`` is that this is <= 0 wherever ``s != 0``. The paper's
slips (gain without the mass, estimate with the wrong sign) are run on the same
grid for comparison; :func:`reaching_table` is that check as the reader sees it.
:func:`switching_law_curves` gives the paper's Figure 1 (switching term and its
boundary-layer interpolation) from the same controller; its drawing is
:func:`frictionlib.book.ch01_derivation.figures.switching_law`.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib.book import scorecard
from frictionlib.controllers import SlidingMode, SlidingModeParams
from frictionlib.references import Reference

__all__ = ["SECTION", "chapter_params", "LAWS", "reaching_condition_check", "reaching_table",
           "paper_boundary_layer_mm", "switching_law_curves", "law_check", "produce_scorecard"]

#: the configuration section with chapter 1's illustrative SMC variables (``data/derivation_check.json``)
SECTION = "derivation_check"
#: control period used to build the two-sample references of the grid (any value works: the law is static)
_PERIOD = 1e-3


def chapter_params(config) -> SlidingModeParams:
    """The illustrative SMC variables of chapter 1, from the book's configuration."""
    return config.section(SECTION, SlidingModeParams)


def _state_grid(params: SlidingModeParams, points: int):
    """Grid of (e, edot, measured velocity, desired acceleration, position in the friction band)."""
    v1 = float(params.presliding_velocity)
    e = np.linspace(-2e-4, 2e-4, points)
    edot = np.linspace(-0.02, 0.02, points)
    velocity = np.array([-5, -1.0001, -0.9999, -0.3, 0.0, 0.3, 0.9999, 1.0001, 5]) * v1
    acceleration = np.array([-2.0, 0.0, 2.0])
    band_position = np.linspace(-1.0, 1.0, 5)
    grids = np.meshgrid(e, edot, velocity, acceleration, band_position, indexing="ij")
    return [g.ravel() for g in grids]


def _reaching_margin(params: SlidingModeParams, plant_mass: float, points: int, paper_sign: bool):
    """``sign(s)*sdot + eta`` at every grid point with s != 0 (<= 0 means the reaching condition holds)."""
    e, edot, velocity, acceleration, band_position = _state_grid(params, points)
    estimate, gain = params.estimate_and_band(velocity)
    band = gain - params.mass * params.reaching_rate     # Delta_f: the gain without its reaching margin
    friction = estimate + band_position * band          # every force inside |f - f_hat| <= Delta_f
    batch = e.size
    t = np.array([0.0, _PERIOD])
    two = lambda a: np.repeat(a[:, None], 2, axis=1)  # noqa: E731
    reference = Reference(t, two(np.zeros(batch)), two(velocity - edot), two(acceleration), trajectory=False)
    controller = SlidingMode(params)
    controller.reset(batch, reference)
    u = controller(0, e, velocity, reference)
    if paper_sign:
        u = u - 2.0 * estimate                          # the paper's eq. 16: -f_hat instead of +f_hat
    s = controller.sliding_variable
    s_dot = (u - friction) / plant_mass - acceleration + params.bandwidth * edot
    keep = s != 0
    return np.sign(s[keep]) * s_dot[keep]


#: the law variants of the check: key -> (what the reader reads, plant mass factor, the paper's gain, the paper's sign)
LAWS = {
    "corrected": ("corrected law", 1.0, False, False),
    "corrected_heavy": ("corrected law, heavier plant", 2.0, False, False),
    "paper_gain": ("the paper's eq. 18 gain (no mass), heavier plant", 2.0, True, False),
    "paper_sign": ("the paper's eq. 16 sign of $\\hat f$", 1.0, False, True),
}


def reaching_condition_check(params: SlidingModeParams, points: int = 9) -> pd.DataFrame:
    """The reaching condition on a grid, for the corrected law and for the paper's slips.

    Returns one row per law variant of :data:`LAWS` (index: its key) with the
    plant mass ``mass`` [kg], the number of grid points with ``s != 0``
    (``points``), the fraction of them where ``s*sdot <= -eta*|s|`` holds to
    1e-9 m/s^2 (``holds``), and the worst value of ``sign(s)*sdot + eta``
    (``worst_margin`` [m/s^2]), with ``eta`` the reaching rate the design asks
    for (``data/derivation_check.json``). The heavier plant has twice the mass
    of ``params``, so the paper's missing mass changes the result.
    """
    if not isinstance(params, SlidingModeParams):
        raise TypeError(f"params must be SlidingModeParams, got {type(params).__name__}")
    eta = float(params.reaching_rate)
    rows = {}
    for key, (_, mass_factor, paper_gain, paper_sign) in LAWS.items():
        plant_mass = mass_factor * float(params.mass)
        law = dataclasses.replace(params, mass=plant_mass)
        if paper_gain:  # the paper's eq. 18, K = Delta_f + eta, is our law with eta/m in place of eta
            law = dataclasses.replace(law, reaching_rate=eta / plant_mass)
        margin = _reaching_margin(law, plant_mass, points, paper_sign) + eta
        rows[key] = {"mass": plant_mass, "points": margin.size,
                     "holds": float(np.mean(margin <= 1e-9)),
                     # rounded to 1e-9 m/s^2: at the band edges the corrected law meets the condition with
                     # equality, and the last bits of that zero are not a result
                     "worst_margin": float(np.round(margin.max(), 9)) + 0.0}
    return pd.DataFrame.from_dict(rows, orient="index")


def reaching_table(check: pd.DataFrame) -> pd.DataFrame:
    """:func:`reaching_condition_check` as the reader reads it (one row per law, typeset headers)."""
    return pd.DataFrame({
        "law": [LAWS[key][0] for key in check.index],
        "plant mass $m$ (kg)": check["mass"].to_numpy(),
        "grid points with $s \\neq 0$": check["points"].to_numpy(),
        "reaching condition holds (% of points)": 100.0 * check["holds"].to_numpy(),
        "worst $\\operatorname{sign}(s)\\,\\dot s + \\eta$ (m/s²)": check["worst_margin"].to_numpy(),
    })


def paper_boundary_layer_mm(paper) -> float:
    """The boundary-layer thickness of the paper's last section, in mm (``config.paper``)."""
    return float(paper["figure9"]["boundary_layer_thickness_mm"])


def switching_law_curves(params: SlidingModeParams, boundary_layer: float = 1.0e-3,
                         points: int = 801) -> dict:
    """The switching term of the controller against ``s``, with and without a boundary layer.

    Evaluated in presliding at rest (``f_hat = 0``) with zero error rate and
    reference acceleration, so ``u = -K*switch(s)`` with ``s = lambda*e``.
    Returns ``s`` [m/s] and ``u`` [N] for ``sign(s)`` and for ``sat(s/Phi)``.
    """
    s_range = 3.0 * boundary_layer
    e = np.linspace(-s_range, s_range, points) / float(params.bandwidth)
    t = np.array([0.0, _PERIOD])
    zeros = np.zeros((points, 2))
    reference = Reference(t, zeros, zeros, zeros)
    out = {"boundary_layer": boundary_layer,
           "gain": float(params.presliding_uncertainty + params.mass * params.reaching_rate)}
    for key, law in (("switching", params),
                     ("boundary_layer_law", dataclasses.replace(params, boundary_layer=boundary_layer))):
        controller = SlidingMode(law)
        controller.reset(points, reference)
        out[key] = controller(0, e, np.zeros(points), reference)
        out["s"] = controller.sliding_variable.copy()
    return out


def law_check(params: SlidingModeParams, curves: dict) -> bool:
    """The scorecard's check of the paper's Figure 1: the corrected law meets the reaching condition on
    the whole grid, and the interpolated law equals the switching law outside the layer and is linear
    in ``s`` inside it."""
    check = reaching_condition_check(params)
    s, phi = curves["s"], curves["boundary_layer"]
    outside = np.abs(s) > phi
    inside = ~outside
    gain = curves["gain"]
    equal_outside = np.allclose(curves["boundary_layer_law"][outside], curves["switching"][outside], rtol=0, atol=1e-12)
    linear_inside = np.allclose(curves["boundary_layer_law"][inside], -gain * s[inside] / phi, rtol=1e-12, atol=1e-12)
    return bool(check.loc["corrected", "holds"] == 1.0 and check.loc["corrected_heavy", "holds"] == 1.0
                and equal_outside and linear_inside)


@pipeline.step("derivation", produces=["scorecard_derivation.csv"])
def produce_scorecard(config) -> None:
    """Chapter 1's evidence for the scorecard: the check of the paper's Figure 1."""
    params = chapter_params(config)
    ok = law_check(params, switching_law_curves(params))
    config.results.write_csv("scorecard_derivation.csv", scorecard.quantity_table([("fig1.law_check", float(ok))]))
