"""The divergence guard and the actuator's force saturation, two wrappers of a controller.

The divergence guard: a run whose tracking error exceeds a limit is flagged diverged and its control set to 0.

Used by the tuning, where a batched sweep of candidate gains holds unstable
candidates: without the guard one diverging run would overflow and stop the
whole batch. The guard runs inside the compiled loop too (the limit is a
column of the :class:`~frictionlib.controllers.base.LawTable`).
"""
from __future__ import annotations

import numpy as np

from ..validation import positive
from .base import RC, Controller

__all__ = ["DivergenceGuard", "ForceLimit"]


class DivergenceGuard(Controller):
    """Wraps a controller; a run whose error ``|x - x_d|`` exceeds ``limit`` is marked diverged.

    ``x`` is the position the controller receives. From then on that run's
    control is 0 (the mass coasts to rest on the friction), so an unstable
    gain in a batched sweep cannot overflow and stop the other runs.
    ``diverged`` (B,) holds the flags after a run.
    """

    def __init__(self, inner: Controller, limit: float):
        if not isinstance(inner, Controller):
            raise ValueError(f"inner must be a Controller, got {type(inner).__name__}")
        self.inner = inner
        self.limit = positive("limit", limit)
        self.diverged: np.ndarray | None = None
        # the inner controller's rows (a stacked controller has no parameter set of its own)
        self.params = inner.params
        self.n_param_rows = inner.n_param_rows
        self._batch = None
        self._n_samples = None

    @property
    def sliding_variable(self):
        return self.inner.sliding_variable

    def reset(self, batch, reference):
        super().reset(batch, reference)
        self.inner.reset(batch, reference)
        self.diverged = np.zeros(batch, dtype=bool)

    def _control(self, k, x, v, reference):
        u = self.inner(k, x, v, reference)
        self.diverged |= np.abs(x - reference.position[:, k]) > self.limit
        return np.where(self.diverged, 0.0, u)

    def law_table(self):
        if not self._own_law(DivergenceGuard):
            return None
        table = self.inner.law_table()
        if table is None:
            return None
        column = table.real[:, RC["divergence_limit"]]
        table.real[:, RC["divergence_limit"]] = np.minimum(column, self.limit)
        table.owners.append((self, 0, table.batch))
        return table

    def finish_compiled(self, diverged, sliding_variable):
        self.diverged = diverged.copy()


class ForceLimit(Controller):
    """Wraps a controller; its force is saturated at ``+-limit`` [N] (the actuator's limit).

    ``limit`` is a positive number or one per run (B,); ``inf`` leaves the force as it is. The
    saturation runs inside the compiled loop too (the column ``force_limit`` of the
    :class:`~frictionlib.controllers.base.LawTable`), before the divergence guard.
    """

    def __init__(self, inner: Controller, limit):
        if not isinstance(inner, Controller):
            raise ValueError(f"inner must be a Controller, got {type(inner).__name__}")
        limit = np.asarray(limit, dtype=float)
        if limit.ndim > 1 or np.any(np.isnan(limit)) or np.any(limit <= 0):
            raise ValueError(f"limit must be a positive number or a 1-D array of them [N], got {limit!r}")
        self.inner = inner
        self.limit = limit
        self.params = inner.params
        self.n_param_rows = inner.n_param_rows
        self._batch = None
        self._n_samples = None

    @property
    def sliding_variable(self):
        return self.inner.sliding_variable

    def reset(self, batch, reference):
        super().reset(batch, reference)
        if self.limit.ndim == 1 and self.limit.size not in (1, batch):
            raise ValueError(f"limit holds {self.limit.size} values, batch is {batch}")
        self.inner.reset(batch, reference)

    def _control(self, k, x, v, reference):
        u = self.inner(k, x, v, reference)
        return np.clip(u, -self.limit, self.limit)

    def law_table(self):
        if not self._own_law(ForceLimit):
            return None
        table = self.inner.law_table()
        if table is None:
            return None
        column = table.real[:, RC["force_limit"]]
        table.real[:, RC["force_limit"]] = np.minimum(column, self.limit)
        return table

    def finish_compiled(self, diverged, sliding_variable):
        pass
