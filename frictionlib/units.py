"""Display units: SI inside, these factors only where a table or an axis says mm or µm.

``value_in_mm = value_in_m * MM``; the same factors turn m/s into mm/s or µm/s.
"""

__all__ = ["MM", "UM", "MM_LABEL", "UM_LABEL"]

#: metres -> millimetres (or m/s -> mm/s)
MM = 1e3
#: metres -> micrometres (or m/s -> µm/s)
UM = 1e6
#: the unit labels that go with them (typeset with the micro sign, not "u")
MM_LABEL = "mm"
UM_LABEL = "µm"
