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
:func:`solve_box_qp_small` solves one QP in plain Python, visiting faces by
the number of active bounds and stopping at the first whose minimiser
satisfies the KKT conditions (feasible, multipliers of the right sign), which
for a convex QP proves it optimal.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ikcompare.solvers.ik_result import FloatArray
from ikcompare.solvers.small_linalg import solve_spd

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
    """
    n, m = c.shape
    out = np.full((n, m), np.nan)
    best_x = np.full((n, m), np.nan)
    best_f = np.full(m, np.inf)
    scale = 1.0 + np.maximum(np.abs(lb), np.abs(ub))
    scale = np.where(np.isfinite(scale), scale, 1.0 + np.abs(c))
    # the working set: columns still without a KKT point, compacted now and then
    ids = np.arange(m)
    Pw, cw, lbw, ubw = P, c, lb, ub
    slack = FEASIBLE_TOL * scale
    gtol = 1e-12 * (1.0 + np.abs(c).max(axis=0))
    alive = np.ones(m, dtype=bool)
    for face in faces(n):
        if skip_free and not any(face):
            continue
        if not alive.any():
            break
        if alive.sum() < 0.6 * alive.size:
            ids, Pw, cw, lbw, ubw = (
                ids[alive],
                Pw[..., alive],
                cw[:, alive],
                lbw[:, alive],
                ubw[:, alive],
            )
            slack, gtol, alive = slack[:, alive], gtol[alive], np.ones(int(alive.sum()), dtype=bool)
        free = [i for i in range(n) if face[i] == 0]
        act = [i for i in range(n) if face[i] != 0]
        x = np.empty_like(cw)
        usable = alive.copy()
        for i in act:
            x[i] = lbw[i] if face[i] < 0 else ubw[i]
            usable &= np.isfinite(x[i])
        if not usable.any():
            continue
        with np.errstate(invalid="ignore"):
            if free:
                rhs = np.empty((len(free), ids.size))
                for a, i in enumerate(free):
                    rhs[a] = -cw[i]
                    for j in act:
                        rhs[a] -= Pw[i, j] * np.where(usable, x[j], 0.0)
                sub = Pw[np.ix_(free, free)] if len(free) < n else Pw
                x[free] = solve_spd(sub, rhs)
            feasible = usable & np.all((x >= lbw - slack) & (x <= ubw + slack), axis=0)
            g = np.einsum("ijm,jm->im", Pw, x) + cw
            kkt = feasible.copy()
            for i in act:
                kkt &= face[i] * g[i] <= gtol
            f = 0.5 * np.einsum("im,im->m", x, g + cw)
        take = feasible & (f < best_f[ids])
        best_f[ids[take]] = f[take]
        best_x[:, ids[take]] = x[:, take]
        out[:, ids[kkt]] = x[:, kkt]
        alive &= ~kkt
    rest = ids[alive]
    out[:, rest] = best_x[:, rest]
    res: FloatArray = np.clip(out, lb, ub)
    return res


def _solve_small(a: list[list[float]], b: list[float]) -> list[float] | None:
    """Solution of the small SPD system ``a x = b`` (Cholesky), None if not positive definite."""
    n = len(b)
    low = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            v = a[i][j] - sum(low[i][k] * low[j][k] for k in range(j))
            if i == j:
                if not v > 0.0:
                    return None
                low[i][i] = math.sqrt(v)
            else:
                low[i][j] = v / low[j][j]
    y = [0.0] * n
    for i in range(n):
        y[i] = (b[i] - sum(low[i][k] * y[k] for k in range(i))) / low[i][i]
    x = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (y[i] - sum(low[k][i] * x[k] for k in range(i + 1, n))) / low[i][i]
    return x


def solve_box_qp_small(
    P: list[list[float]], c: list[float], lb: list[float], ub: list[float]
) -> list[float] | None:
    r"""The minimiser of one box QP (lists) by a primal active-set method; None if not finite.

    From the feasible point :math:`\operatorname{clip}(0, l, u)`: minimise on the
    free variables; if that point is outside the box, step to the first bound
    met and fix that variable; else free the fixed variable whose multiplier has
    the wrong sign, or stop: the KKT conditions hold, so the point is optimal
    (Nocedal & Wright, Algorithm 16.3).
    """
    n = len(c)
    if not all(map(math.isfinite, c)) or not all(math.isfinite(v) for row in P for v in row):
        return None
    x = [min(max(0.0, lo), hi) for lo, hi in zip(lb, ub, strict=True)]
    # 0: free, -1: at lower, +1: at upper
    state = [-1 if x[i] == lb[i] else 1 if x[i] == ub[i] else 0 for i in range(n)]
    gscale = 1e-12 * (1.0 + max(abs(v) for v in c))
    for _ in range(8 * n + 8):
        free = [i for i in range(n) if state[i] == 0]
        if free:
            a = [[P[i][j] for j in free] for i in free]
            b = [-(c[i] + sum(P[i][j] * x[j] for j in range(n) if state[j])) for i in free]
            sol = _solve_small(a, b)
            if sol is None:
                return None
        else:
            sol = []
        p = [0.0] * n
        for i, v in zip(free, sol, strict=True):
            p[i] = v - x[i]
        if max((abs(v) for v in p), default=0.0) <= 1e-15 * (1.0 + max(map(abs, x))):
            g = [sum(P[i][j] * x[j] for j in range(n)) + c[i] for i in range(n)]
            worst, drop = 0.0, -1
            for i in range(n):
                if state[i] and state[i] * g[i] > gscale and state[i] * g[i] > worst:
                    worst, drop = state[i] * g[i], i
            if drop < 0:
                return x
            state[drop] = 0
            continue
        alpha, block, side = 1.0, -1, 0
        for i in free:
            if p[i] < 0.0 and lb[i] - x[i] > alpha * p[i]:
                alpha, block, side = (lb[i] - x[i]) / p[i], i, -1
            elif p[i] > 0.0 and ub[i] - x[i] < alpha * p[i]:
                alpha, block, side = (ub[i] - x[i]) / p[i], i, 1
        x = [v + alpha * d for v, d in zip(x, p, strict=True)]
        if block >= 0:
            x[block] = lb[block] if side < 0 else ub[block]
            state[block] = side
        else:
            for i, v in zip(free, sol, strict=True):
                x[i] = v
    return _enumerate_small(P, c, lb, ub)


def _enumerate_small(
    P: list[list[float]], c: list[float], lb: list[float], ub: list[float]
) -> list[float] | None:
    """Fallback of :func:`solve_box_qp_small`: every face, as :func:`solve_box_qp` does."""
    import numpy as np

    col = solve_box_qp(np.array(P)[..., None], np.array([c]).T, np.array([lb]).T, np.array([ub]).T)
    x = col[:, 0]
    return None if not np.all(np.isfinite(x)) else [float(v) for v in x]
