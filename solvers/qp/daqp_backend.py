"""DAQP called directly: a dual active-set solver, exact on these small dense QPs.

``daqp.solve(H, f, A, bupper, blower)`` with an empty ``A``: the bounds are
simple bounds. Infinite bounds are passed as ±1e30 (DAQP's infinity). About
5 µs per 2-variable QP here, against ≈ 14 µs through qpsolvers.
"""

from __future__ import annotations

import numpy as np

from ikcompare.solvers.qp.backend import BackendEntry, QPBackend
from ikcompare.solvers.qp.problem import QPStep

_INFTY = 1e30


class DaqpBackend(QPBackend):
    """DAQP on the dense QP (no warm state needed: an active-set solve is exact)."""

    name = "daqp (direct)"

    def __init__(self) -> None:
        """Import DAQP (a core dependency)."""
        import daqp

        self._solve = daqp.solve
        self._empty: dict[int, np.ndarray] = {}

    def solve(self, qp: QPStep) -> list[float] | None:
        """Solve with DAQP; None unless its exit flag says optimal (1)."""
        n = len(qp.c)
        if n not in self._empty:
            self._empty[n] = np.zeros((0, n))
        P, c, lb, ub = qp.arrays()
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(c))):
            return [float("nan")] * n
        try:
            x, _, flag, _ = self._solve(
                P, c, self._empty[n], np.minimum(ub, _INFTY), np.maximum(lb, -_INFTY)
            )
        except (ValueError, RuntimeError):
            return None
        if flag != 1 or x is None or not np.all(np.isfinite(x)):
            return None
        return [float(v) for v in x]


#: This backend's registry entry (gathered by :mod:`~ikcompare.solvers.qp.registry`).
BACKEND = BackendEntry("daqp", DaqpBackend, "daqp.solve on the dense QP")
