"""The result of one solver over N targets: arrays in the fields of :class:`IKResult`."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.core.result import CONVERGED, FloatArray, IKResult
from ikcompare.solvers.core.targets import check_targets, real_array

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
        status: (N,) statuses (:data:`~ikcompare.solvers.core.result.STATUSES`).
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


class _OneAtATime(Protocol):
    """What :func:`solve_each` needs of a solver."""

    model: Any

    @property
    def spec(self) -> str: ...

    def solve(self, target: Any, q0: Any) -> IKResult: ...


def batch_inputs(
    model: Any, sizes: tuple[int, ...], targets: Any, q0: Any, mode: str
) -> tuple[FloatArray, FloatArray]:
    """Validated ``(targets (N, r), q0 (N, n))`` of a ``solve_batch`` call (any solver).

    Raises:
        TargetError, SolverError: malformed targets, guesses or mode.
    """
    t = check_targets(targets, sizes)
    q = real_array(q0, "q0", SolverError)
    n = model.nq
    if q.ndim == 1 and q.shape == (n,):
        q = np.broadcast_to(q, (t.shape[0], n))
    if q.shape != (t.shape[0], n):
        raise SolverError(
            f"q0 has shape {q.shape}; expected ({t.shape[0]}, {n}) or ({n},) "
            f"(one value per joint of {model.chain.name!r})",
            value=q.shape,
        )
    if not np.all(np.isfinite(q)):
        raise SolverError("q0 must be finite", value=None)
    if mode not in (*MODES, "auto"):
        raise SolverError(f"mode = {mode!r}; expected auto, batch or scalar", value=mode)
    return t, q


def solve_each(solver: _OneAtATime, targets: FloatArray, q0: FloatArray) -> BatchResult:
    """The ``scalar`` path of ``solve_batch``: one ``solver.solve`` per row."""
    start = time.perf_counter()
    results = [solver.solve(t, q) for t, q in zip(targets, q0, strict=True)]
    return gather(solver.spec, solver.model.nq, results, time.perf_counter() - start)


def gather(spec: str, n: int, results: list[IKResult], time_s: float) -> BatchResult:
    """The per-target ``results`` of ``spec`` as one ``scalar`` :class:`BatchResult`."""
    m = len(results)
    return BatchResult(
        spec,
        "scalar",
        np.array([r.q for r in results], dtype=np.float64).reshape(m, n),
        np.array([r.status for r in results], dtype=np.str_),
        np.array([bool(r.claimed_success) for r in results], dtype=bool),
        np.array([r.error for r in results], dtype=np.float64),
        np.array([r.iterations for r in results], dtype=np.int64),
        np.array([r.restarts for r in results], dtype=np.int64),
        np.array([r.max_limit_violation for r in results], dtype=np.float64),
        time_s,
    )
