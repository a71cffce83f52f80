"""The starts, restarts and budget around a written-out kernel's one start.

The rules of :func:`ik_loop.run` (:mod:`~ikcompare.solvers.core.loop`) for the
two- and three-joint kernels, in plain floats: the first start from ``q0``
(projected onto the limits for a limit-aware method), then seeded random legal
restarts (``default_rng(seed)``, the same sequence for every solve, drawn once and
kept), each failed start followed by a limit crossing where one applies
(:mod:`~ikcompare.solvers.core.crossing`) before a restart, until one succeeds
within the limits, both are used up or the budget runs out (``budget_exhausted``).
The result is the first success, else the start with the smallest error.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.core.crossing import CROSSABLE, crossed, descent, pick
from ikcompare.solvers.core.problem import residual
from ikcompare.solvers.core.result import BUDGET, CONVERGED, KERNEL, QP_FAILED, IKResult

if TYPE_CHECKING:
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import JointBox, Kinematics

Q = tuple[float, ...]
#: Where a start is taken up: ``(iterations so far, the stall history, LM's μ)``, the
#: history one error per iteration (only the last ``stall_window`` are read), μ None for
#: a method without one; a start given None begins at its first iteration.
At = tuple[int, list[float], float | None]
#: ``start(target, q, cap, at) -> (q, status, error, iterations)``: one start of a kernel
#: from ``q``, or (``at``) its rest from the iterate ``q`` it had reached.
Start = Callable[[Sequence[float], Q, int, At | None], tuple[Q, str, float, int]]


def resumed(at: At | None, mu: float) -> tuple[int, list[float], float]:
    """A start's first ``(iteration, stall history, μ)``: 0, [] and ``mu``, or ``at``'s."""
    if at is None:
        return 0, [], mu
    return at[0], at[1], mu if at[2] is None else at[2]


#: ``resume(target, q, total, restarts, crossings, used, best) -> (q, status, error,
#: iterations, restarts)``: a solve taken up at the start that begins at ``q``, after
#: ``total`` iterations, ``restarts`` restarts and ``crossings`` crossings (``used``: the
#: crossing bits spent), ``best`` = ``(error, q, status)`` of the starts before it.
Resume = Callable[
    [Sequence[float], Q, int, int, int, int, tuple[float, Q, str]], tuple[Q, str, float, int, int]
]


class Kernel(NamedTuple):
    """A written-out kernel's entry points (see :func:`make_solve`).

    A solve, the same solve taken up at a later start, and one start alone.
    """

    solve: Callable[[Sequence[float], Q], IKResult]
    resume: Resume
    start: Start


def make_solve(
    start: Start,
    project: Callable[..., Q],
    limits: JointBox,
    limited: bool,
    loop: LoopOptions,
    name: str,
    backend: str = "",
    kinematics: Kinematics | None = None,
) -> Kernel:
    """The :class:`Kernel` of ``start``: ``solve(target, q0)``, ``resume`` and ``start``.

    ``solve`` runs the starts of ``start`` under ``loop`` as the module says; ``resume``
    the same solve taken up at a later start; ``start`` is ``start`` itself, with which
    the batched engine's tail finishes a start.

    ``backend``: a QP method's backend name, recorded in the result's extras with the
    number of starts whose QP failed, as the general loop records them. ``kinematics``:
    the FK and Jacobian rows the limit crossings' descent direction is taken from
    (:mod:`~ikcompare.solvers.core.crossing`; None: no crossings).

    ``resume`` is what the batched engine's tail calls for a row it hands over after its
    first start (:mod:`~ikcompare.solvers.batch.loop`): given the state the starts before
    had left, it runs the rest, so the earlier starts are not paid twice. Its answer is
    ``solve``'s from ``q0``, bit for bit, when that state is the one ``solve`` reaches.
    """
    violation = _violation_function(limits)
    max_it, budget = loop.max_iterations, loop.budget
    first_cap = min(max_it, budget) if budget else max_it
    clock = time.perf_counter
    own: dict[str, object] = {"backend": backend, "path": KERNEL} if backend else {"path": KERNEL}
    starts = _starts_function(start, limits, limited, loop, kinematics, violation)

    def solve(target: Sequence[float], q0: Q) -> IKResult:
        t0 = clock()
        q = project(*q0) if limited else q0
        qe, status, err, its = start(target, q, first_cap, None)
        if status == CONVERGED:  # most solves: the first start succeeds, nothing else runs
            viol = violation(qe)
            if not limited or viol <= LIMIT_TOL:
                return IKResult(name, np.array(qe), status, True, err, its, clock() - t0, viol,
                                0, None, own.copy())  # fmt: skip
        failed = 1 if status == QP_FAILED else 0
        (err, qe, status), total, restarts, crossings, failed = starts(
            target, None, (qe, status), its, 0, 0, 0, failed, (err, qe, status)
        )
        viol = violation(qe)
        extras: dict[str, object] = {"qp_failures": failed} if failed else {}
        if crossings:
            extras["crossings"] = crossings
        extras.update(own)
        ok = status == CONVERGED and (viol <= LIMIT_TOL or not limited)
        return IKResult(name, np.array(qe), status, ok, err, total, clock() - t0, viol,
                        restarts, extras=extras)  # fmt: skip

    def resume(
        target: Sequence[float],
        q: Q,
        total: int,
        restarts: int,
        crossings: int,
        used: int,
        best: tuple[float, Q, str],
    ) -> tuple[Q, str, float, int, int]:
        (err, qe, status), total, restarts, _, _ = starts(
            target, q, None, total, restarts, crossings, used, 0, best
        )
        return qe, status, err, total, restarts

    return Kernel(solve, resume, start)


#: ``starts(target, q, last, total, restarts, crossings, used, qp_failures, best)`` →
#: ``(best, total, restarts, crossings, qp_failures)``; see :func:`_starts_function`.
Starts = Callable[
    [Sequence[float], Q | None, tuple[Q, str] | None, int, int, int, int, int,
     tuple[float, Q, str]],
    tuple[tuple[float, Q, str], int, int, int, int],
]  # fmt: skip


def _starts_function(
    start: Start,
    limits: JointBox,
    limited: bool,
    loop: LoopOptions,
    kinematics: Kinematics | None,
    violation: Callable[[Q], float],
) -> Starts:
    """The crossings, restarts and budget of :func:`make_solve`, from any point of a solve.

    ``starts(target, q, last, total, restarts, crossings, used, qp_failures, best)``:
    either a start that begins at ``q`` runs first (``last`` None), or ``q`` is None and
    ``last`` = ``(q, status)`` is the start that just ended without success, whose
    crossing or restart comes next. The counts and ``best = (error, q, status)`` are
    those of the starts before; ``violation``: :func:`_violation_function`'s.
    """
    max_it, budget, n_restarts, seed = loop.max_iterations, loop.budget, loop.restarts, loop.seed
    n_cross = loop.crossings if limited and kinematics is not None and any(limits.crossable) else 0
    draws: list[Q] = []
    rng: list[np.random.Generator] = []

    def restart_start(attempt: int) -> Q:
        while len(draws) <= attempt:
            if not rng:
                rng.append(np.random.default_rng(seed))
            draws.append(tuple(limits.random_legal(rng[0]).tolist()))
        return draws[attempt]

    def cross(target: Sequence[float], q: Q, used: int) -> tuple[int, int] | None:
        assert kinematics is not None
        e, jac, _ = residual(kinematics, target, list(q))
        return pick(q, descent(e, jac), limits.lo, limits.hi, limits.crossable, used)

    def starts(
        target: Sequence[float],
        q: Q | None,
        last: tuple[Q, str] | None,
        total: int,
        restarts: int,
        crossings: int,
        used: int,
        qp_failures: int,
        best: tuple[float, Q, str],
    ) -> tuple[tuple[float, Q, str], int, int, int, int]:
        qe, status = last if last is not None else ((), "")
        while True:
            if q is None:  # the next start: a crossing, else a restart, else the end
                nxt = (
                    cross(target, qe, used) if crossings < n_cross and status in CROSSABLE
                    else None
                )  # fmt: skip
                if budget and total >= budget:
                    if (nxt is not None or restarts < n_restarts) and best[2] != CONVERGED:
                        best = (best[0], best[1], BUDGET)
                    break
                if nxt is not None:
                    crossings += 1
                    used |= nxt[1]
                    q = tuple(crossed(qe, nxt[0], limits.lo, limits.hi))
                elif restarts < n_restarts:
                    q = restart_start(restarts)
                    restarts += 1
                else:
                    break
            cap = min(max_it, budget - total) if budget else max_it
            qe, status, err, its = start(target, q, cap, None)
            q = None
            total += its
            if status == QP_FAILED:
                qp_failures += 1
            ok = status == CONVERGED and ((not limited) or violation(qe) <= LIMIT_TOL)
            if ok or err < best[0]:
                best = (err, qe, status)
            if ok:
                break
        return best, total, restarts, crossings, qp_failures

    return starts


def _violation_function(limits: JointBox) -> Callable[[Q], float]:
    """``violation(q)``: max(0, lo1 − q1, q1 − hi1, lo2 − q2, ...), in that order.

    Written out for two and three joints (``max(a, b)`` as ``b if b > a else a``:
    the same value as the builtin's, a NaN included, which never replaces the maximum).
    """
    bounds = tuple(zip(limits.lo, limits.hi, strict=True))
    if len(bounds) == 2:
        (l1, h1), (l2, h2) = bounds

        def two(q: Q) -> float:
            a, b = q
            out, x, y = 0.0, l1 - a, a - h1
            out = x if x > out else out
            out = y if y > out else out
            x, y = l2 - b, b - h2
            out = x if x > out else out
            return y if y > out else out

        return two
    if len(bounds) == 3:
        (l1, h1), (l2, h2), (l3, h3) = bounds

        def three(q: Q) -> float:
            a, b, c = q
            out, x, y = 0.0, l1 - a, a - h1
            out = x if x > out else out
            out = y if y > out else out
            x, y = l2 - b, b - h2
            out = x if x > out else out
            out = y if y > out else out
            x, y = l3 - c, c - h3
            out = x if x > out else out
            return y if y > out else out

        return three
    return lambda q: _violation(q, bounds)


def _violation(q: Q, bounds: Sequence[tuple[float, float]]) -> float:
    """max(0, lo1 − q1, q1 − hi1, lo2 − q2, ...), in that order."""
    out = 0.0
    for v, (lo, hi) in zip(q, bounds, strict=True):
        out = max(out, lo - v, v - hi)
    return out
