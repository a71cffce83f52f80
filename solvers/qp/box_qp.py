r"""The exact solution of small box-constrained QPs, for many QPs at once.

.. math:: \min_x\ \tfrac12 x^T P x + c^T x \quad \text{s.t.} \quad l \le x \le u

with :math:`P` symmetric positive definite (the damped IK step, :mod:`qp_problem`)
and :math:`n \le` :data:`MAX_JOINTS` variables. Every *face* of the box is
enumerated: each variable free, at its lower or at its upper bound
(:math:`3^n` faces; faces with an infinite bound are skipped). On a face the
minimiser of the objective over its affine hull solves the free rows
:math:`P_{FF} x_F = -(c_F + P_{FA} x_A)`.

Proof of optimality: the QP's unique minimiser :math:`x^*` lies in the relative
interior of some face, so that face's minimiser *is* :math:`x^*` and is
feasible; every other feasible face minimiser is a feasible point, with an
objective :math:`\ge f(x^*)`. The feasible face minimiser of least objective is
therefore :math:`x^*`: no external solver, no iteration, no tolerance beyond
the feasibility test of :data:`FEASIBLE_TOL` (relative), after which the
result is clipped into the box.

:func:`solve_box_qp` evaluates every face for M QPs with numpy;
:func:`solve_box_qp_small` solves one QP in plain Python floats with the same
faces in the same order and the same arithmetic, stopping at the first face whose
minimiser satisfies the KKT conditions (feasible, multipliers of the right sign),
which for a convex QP proves it optimal: its result is the batched one, bit for bit.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from ikcompare.solvers.core.result import FloatArray
from ikcompare.solvers.core.small_linalg import dot, sym_solve

#: Largest number of variables (3^n faces are enumerated).
MAX_JOINTS = 6
#: Relative slack of the feasibility test of a face minimiser.
FEASIBLE_TOL = 1e-12

_FACES: dict[int, list[tuple[int, ...]]] = {}


def faces(n: int) -> list[tuple[int, ...]]:
    """Every face of an n-box: per variable 0 (free), -1 (at lower) or +1 (at upper)."""
    if n not in _FACES:
        _FACES[n] = sorted(itertools.product((0, -1, 1), repeat=n), key=lambda f: sum(map(abs, f)))
    return _FACES[n]


def _scales(c: FloatArray, lb: FloatArray, ub: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(slack of the feasibility test (n, M), tolerance of the multipliers' sign (M,))``.

    Slack :data:`FEASIBLE_TOL` · (1 + max(|l|, |u|)) per variable (1 + |c| where a bound
    is infinite); sign tolerance 1e-12 · (1 + max |c|). :func:`_scales_small` on floats.
    """
    scale = 1.0 + np.maximum(np.abs(lb), np.abs(ub))
    scale = np.where(np.isfinite(scale), scale, 1.0 + np.abs(c))
    return FEASIBLE_TOL * scale, 1e-12 * (1.0 + np.abs(c).max(axis=0))


def _scales_small(c: list[float], lb: list[float], ub: list[float]) -> tuple[list[float], float]:
    """:func:`_scales` of one QP, on floats (the same bits)."""
    slack = []
    for ci, lo, hi in zip(c, lb, ub, strict=True):
        scale = 1.0 + max(abs(lo), abs(hi))
        slack.append(FEASIBLE_TOL * (scale if math.isfinite(scale) else 1.0 + abs(ci)))
    return slack, 1e-12 * (1.0 + max(abs(v) for v in c))


def _face_rhs(P: Any, c: Any, x: Any, free: list[int], act: list[int]) -> list[Any]:
    r"""Right-hand side :math:`-(c_F + P_{FA} x_A)` of a face's free rows, in a fixed order."""
    rhs = []
    for i in free:
        r = -c[i]
        for j in act:
            r = r - P[i][j] * x[j]
        rhs.append(r)
    return rhs


def _gradient(P: Any, c: Any, x: Any, n: int) -> list[Any]:
    r""":math:`g = P x + c`, each entry summed in order."""
    return [dot([P[i][j] for j in range(n)], x) + c[i] for i in range(n)]


