"""The interface every QP backend implements: solve one :class:`QPStep`, keep warm state.

A backend object belongs to one solver (one sequence of solves): warm-start
state never crosses solvers, so a sequence of solves gives the same numbers
whatever else runs. A failed QP returns None (the loop's status ``qp_failed``);
a backend never raises for a QP it cannot solve and never prints to stdout.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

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


@dataclass(frozen=True)
class BackendEntry:
    """A direct backend's registry entry, declared beside its implementation (``BACKEND``).

    Attributes:
        name: The ``backend`` option's value.
        make: ``make() -> QPBackend`` (a new object, its own warm state, per solver).
        why: How it is called and why (``config.backend_settings.reason`` in ``run.json``).
    """

    name: str
    make: Callable[[], QPBackend]
    why: str
