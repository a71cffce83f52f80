"""The one result type of every numerical IK solver."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ikcompare.models.arrays import FloatArray

CONVERGED = "converged"
MAX_ITERATIONS = "max_iterations"
STALLED = "stalled"
QP_FAILED = "qp_failed"
BUDGET = "budget_exhausted"
NON_FINITE = "non_finite"
TIME_LIMIT = "time_limit"
STATUSES = (CONVERGED, MAX_ITERATIONS, STALLED, QP_FAILED, BUDGET, NON_FINITE, TIME_LIMIT)
#: Each status's code in the batched engine's arrays (its place in :data:`STATUSES`).
STATUS_CODES = {s: i for i, s in enumerate(STATUSES)}
#: ``extras["path"]`` of a solve: the written-out two- or three-joint loop, or the general one.
KERNEL = "kernel"
GENERAL = "general"


@dataclass
class IKResult:
    """What a numerical IK solver returned, as the solver itself sees it.

    Verification against Pinocchio FK and the closed form is done apart, by
    :mod:`ikcompare.compare.verify`; the fields here are the solver's own claims.

    Attributes:
        solver: The solver spec as given (e.g. ``qp[backend=daqp]``).
        q: Final joint configuration [rad] or [m].
        status: One of :data:`STATUSES`.
        claimed_success: The solver's claim: converged and within limits by its
            own account; None when nothing ran.
        error: The solver's final task error: max(position [m], angle [rad]).
        iterations: Iterations used (summed over restarts).
        time_s: Wall time of the solve [s].
        max_limit_violation: Largest distance of ``q`` outside its limits [rad] or [m].
        restarts: Random restarts used.
        trace: Task error after each iteration (only when asked for).
        extras: What else the solve records: ``path`` for ikcompare's own solvers
            (:data:`KERNEL` or :data:`GENERAL`: which loop ran it), and where they apply
            ``crossings``, ``backend``, ``qp_failures``, or a peer's own keys (no ``path``).
    """

    solver: str
    q: FloatArray
    status: str
    claimed_success: bool | None
    error: float
    iterations: int
    time_s: float
    max_limit_violation: float
    restarts: int = 0
    trace: list[float] | None = None
    extras: dict[str, object] = field(default_factory=dict)

    @property
    def converged(self) -> bool:
        """Whether the solver reports convergence."""
        return self.status == CONVERGED


#: The extras key [s] under which an adapter keeps its library's own call time, when it
#: calls the library once per solve and times that call alone (roboticstoolbox, TRAC-IK,
#: IKPy).
LIBRARY_CALL_S = "library_call_s"


def call_time_s(extras: Mapping[str, object], wall_s: float) -> float:
    """The time [s] a solve is charged: its library's own call, else ``wall_s``.

    ``extras`` [:data:`LIBRARY_CALL_S`] where the adapter timed it; ``wall_s`` is the
    whole call's wall time. A peer whose adapter timed its library's call is charged that
    call alone: what a user of that library pays, without ikcompare's Python around it.
    Every other solver is charged its whole ``solve`` call.
    """
    call = extras.get(LIBRARY_CALL_S)
    return float(call) if isinstance(call, float) else wall_s


def limit_violation(q: FloatArray, lower: FloatArray, upper: FloatArray) -> float:
    r"""Largest distance of ``q`` outside ``[lower, upper]`` (0 when inside).

    :math:`\max(0, \max_i (l_i - q_i), \max_i (q_i - u_i))`, in plain floats for one
    finite 1-D ``q`` (the same differences and maxima as numpy's, without its per-call
    cost), else with numpy (NaN, a batch).
    """
    if type(q) is np.ndarray and q.ndim == 1 and q.size <= _PLAIN_MAX:
        qs, lo, hi = q.tolist(), lower.tolist(), upper.tolist()
        if len(lo) == len(qs) == len(hi) and math.isfinite(sum(qs)):
            below = max([a - b for a, b in zip(lo, qs, strict=True)], default=-math.inf)
            above = max([b - a for a, b in zip(hi, qs, strict=True)], default=-math.inf)
            if math.isfinite(below) and math.isfinite(above):
                return float(max(0.0, below, above))
    return float(max(0.0, float(np.max(lower - q)), float(np.max(q - upper))))


#: Largest q the plain-float :func:`limit_violation` takes (a planar chain's joints).
_PLAIN_MAX = 16
