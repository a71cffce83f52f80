"""The exact box-QP backend: the box QP solved exactly (:mod:`box_qp`), no external solver."""

from __future__ import annotations

import math

from ikcompare.solvers.qp.backend import BackendEntry, QPBackend
from ikcompare.solvers.qp.box_qp import solve_box_qp_small
from ikcompare.solvers.qp.problem import QPStep


class ExactBackend(QPBackend):
    """Solves the step's box QP exactly by face enumeration (n ≤ 6 joints)."""

    name = "exact (box faces enumerated)"
    #: Skip the free face (the caller tried the unconstrained minimiser and it failed).
    skip_free = False

    def solve(self, qp: QPStep) -> list[float] | None:
        """The minimiser of ``qp``, or None if its data is not finite."""
        x = solve_box_qp_small(qp.P, qp.c, qp.lb, qp.ub, self.skip_free)
        if x is None or not all(map(math.isfinite, x)):
            return None
        return x


#: This backend's registry entry (gathered by :mod:`~ikcompare.solvers.qp.registry`).
BACKEND = BackendEntry(
    "exact", ExactBackend, "ikcompare's exact box QP (faces of the box), no external solver"
)
