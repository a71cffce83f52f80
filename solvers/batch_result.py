"""The result of one solver over N targets: arrays in the fields of :class:`IKResult`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ikcompare.solvers.ik_result import CONVERGED, FloatArray, IKResult

MODES = ("batch", "scalar")


@dataclass
class BatchResult:
    """What a solver returned for N targets, as the solver itself sees it.

    Row ``i`` is what :meth:`Solver.solve` returns for target ``i`` from guess
    ``i`` (the batched path agrees with the per-target path; tested).

    Attributes:
        solver: The solver spec as given.
        mode: ``batch`` (the vectorised engine) or ``scalar`` (one solve per target).
        q: (N, n) final configurations [rad] or [m].
        status: (N,) statuses (:data:`~ikcompare.solvers.ik_result.STATUSES`).
        claimed_success: (N,) the solver's own claims.
        error: (N,) the solver's final task errors, max(position [m], angle [rad]).
        iterations: (N,) iterations used, summed over restarts.
        restarts: (N,) random restarts used.
        max_limit_violation: (N,) largest distance outside the limits [rad] or [m].
        time_s: Wall time of the whole call [s]; per target ``time_s / N``.
    """

    solver: str
    mode: str
    q: FloatArray
    status: NDArray[np.str_]
    claimed_success: NDArray[np.bool_]
    error: FloatArray
    iterations: NDArray[np.int64]
    restarts: NDArray[np.int64]
    max_limit_violation: FloatArray
    time_s: float

    def __len__(self) -> int:
        """Number of targets."""
        return int(self.q.shape[0])

    @property
    def converged(self) -> NDArray[np.bool_]:
        """(N,) whether the solver reports convergence."""
        out: NDArray[np.bool_] = self.status == CONVERGED
        return out

    def result(self, i: int) -> IKResult:
        """Row ``i`` as an :class:`IKResult` (time: this call's time per target)."""
        return IKResult(
            solver=self.solver,
            q=self.q[i].copy(),
            status=str(self.status[i]),
            claimed_success=bool(self.claimed_success[i]),
            error=float(self.error[i]),
            iterations=int(self.iterations[i]),
            time_s=self.time_s / max(1, len(self)),
            max_limit_violation=float(self.max_limit_violation[i]),
            restarts=int(self.restarts[i]),
        )


def limit_violations(q: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """(N,) largest distance of each row of ``q`` outside ``[lower, upper]`` (0 inside)."""
    out: FloatArray = np.maximum(0.0, np.maximum(lower - q, q - upper).max(axis=1))
    return out
