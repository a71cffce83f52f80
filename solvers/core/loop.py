r"""The one iteration loop of every iterative IK method: starts, restarts, stops.

One start from :math:`q_0` (projected onto the limits for a limit-aware
method) repeats: evaluate :math:`e, J, \|e\|`; stop when :math:`\|e\| \le`
``tol`` (``converged``), after ``max_iterations`` steps or the remaining
``budget`` (``max_iterations``), when the error fell by less than a factor
``1 - stall_ratio`` over ``stall_window`` iterations or the step vanished
(``stalled``), when the time limit ran out (``time_limit``), when the method's
subproblem failed (``qp_failed``) or a number overflowed (``non_finite``).
Otherwise the method proposes :math:`\Delta q`, scaled down to ``step_max``;
:math:`q' = \Pi(q + \Delta q)` is evaluated and kept if the method accepts it.

After a failed start of a limit-aware method, a limit crossing (:mod:`crossing`:
the start continues from a pinned joint's other bound) follows while ``crossings``
last and one applies; else a random restart (uniform inside the limits, seeded by
``seed``), until one succeeds, both are used up, or the budget or time runs out
(``budget_exhausted`` / ``time_limit``). The result is the first success, else
the start with the smallest error.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.core.crossing import CROSSABLE, crossed, descent, pick
from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.method import IKMethod, StartRunner
from ikcompare.solvers.core.problem import IKProblem, JointBox
from ikcompare.solvers.core.result import (
    BUDGET,
    CONVERGED,
    GENERAL,
    NON_FINITE,
    QP_FAILED,
    STALLED,
    TIME_LIMIT,
    FloatArray,
    IKResult,
    limit_violation,
)
from ikcompare.solvers.core.stop_rule import VANISH, error_status

_RUNS_STARTS: dict[type, bool] = {}


def runs_starts(cls: type) -> bool:
    """Whether methods of class ``cls`` are :class:`StartRunner` s, checked once per class.

    An ``isinstance`` against a protocol costs about 13 µs; one RR solve about 12.
    """
    known = _RUNS_STARTS.get(cls)
    if known is None:
        known = _RUNS_STARTS[cls] = issubclass(cls, StartRunner)
    return known


def run(problem: IKProblem, method: IKMethod, loop: LoopOptions, name: str) -> IKResult:
    """Run the starts of ``problem`` with ``method`` under ``loop``; never raises on failure."""
    t0 = time.perf_counter()
    deadline = t0 + loop.time_limit_ms * 1e-3 if loop.time_limit_ms > 0.0 else math.inf
    limits = problem.limits
    limited = method.limited
    q_start = limits.project(problem.q0) if limited else problem.q0.copy()
    rng: np.random.Generator | None = None
    total = restarts = qp_failures = crossings = used = 0
    trace: list[float] | None = [] if loop.trace else None
    best: tuple[float, FloatArray, str] | None = None
    runner = method if runs_starts(type(method)) else None
    while True:
        cap = loop.max_iterations
        if loop.budget:
            cap = min(cap, loop.budget - total)
        method.begin(problem)
        if runner is not None:
            q, status, err, its = runner.run_start(problem, loop, q_start, cap, deadline, trace)
        else:
            q, status, err, its = _single_start(
                problem, method, loop, q_start, cap, deadline, trace
            )
        total += its
        if status == QP_FAILED:
            qp_failures += 1
        inside = (not limited) or limit_violation(q, limits.lower, limits.upper) <= LIMIT_TOL
        if best is None or (status == CONVERGED and inside) or err < best[0]:
            best = (err, q, status)
        if status == CONVERGED and inside:
            break
        if status == TIME_LIMIT:
            best = (best[0], best[1], TIME_LIMIT if best[2] != CONVERGED else best[2])
            break
        cross = None
        if limited and crossings < loop.crossings and status in CROSSABLE:
            e, jac, _ = problem.residual(q.tolist())
            cross = pick(q.tolist(), descent(e, jac), limits.lo, limits.hi, limits.crossable, used)
        if loop.budget and total >= loop.budget:
            if cross is not None or restarts < loop.restarts:  # another start would follow
                best = (best[0], best[1], BUDGET if best[2] != CONVERGED else best[2])
            break
        if cross is not None:
            crossings += 1
            used |= cross[1]
            q_start = np.array(crossed(q.tolist(), cross[0], limits.lo, limits.hi))
        elif restarts < loop.restarts:
            restarts += 1
            if rng is None:
                rng = np.random.default_rng(loop.seed)
            q_start = limits.random_legal(rng)
        else:
            break
    return _result(name, method, limits, best, total, restarts, crossings, qp_failures, t0, trace)


def _result(
    name: str,
    method: IKMethod,
    limits: JointBox,
    best: tuple[float, FloatArray, str] | None,
    total: int,
    restarts: int,
    crossings: int,
    qp_failures: int,
    t0: float,
    trace: list[float] | None,
) -> IKResult:
    """The solve's :class:`IKResult`: its best start, its counts and its time."""
    assert best is not None  # the loop runs at least once
    err, q, status = best
    violation = limit_violation(q, limits.lower, limits.upper)
    extras: dict[str, object] = {"qp_failures": qp_failures} if qp_failures else {}
    if crossings:
        extras["crossings"] = crossings
    if method.backend_name:
        extras["backend"] = method.backend_name
    extras["path"] = GENERAL
    return IKResult(
        solver=name,
        q=q,
        status=status,
        # a limit-unaware solver claims success on convergence alone
        claimed_success=status == CONVERGED and (violation <= LIMIT_TOL or not method.limited),
        error=err,
        iterations=total,
        time_s=time.perf_counter() - t0,
        max_limit_violation=violation,
        restarts=restarts,
        trace=trace,
        extras=extras,
    )


def _single_start(
    problem: IKProblem,
    method: IKMethod,
    loop: LoopOptions,
    q_arr: FloatArray,
    cap: int,
    deadline: float,
    trace: list[float] | None,
) -> tuple[FloatArray, str, float, int]:
    window = loop.stall_window
    ratio = loop.stall_ratio
    step_max = loop.step_max
    tol = loop.tol
    limited = method.limited
    project = problem.limits.project_list if method.clips else problem.limits.wrap_list
    history: list[float] = []
    q = q_arr.tolist()
    e, jac, err = problem.residual(q)
    timed = deadline < math.inf
    for it in range(max(cap, 0) + 1):
        if trace is not None and math.isfinite(err):
            trace.append(err)
        status = error_status(err, it, cap, history, window, ratio, tol)
        if status is not None:
            return np.array(q), status, err, it
        if timed and time.perf_counter() > deadline:
            return np.array(q), TIME_LIMIT, err, it
        dq = method.step(problem, q, e, jac, err)
        if dq is None:
            return np.array(q), QP_FAILED, err, it
        norm = math.sqrt(sum([v * v for v in dq]))
        if not math.isfinite(norm):  # e.g. a target so far away that e² overflows
            return np.array(q), NON_FINITE, err, it
        if norm <= VANISH:
            return np.array(q), STALLED, err, it
        if norm > step_max:
            scale = step_max / norm
            q_new = [a + scale * b for a, b in zip(q, dq, strict=True)]
        else:
            q_new = [a + b for a, b in zip(q, dq, strict=True)]
        if limited:
            q_new = project(q_new)
        e_new, jac_new, err_new = problem.residual(q_new)
        if method.accept(e, e_new):
            q, e, jac, err = q_new, e_new, jac_new, err_new
    raise AssertionError("unreachable")  # pragma: no cover
