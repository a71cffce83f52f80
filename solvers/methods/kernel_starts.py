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
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.core.crossing import CROSSABLE, crossed, descent, pick
from ikcompare.solvers.core.problem import residual
from ikcompare.solvers.core.result import BUDGET, CONVERGED, QP_FAILED, IKResult

if TYPE_CHECKING:
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import JointBox, Kinematics

Q = tuple[float, ...]
#: ``start(target, q, cap) -> (q, status, error, iterations)``: one start of a kernel.
Start = Callable[[Sequence[float], Q, int], tuple[Q, str, float, int]]


def make_solve(
    start: Start,
    project: Callable[..., Q],
    limits: JointBox,
    limited: bool,
    loop: LoopOptions,
    name: str,
    backend: str = "",
    kinematics: Kinematics | None = None,
) -> Callable[[Sequence[float], Q], IKResult]:
    """``solve(target, q0)``: the starts of ``start`` under ``loop`` (see the module).

    ``backend``: a QP method's backend name, recorded in the result's extras with the
    number of starts whose QP failed, as the general loop records them. ``kinematics``:
    the FK and Jacobian rows the limit crossings' descent direction is taken from
    (:mod:`~ikcompare.solvers.core.crossing`; None: no crossings).
    """
    violation = _violation_function(limits)
    max_it, budget = loop.max_iterations, loop.budget
    first_cap = min(max_it, budget) if budget else max_it
    clock = time.perf_counter
    own: dict[str, object] = {"backend": backend} if backend else {}
    more_starts = _more_starts_function(
        start, limits, limited, loop, name, own, kinematics, violation
    )

    def solve(target: Sequence[float], q0: Q) -> IKResult:
        t0 = clock()
        q = project(*q0) if limited else q0
        qe, status, err, its = start(target, q, first_cap)
        if status == CONVERGED:  # most solves: the first start succeeds, nothing else runs
            viol = violation(qe)
            if not limited or viol <= LIMIT_TOL:
                return IKResult(name, np.array(qe), status, True, err, its, clock() - t0, viol,
                                0, extras=dict(own))  # fmt: skip
        return more_starts(target, t0, qe, status, err, its)

    return solve


def _more_starts_function(
    start: Start,
    limits: JointBox,
    limited: bool,
    loop: LoopOptions,
    name: str,
    own: dict[str, object],
    kinematics: Kinematics | None,
    violation: Callable[[Q], float],
) -> Callable[[Sequence[float], float, Q, str, float, int], IKResult]:
    """``more_starts(target, t0, q, status, error, iterations)``: a solve after its first start.

    The crossings, restarts and budget of :func:`make_solve`, from a first start that did
    not succeed; ``t0``: the solve's start time (:func:`time.perf_counter`); ``violation``:
    :func:`_violation_function`'s.
    """
    max_it, budget, n_restarts, seed = loop.max_iterations, loop.budget, loop.restarts, loop.seed
    clock = time.perf_counter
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

    def more_starts(
        target: Sequence[float], t0: float, qe: Q, status: str, err: float, its: int
    ) -> IKResult:
        total, restarts, crossings, used = its, 0, 0, 0
        qp_failures = 1 if status == QP_FAILED else 0
        best = (err, qe, status)
        while True:
            nxt = cross(target, qe, used) if crossings < n_cross and status in CROSSABLE else None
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
            qe, status, err, its = start(target, q, cap)
            total += its
            if status == QP_FAILED:
                qp_failures += 1
            ok = status == CONVERGED and ((not limited) or violation(qe) <= LIMIT_TOL)
            if ok or err < best[0]:
                best = (err, qe, status)
            if ok:
                break
        err, qe, status = best
        viol = violation(qe)
        extras: dict[str, object] = {"qp_failures": qp_failures} if qp_failures else {}
        if crossings:
            extras["crossings"] = crossings
        extras.update(own)
        ok = status == CONVERGED and (viol <= LIMIT_TOL or not limited)
        return IKResult(name, np.array(qe), status, ok, err, total, clock() - t0, viol,
                        restarts, extras=extras)  # fmt: skip

    return more_starts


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
