"""Several controllers side by side in one batch (e.g. the schemes of a table compared in one call)."""
from __future__ import annotations

import numpy as np

from ..validation import positive_int
from .base import Controller, LawTable

__all__ = ["StackedController", "run_bounds", "group_sizes"]


def run_bounds(sizes) -> list[tuple[int, int]]:
    """``[(a_0, b_0), ...]``: the runs of consecutive groups of ``sizes`` runs."""
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return list(zip(edges[:-1].tolist(), edges[1:].tolist()))


def group_sizes(name: str, sizes, count: int) -> tuple:
    """``sizes`` checked as one positive int per part (``count`` parts); errors name ``name``."""
    sizes = tuple(positive_int(f"{name}[{i}]", s) for i, s in enumerate(sizes))
    if len(sizes) != count or count == 0:
        raise ValueError(f"{name} must give one positive size per part ({count}), got {sizes}")
    return sizes


class StackedController(Controller):
    """Several controllers side by side in one batch: runs ``[a_i, a_i + sizes[i])`` go to controller ``i``.

    Each part gets its own slice of the state and of the reference (taken once
    in :meth:`~frictionlib.controllers.base.Controller.reset`), so a batch that mixes schemes is the same as the parts
    run separately. :attr:`~frictionlib.controllers.base.Controller.sliding_variable` is NaN for parts without one.
    In the compiled loop the parts' law tables are concatenated (every run
    carries its own law), so a stacked batch runs at compiled speed.
    """

    def __init__(self, controllers, sizes):
        controllers = tuple(controllers)
        if not controllers or not all(isinstance(c, Controller) for c in controllers):
            raise ValueError("controllers must be a non-empty sequence of Controller")
        self.controllers = controllers
        self.sizes = group_sizes("sizes", sizes, len(controllers))
        self.params = None
        self.n_param_rows = int(sum(self.sizes))
        self._batch = None
        self.sliding_variable = None

    def reset(self, batch, reference):
        if batch != self.n_param_rows:
            raise ValueError(f"StackedController holds {self.n_param_rows} runs, batch is {batch}")
        super().reset(batch, reference)
        ref = reference.broadcast(batch)
        self._parts = []
        for controller, (a, b) in zip(self.controllers, run_bounds(self.sizes)):
            part = ref.take(np.arange(a, b))
            controller.reset(b - a, part)
            self._parts.append((controller, a, b, part))
        self.sliding_variable = np.full(batch, np.nan)

    def _control(self, k, x, v, reference):
        u = np.empty(self._batch)
        s = np.full(self._batch, np.nan)
        for controller, a, b, part in self._parts:
            u[a:b] = controller(k, x[a:b], v[a:b], part)
            if controller.sliding_variable is not None:
                s[a:b] = controller.sliding_variable
        self.sliding_variable = s
        return u

    def law_table(self):
        if not self._own_law(StackedController):
            return None
        tables = [controller.law_table() for controller in self.controllers]
        if any(t is None for t in tables):
            return None
        table = LawTable.concatenate(tables)
        table.owners.append((self, 0, self._batch))
        return table

    def finish_compiled(self, diverged, sliding_variable):
        self.sliding_variable = sliding_variable.copy()
