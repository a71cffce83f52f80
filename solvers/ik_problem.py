r"""What DLS and QP IK share: the task residual, the limits, the start loop.

Task error of a configuration :math:`q` for a target :math:`t`:

.. math::

    e(q) = \begin{bmatrix} t_x - x(q) \\ t_y - y(q) \\ \operatorname{wrap}(t_\varphi - \varphi(q))
    \end{bmatrix}, \qquad \|e\|_{task} = \max(\|e_{xy}\|_2 [m],\ |e_\varphi| [rad])

(the angle row only for pose targets) with :math:`x, y, \varphi` and the
Jacobian from Pinocchio (:meth:`ChainModel.fk_jacobian`). A start stops when
:math:`\|e\|_{task} \le` ``tol`` (converged), after ``max_iterations``, or
when the error has not decreased by a factor ``1 - stall_ratio`` over
``stall_window`` iterations (stalled).

Limits: a box joint is clipped to :math:`[l, u]`; a full-circle joint (range
:math:`\ge 2\pi`, with ``wrap_full_circle``) is wrapped into :math:`[l, l + 2\pi)`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.exceptions import SolverError
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.ik_result import (
    BUDGET,
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    QP_FAILED,
    STALLED,
    FloatArray,
    IKResult,
    limit_violation,
)
from ikcompare.solvers.targets import check_target

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

TWO_PI = 2.0 * math.pi

#: A step function: (problem, q, e, J, λ²) → Δq, or None when its QP failed.
StepFn = Callable[
    ["IKProblem", list[float], list[float], list[list[float]], float], list[float] | None
]


class IKProblem:
    """One IK problem: model, target, initial guess and options, validated."""

    def __init__(
        self,
        model: ChainModel,
        target: Sequence[float],
        q0: Sequence[float] | FloatArray,
        options: IKOptions,
    ) -> None:
        """Validate the target and ``q0``; raise a project exception on misuse."""
        self.model = model
        self.target = check_target(target)
        q0_arr = np.asarray(q0, dtype=np.float64).ravel()
        if q0_arr.shape != (model.nq,):
            raise SolverError(
                f"q0 has {q0_arr.size} values {q0_arr.tolist()}; expected {model.nq} "
                f"(one per joint of {model.chain.name!r})",
                value=q0_arr.tolist(),
            )
        if not np.all(np.isfinite(q0_arr)):
            raise SolverError(f"q0 = {q0_arr.tolist()} must be finite", value=q0_arr.tolist())
        self.q0 = q0_arr
        self.options = options
        self.rows = 3 if len(self.target) == 3 else 2
        self.t = np.array(self.target[:2])
        self.lower = model.lower
        self.upper = model.upper
        circle = model.full_circle
        self.circle = circle if options.wrap_full_circle else np.zeros_like(circle)
        self.box = ~self.circle
        self.mid = 0.5 * (self.lower + self.upper)
        self._lo = self.lower.tolist()
        self._hi = self.upper.tolist()
        self._circle = self.circle.tolist()

    # -- task ------------------------------------------------------------------
    def residual(self, q: FloatArray) -> tuple[list[float], list[list[float]], float]:
        """Task error ``e`` (rows), Jacobian ``J`` (rows × n, lists) and ``‖e‖_task`` at ``q``."""
        fk, jac = self.model.fk_jacobian_lists(q)
        ex = self.target[0] - fk[0]
        ey = self.target[1] - fk[1]
        err = math.hypot(ex, ey)
        if self.rows == 3:
            ephi = math.remainder(self.target[2] - fk[2], TWO_PI)
            err = max(err, abs(ephi))
            return [ex, ey, ephi], jac, err
        return [ex, ey], jac[:2], err

    def damping(self, e: list[float], jac: list[list[float]]) -> float:
        r"""Damping :math:`\lambda^2` of the configured scheme (see :class:`IKOptions`)."""
        opt = self.options
        if opt.damping == "fixed":
            return opt.damping_value**2
        if opt.damping == "error":
            return 0.5 * sum(v * v for v in e) + opt.damping_bias
        j = np.array(jac)
        sigma_min = math.sqrt(max(0.0, float(np.linalg.eigvalsh(j @ j.T)[0])))
        eps = opt.sigma_threshold
        if sigma_min >= eps:
            return opt.damping_bias
        return opt.damping_value**2 * (1.0 - (sigma_min / eps) ** 2) + opt.damping_bias

    # -- limits ----------------------------------------------------------------
    def project(self, q: FloatArray) -> FloatArray:
        """Clip box joints to their limits; wrap full-circle joints into [l, l + 2π)."""
        return np.array(self.project_list(q.tolist()))

    def project_list(self, q: list[float]) -> list[float]:
        """:meth:`project` on a list of floats."""
        out = []
        for v, lo, hi, circ in zip(q, self._lo, self._hi, self._circle, strict=True):
            if circ:
                out.append(lo + (v - lo) % TWO_PI)
            else:
                out.append(lo if v < lo else hi if v > hi else v)
        return out

    def random_legal(self, rng: np.random.Generator) -> FloatArray:
        """A uniformly random configuration within the limits."""
        hi = np.where(self.circle, self.lower + TWO_PI, self.upper)
        return self.lower + rng.random(self.lower.size) * (hi - self.lower)


def run(problem: IKProblem, step: StepFn, name: str, limited: bool = True) -> IKResult:
    """Run starts (the initial guess, then random restarts) and return the result.

    Args:
        problem: The problem.
        step: The solver's step function.
        name: Solver name for the result.
        limited: Whether the solver keeps ``q`` within limits (projection).
    """
    opt = problem.options
    t0 = time.perf_counter()
    q_start = problem.project(problem.q0) if limited else problem.q0.copy()
    rng: np.random.Generator | None = None
    total = 0
    trace: list[float] | None = [] if opt.trace else None
    best: tuple[float, FloatArray, str] | None = None
    restarts = 0
    qp_failures = 0
    for attempt in range(opt.restarts + 1):
        budget = opt.max_iterations
        if opt.restart_iterations:
            budget = min(budget, opt.restart_iterations - total)
        q, status, err, its = _single_start(problem, q_start, step, budget, limited, trace)
        total += its
        if status == QP_FAILED:
            qp_failures += 1
        inside = (not limited) or limit_violation(q, problem.lower, problem.upper) <= 1e-9
        if best is None or (status == CONVERGED and inside) or err < best[0]:
            best = (err, q, status)
        if status == CONVERGED and inside:
            break
        if opt.restart_iterations and total >= opt.restart_iterations:
            if attempt < opt.restarts:
                best = (best[0], best[1], BUDGET if best[2] != CONVERGED else best[2])
            break
        if attempt < opt.restarts:
            restarts += 1
            if rng is None:
                rng = np.random.default_rng(opt.seed)
            q_start = problem.random_legal(rng)
    if best is None:  # pragma: no cover - the loop runs at least once
        raise SolverError("no start was run")
    err, q, status = best
    violation = limit_violation(q, problem.lower, problem.upper)
    return IKResult(
        solver=name,
        q=q,
        status=status,
        # a limit-unaware solver claims success on convergence alone
        claimed_success=status == CONVERGED and (violation <= 1e-9 or not limited),
        error=err,
        iterations=total,
        time_s=time.perf_counter() - t0,
        max_limit_violation=violation,
        restarts=restarts,
        trace=trace,
        extras={"qp_failures": qp_failures} if qp_failures else {},
    )


def _single_start(
    problem: IKProblem,
    q_arr: FloatArray,
    step: StepFn,
    budget: int,
    limited: bool,
    trace: list[float] | None,
) -> tuple[FloatArray, str, float, int]:
    opt = problem.options
    window = opt.stall_window
    history: list[float] = []
    step_max = opt.step_max
    tol = opt.tol
    q = q_arr.tolist()
    for it in range(max(budget, 0) + 1):
        e, jac, err = problem.residual(q_arr)
        if not math.isfinite(err):
            return q_arr, NON_FINITE, err, it
        if trace is not None:
            trace.append(err)
        if err <= tol:
            return q_arr, CONVERGED, err, it
        if it == budget:
            return q_arr, MAX_ITERATIONS, err, it
        history.append(err)
        if (
            window
            and len(history) > window
            and err > (1.0 - opt.stall_ratio) * history[-1 - window]
        ):
            return q_arr, STALLED, err, it
        dq = step(problem, q, e, jac, problem.damping(e, jac))
        if dq is None:
            return q_arr, QP_FAILED, err, it
        norm = math.sqrt(sum(v * v for v in dq))
        if not math.isfinite(norm):  # e.g. a target so far away that e² overflows
            return q_arr, NON_FINITE, err, it
        if norm <= 1e-15:
            return q_arr, STALLED, err, it
        scale = step_max / norm if norm > step_max else 1.0
        q = [a + scale * b for a, b in zip(q, dq, strict=True)]
        if limited:
            q = problem.project_list(q)
        q_arr = np.array(q)
    raise AssertionError("unreachable")  # pragma: no cover
