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


def feasibility_slack(c: float, lo: float, hi: float) -> float:
    """One variable's slack of the feasibility test, on floats (:func:`_scales`' bits).

    :data:`FEASIBLE_TOL` · (1 + max(|lo|, |hi|)), or · (1 + |c|) where a bound is infinite.
    """
    alo, ahi = abs(lo), abs(hi)
    scale = 1.0 + (ahi if ahi > alo else alo)
    return FEASIBLE_TOL * (scale if math.isfinite(scale) else 1.0 + abs(c))


def _scales_small(c: list[float], lb: list[float], ub: list[float]) -> tuple[list[float], float]:
    """:func:`_scales` of one QP, on floats (the same bits)."""
    slack = []
    top = 0.0
    for ci, lo, hi in zip(c, lb, ub, strict=True):
        slack.append(feasibility_slack(ci, lo, hi))
        aci = abs(ci)
        if aci > top:
            top = aci
    return slack, 1e-12 * (1.0 + top)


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
_PLAN_OF: dict[int, dict[tuple[int, ...], tuple[list[int], list[int]]]] = {}


def _face_plans(n: int) -> list[tuple[tuple[int, ...], list[int], list[int]]]:
    """:func:`faces` with each face's free and active variables, computed once per n."""
    if n not in _FACE_PLANS:
        _FACE_PLANS[n] = [
            (f, [i for i in range(n) if f[i] == 0], [i for i in range(n) if f[i] != 0])
            for f in faces(n)
        ]
        _PLAN_OF[n] = {f: (free, act) for f, free, act in _FACE_PLANS[n]}
    return _FACE_PLANS[n]


def _point_small(
    P: list[list[float]],
    c: list[float],
    lb: list[float],
    ub: list[float],
    face: tuple[int, ...],
    free: list[int],
    act: list[int],
    slack: list[float],
) -> tuple[list[float], bool] | None:
    """One face's minimiser on floats and whether it is feasible (None: unusable or singular)."""
    n = len(c)
    x = [0.0] * n
    for i in act:
        v = lb[i] if face[i] < 0 else ub[i]
        if not math.isfinite(v):
            return None
        x[i] = v
    if free:
        try:
            if act:
                sol = sym_solve(
                    [[P[i][j] for j in free] for i in free], _face_rhs(P, c, x, free, act)
                )
            else:  # the free face: P itself, right-hand side -c
                sol = sym_solve(P, [-v for v in c])
        except ZeroDivisionError:
            return None
        for i, v in zip(free, sol, strict=True):
            x[i] = v
    for i in range(n):
        if not lb[i] - slack[i] <= x[i] <= ub[i] + slack[i]:
            return x, False
    return x, True


def _gradient_small(P: list[list[float]], c: list[float], x: list[float]) -> list[float]:
    """:func:`_gradient` on floats: dot(P[i], x) + c[i], summed from j = 0."""
    n = len(c)
    g = []
    for i in range(n):
        row = P[i]
        acc = row[0] * x[0]
        for j in range(1, n):
            acc = acc + row[j] * x[j]
        g.append(acc + c[i])
    return g


def _kkt_small(face: tuple[int, ...], act: list[int], g: list[float], gtol: float) -> bool:
    """Whether every active bound's multiplier has the right sign (within ``gtol``)."""
    for i in act:
        if not face[i] * g[i] <= gtol:
            return False
    return True


def _clamp_face(
    x: list[float], lb: list[float], ub: list[float], slack: list[float]
) -> tuple[int, ...]:
    """The face that clamps each bound ``x`` violates (beyond the slack)."""
    return tuple(
        -1 if v < lo - sl else 1 if v > hi + sl else 0
        for v, lo, hi, sl in zip(x, lb, ub, slack, strict=True)
    )


def _guess_small(
    P: list[list[float]],
    c: list[float],
    lb: list[float],
    ub: list[float],
    slack: list[float],
    gtol: float,
    skip_free: bool,
) -> list[float] | None:
    """The KKT point, if one of two guessed faces holds it (else None: enumerate).

    The guess: clamp the bounds that the free face's minimiser violates; then, from
    that face's minimiser, free the bounds with a multiplier of the wrong sign and clamp
    the newly violated ones. The QP's KKT point is unique, so a face that passes the
    KKT test here is the one the enumeration would stop at.
    """
    n = len(c)
    plans = _PLAN_OF[n]
    got = _point_small(P, c, lb, ub, (0,) * n, list(range(n)), [], slack)
    if got is None:
        return None
    x, feasible = got
    if feasible:
        return None if skip_free else x  # the free face: the enumeration's first
    tried = {(0,) * n}
    face = _clamp_face(x, lb, ub, slack)
    for _ in range(2):
        if face in tried:
            return None
        tried.add(face)
        free, act = plans[face]
        got = _point_small(P, c, lb, ub, face, free, act, slack)
        if got is None:
            return None
        x, feasible = got
        g = _gradient_small(P, c, x)
        if feasible and _kkt_small(face, act, g, gtol):
            return x
        clamp = _clamp_face(x, lb, ub, slack)
        face = tuple((f if f * g[i] <= gtol else 0) if f else clamp[i] for i, f in enumerate(face))
    return None


def solve_box_qp_small(
    P: list[list[float]],
    c: list[float],
    lb: list[float],
    ub: list[float],
    skip_free: bool = False,
    guess: bool = True,
) -> list[float] | None:
    """The minimiser of one box QP (lists) by the faces of :func:`solve_box_qp`; None if none.

    First (with ``guess``) two guessed faces (:func:`_guess_small`: nine in ten IK steps
    end there), then the faces of :func:`solve_box_qp` in its order, each with the same
    arithmetic on floats, so a per-target solve returns the bits of the batched one; the
    first face whose minimiser satisfies the KKT conditions ends the search. (Only a
    degenerate QP, a bound met with a zero multiplier to 1e-12, has two such faces.)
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
    _face_plans(n)
    x = _guess_small(P, c, lb, ub, slack, gtol, skip_free) if guess else None
    if x is not None:
        return [min(max(v, lo), hi) for v, lo, hi in zip(x, lb, ub, strict=True)]
    best: list[float] | None = None
    best_f = math.inf
    for face, free, act in _face_plans(n):
        if skip_free and not act:
            continue
        got = _point_small(P, c, lb, ub, face, free, act, slack)
        if got is None or not got[1]:
            continue
        x = got[0]
        g = _gradient_small(P, c, x)
        f = x[0] * (g[0] + c[0])  # 0.5 · dot(x, g + c), summed in order
        for i in range(1, n):
            f = f + x[i] * (g[i] + c[i])
        f = 0.5 * f
        if f < best_f:
            best, best_f = x, f
        if _kkt_small(face, act, g, gtol):
            return [min(max(v, lo), hi) for v, lo, hi in zip(x, lb, ub, strict=True)]
    if best is None:
        return None
    return [min(max(v, lo), hi) for v, lo, hi in zip(best, lb, ub, strict=True)]
