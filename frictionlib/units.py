"""Display units: SI inside, these factors only where a table, an axis or the prose says mm or µm.

``value_in_mm = value_in_m * MM``; the same factors turn m/s into mm/s or µm/s.
:data:`DISPLAY_UNITS` names every unit the prose shows a number in, with the SI
unit it converts from and the factor; :func:`to_display` applies it (what
``frictionlib.book.display.glue(..., unit=...)`` calls).
"""

import math

__all__ = ["MM", "UM", "MM_LABEL", "UM_LABEL", "DISPLAY_UNITS", "to_display"]

#: metres -> millimetres (or m/s -> mm/s)
MM = 1e3
#: metres -> micrometres (or m/s -> µm/s)
UM = 1e6
#: the unit labels that go with them (typeset with the micro sign, not "u")
MM_LABEL = "mm"
UM_LABEL = "µm"

#: display unit -> (the SI unit or plain fraction it is converted from, the factor that multiplies it)
DISPLAY_UNITS = {
    UM_LABEL: ("m", UM),
    MM_LABEL: ("m", MM),
    "µm/s": ("m/s", UM),
    "mm/s": ("m/s", MM),
    "ms": ("s", 1e3),
    "kHz": ("Hz", 1e-3),
    "kN/m": ("N/m", 1e-3),
    "N/mm": ("N/m", 1e-3),
    "mN": ("N", 1e3),
    "mN m": ("N m", 1e3),
    "µN": ("N", 1e6),
    "µJ": ("J", 1e6),
    "nJ": ("J", 1e9),
    "mm^½": ("m^½", math.sqrt(MM)),
    "mm^½/s": ("m^½/s", math.sqrt(MM)),
    "%": ("a fraction", 100.0),
}


def to_display(value, unit: str):
    """``value`` (in the SI unit :data:`DISPLAY_UNITS` gives for ``unit``) in the display unit ``unit``.

    Parameters
    ----------
    value : float or array_like
        The quantity in SI units (a plain fraction for ``"%"``).
    unit : str
        A key of :data:`DISPLAY_UNITS` (``"µm"``, ``"mm/s"``, ``"%"``, ...).

    Returns
    -------
    float or ndarray
        ``value * factor``: the same multiplication a cell would write, so
        the result is the same float as ``value * UM`` or ``1e3 * value``.

    Raises
    ------
    ValueError
        If ``unit`` is not a key of :data:`DISPLAY_UNITS` (``"um"`` for ``"µm"``, say).
    """
    if unit not in DISPLAY_UNITS:
        raise ValueError(f"unit must be one of {sorted(DISPLAY_UNITS)}, got {unit!r}")
    return value * DISPLAY_UNITS[unit][1]
