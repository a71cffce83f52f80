"""DAQP called directly: a dual active-set solver, exact on these small dense QPs.

``daqp.solve(H, f, A, bupper, blower)`` with an empty ``A``: the bounds are
simple bounds. Infinite bounds are passed as ±1e30 (DAQP's infinity). About
5 µs per 2-variable QP here, against ≈ 14 µs through qpsolvers.
"""

from __future__ import annotations

import math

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
        """Solve with DAQP; None unless its exit flag says optimal (1).

        The bounds are cut at ±1e30 as ``np.minimum`` and ``np.maximum`` would (a NaN
        stays NaN), in floats; a finite sum has finite terms, so the finiteness tests
        look term by term only when a sum is not finite.
        """
        P, c = qp.P, qp.c
        n = len(c)
        if n not in self._empty:
            self._empty[n] = np.zeros((0, n))
        finite = math.isfinite
        if not finite(sum(c) + sum(sum(row) for row in P)) and not (
            all(finite(v) for v in c) and all(finite(v) for row in P for v in row)
        ):
            return [math.nan] * n
        ub = np.array([_INFTY if w > _INFTY else w for w in qp.ub])
        lb = np.array([-_INFTY if w < -_INFTY else w for w in qp.lb])
        try:
            x, _, flag, _ = self._solve(np.array(P), np.array(c), self._empty[n], ub, lb)
        except (ValueError, RuntimeError):
            return None
        if flag != 1 or x is None:
            return None
        xs = x.tolist()
        if not finite(sum(xs)) and not all(finite(v) for v in xs):
            return None
        return xs


#: This backend's registry entry (gathered by :mod:`~ikcompare.solvers.qp.registry`).
BACKEND = BackendEntry("daqp", DaqpBackend, "daqp.solve on the dense QP")
