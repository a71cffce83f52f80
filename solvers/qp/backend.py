"""The interface every QP backend implements: solve one :class:`QPStep`, keep warm state.

A backend object belongs to one solver (one sequence of solves): warm-start
state never crosses solvers, so a sequence of solves gives the same numbers
whatever else runs. A failed QP returns None (the loop's status ``qp_failed``);
a backend never raises for a QP it cannot solve and never prints to stdout.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

from ikcompare.solvers.qp.problem import QPStep


class QPBackend(ABC):
    """A QP solver for the box-constrained IK step.

    Attributes:
        name: What it is, for results (e.g. ``osqp (direct, warm)``).
    """

    name: str = ""

    @abstractmethod
    def solve(self, qp: QPStep) -> list[float] | None:
        """The minimiser of ``qp``, or None if the backend failed."""