def solve_box_qp(
    P: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, skip_free: bool = False
) -> FloatArray:
    """Minimisers (n, M) of M box QPs (batch axis last): P (n, n, M); c, lb, ub (n, M).

    Faces are visited by their number of active bounds; a QP leaves the working
    set at the first face whose minimiser satisfies the KKT conditions
    (feasible, multipliers of the right sign). A QP that none satisfies within
    rounding takes the feasible face minimiser of least objective (the proof
    above). Columns whose QP has no feasible face minimiser (a non-finite input)
    are NaN. ``skip_free``: the caller knows the unconstrained minimiser is
    infeasible (the QP step's shortcut failed), so the free face is not tried.
    The arithmetic of :func:`solve_box_qp_small`, column by column.
    """
    n, m = c.shape
    out = np.full((n, m), np.nan)
    best_x = np.full((n, m), np.nan)
    best_f = np.full(m, np.inf)
    slack, gtol = _scales(c, lb, ub)
    # the working set: columns still without a KKT point, compacted now and then
    ids = np.arange(m)
    Pw, cw, lbw, ubw = P, c, lb, ub
    alive = np.ones(m, dtype=bool)
    for face in faces(n):
        if skip_free and not any(face):
            continue
        if not alive.any():
            break
        if alive.sum() < 0.6 * alive.size:
            ids, Pw, cw = ids[alive], Pw[..., alive], cw[:, alive]
            lbw, ubw, slack = lbw[:, alive], ubw[:, alive], slack[:, alive]
            gtol, alive = gtol[alive], np.ones(int(alive.sum()), dtype=bool)
        free = [i for i in range(n) if face[i] == 0]
        act = [i for i in range(n) if face[i] != 0]
        x = np.empty_like(cw)
        usable = alive.copy()
        for i in act:
            x[i] = lbw[i] if face[i] < 0 else ubw[i]
            usable &= np.isfinite(x[i])
        if not usable.any():
            continue
        with np.errstate(all="ignore"):
            if free:
                xa = np.where(usable, x, 0.0)
                sub = Pw[np.ix_(free, free)] if len(free) < n else Pw
                x[free] = np.array(sym_solve(sub, _face_rhs(Pw, cw, xa, free, act)))
            feasible = usable & np.all((x >= lbw - slack) & (x <= ubw + slack), axis=0)
            g = _gradient(Pw, cw, x, n)
            kkt = feasible.copy()
            for i in act:
                kkt &= face[i] * g[i] <= gtol
            f = 0.5 * dot(x, [g[i] + cw[i] for i in range(n)])
        take = feasible & (f < best_f[ids])
        best_f[ids[take]] = f[take]
        best_x[:, ids[take]] = x[:, take]
        out[:, ids[kkt]] = x[:, kkt]
        alive &= ~kkt
    rest = ids[alive]
    out[:, rest] = best_x[:, rest]
    res: FloatArray = np.clip(out, lb, ub)
    return res


_FACE_PLANS: dict[int, list[tuple[tuple[int, ...], list[int], list[int]]]] = {}


def _face_plans(n: int) -> list[tuple[tuple[int, ...], list[int], list[int]]]:
    """:func:`faces` with each face's free and active variables, computed once per n."""
    if n not in _FACE_PLANS:
        _FACE_PLANS[n] = [
            (f, [i for i in range(n) if f[i] == 0], [i for i in range(n) if f[i] != 0])
            for f in faces(n)
        ]
    return _FACE_PLANS[n]


def solve_box_qp_small(
    P: list[list[float]],
    c: list[float],
    lb: list[float],
    ub: list[float],
    skip_free: bool = False,
) -> list[float] | None:
    """The minimiser of one box QP (lists) by the faces of :func:`solve_box_qp`; None if none.

    The same faces in the same order, each with the same arithmetic on floats, so a
    per-target solve returns the bits of the batched one; the first face whose
    minimiser satisfies the KKT conditions ends the search. (The sums of
    :func:`_gradient` and of the objective are written out: the same order, no lists.)
    """
    n = len(c)
    isfinite = math.isfinite
    for v in c:
        if not isfinite(v):
            return None
    for row in P:
        for v in row:
            if not isfinite(v):
                return None
    slack, gtol = _scales_small(c, lb, ub)
    best: list[float] | None = None
    best_f = math.inf
    rng = range(n)
    for face, free, act in _face_plans(n):
        if skip_free and not act:
            continue
        x = [0.0] * n
        usable = True
        for i in act:
            v = lb[i] if face[i] < 0 else ub[i]
            if not isfinite(v):
                usable = False
                break
            x[i] = v
        if not usable:
            continue
        if free:
            sub = [[P[i][j] for j in free] for i in free]
            try:
                sol = sym_solve(sub, _face_rhs(P, c, x, free, act))
            except ZeroDivisionError:
                continue
            for i, v in zip(free, sol, strict=True):
                x[i] = v
        feasible = True
        for i in rng:
            if not lb[i] - slack[i] <= x[i] <= ub[i] + slack[i]:
                feasible = False
                break
        if not feasible:
            continue
        g = []
        for i in rng:  # _gradient: dot(P[i], x) + c[i], summed from j = 0
            row = P[i]
            acc = row[0] * x[0]
            for j in range(1, n):
                acc = acc + row[j] * x[j]
            g.append(acc + c[i])
        f = x[0] * (g[0] + c[0])  # 0.5 · dot(x, g + c), summed in order
        for i in range(1, n):
            f = f + x[i] * (g[i] + c[i])
        f = 0.5 * f
        if f < best_f:
            best, best_f = x, f
        kkt = True
        for i in act:
            if not face[i] * g[i] <= gtol:
                kkt = False
                break
        if kkt:
            return [min(max(v, lo), hi) for v, lo, hi in zip(x, lb, ub, strict=True)]
    if best is None:
        return None
    return [min(max(v, lo), hi) for v, lo, hi in zip(best, lb, ub, strict=True)]
