"""Chapter 1's figure: the switching law and its boundary-layer interpolation (the paper's Figure 1)."""
from __future__ import annotations

from frictionlib.book.plotting import show
from frictionlib.book import style

__all__ = ["switching_law"]


def switching_law(curves: dict) -> None:
    """``-K sign(s)`` and ``-K sat(s/Phi)`` against ``s`` (mm/s), from
    :func:`frictionlib.book.ch01_derivation.experiments.switching_law_curves`."""
    fig, ax = style.figure(aspect=0.5)
    s_mm = 1e3 * curves["s"]
    phi = 1e3 * curves["boundary_layer"]
    ax.axvspan(-phi, phi, color="0.88", label=r"layer $|s| \leq \Phi$")
    ax.plot(s_mm, curves["switching"], lw=2, label=r"switching: $-K\,\mathrm{sign}(s)$")
    ax.plot(s_mm, curves["boundary_layer_law"], "--", lw=2, label=r"boundary layer: $-K\,\mathrm{sat}(s/\Phi)$")
    ax.set_xlabel("sliding variable $s$ (mm/s)")
    ax.set_ylabel("switching term of $u$ (N)")
    ax.legend(loc="upper right")
    show(fig)
