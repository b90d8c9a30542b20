"""Each claim of the scorecard as holds / does not, per setup, by the scorecard's own rules.

The claims are ``data/scorecard.json``'s (the study evaluates those whose
quantity a setup's evaluation gives: Table 2, Table 3, the boundary layer,
the paper's Figures 7-9); the verdict is
:func:`frictionlib.book.scorecard.claim_verdict`, the function the scorecard
itself uses. A claim *holds* in a setup when its verdict there is
``reproduces`` (``undecided`` and ``does not reproduce`` count as not holding; a setup
whose loop diverged gives no number and does not hold either).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from frictionlib.book.scorecard import Quantity, claim_verdict
from frictionlib.validation import fraction
from frictionlib.verdicts import REPRODUCES
from frictionlib.book.ch10_study.evaluate import quantities

__all__ = ["HOLDS", "Claims", "study_claims", "verdicts", "holds", "stored_claims"]

HOLDS = REPRODUCES


@dataclass(frozen=True)
class Claims:
    """The study's claims (entries of ``data/scorecard.json``), the paper's numbers and the tolerance."""

    claims: tuple
    paper: dict
    tolerance: float

    @property
    def ids(self) -> tuple:
        return tuple(c["id"] for c in self.claims)

    def claim(self, claim_id: str) -> dict:
        for c in self.claims:
            if c["id"] == claim_id:
                return c
        raise KeyError(f"the study evaluates no claim {claim_id!r}")


def study_claims(config, example_record: dict) -> Claims:
    """The scorecard's claims whose quantity an evaluated setup gives (``example_record``: any record)."""
    spec = config.section("scorecard")
    names = set(quantities(example_record))
    chosen = tuple(dict(c) for c in spec["claims"] if c["ours"] in names)
    return Claims(claims=chosen, paper=dict(config.paper), tolerance=fraction("tolerance", spec.get("tolerance")))


def verdicts(record: dict, claims: Claims) -> dict:
    """``{claim id: verdict}`` of one evaluated setup."""
    q = quantities(record)
    out = {}
    for c in claims.claims:
        value, low, high = q[c["ours"]]
        ours = None if not math.isfinite(value) else Quantity(value, low, high)
        out[c["id"]] = claim_verdict(c, ours, claims.paper, claims.tolerance)
    return out


def holds(record: dict, claims: Claims) -> dict:
    """``{claim id: bool}``: the claim's verdict is ``reproduces`` in this setup."""
    return {k: v == HOLDS for k, v in verdicts(record, claims).items()}


def stored_claims(config, manifest: dict) -> Claims:
    """The claims a stored study evaluated (its manifest's), with the scorecard's paper numbers and tolerance."""
    spec = config.section("scorecard")
    chosen = tuple(c for c in spec["claims"] if c["id"] in manifest["claims"])
    return Claims(claims=chosen, paper=dict(config.paper), tolerance=float(spec["tolerance"]))
