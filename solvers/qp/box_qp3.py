r"""The three-variable box QP of one IK step, written out on floats.

.. math:: \min_x\ \tfrac12 x^T P x + c^T x \quad \text{s.t.} \quad l \le x \le u

with :math:`P` symmetric positive definite, given by its upper triangle. This is
:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp_small` for n = 3 with the guessed
faces written out: the free face's minimiser (Cramer's rule), the face that clamps
the bounds it violates, then one active-set correction. Each face's minimiser, the
feasibility slack, the gradient :math:`g = P x + c` and the KKT test use the same
operations in the same order as the general code, so a face that passes here gives
its bits; when neither guess passes, the general code enumerates the faces (one IK
step in ten). Without lists, helper calls or face tables the guessed path is about
twice as fast, and it is most of the QP solver's time on a three-joint chain.
"""

from __future__ import annotations

import math

from ikcompare.solvers.qp.box_qp import FEASIBLE_TOL, solve_box_qp_small

Vec3 = tuple[float, float, float]
Face = tuple[int, int, int]  # per variable 0 (free), -1 (at lower) or +1 (at upper)
Sym3 = tuple[float, float, float, float, float, float]  # p00, p01, p02, p11, p12, p22


def _slack(c: float, lo: float, hi: float) -> float:
    """The feasibility slack of one variable (``_scales_small``'s)."""
    alo, ahi = abs(lo), abs(hi)
    scale = 1.0 + (ahi if ahi > alo else alo)
    return FEASIBLE_TOL * (scale if math.isfinite(scale) else 1.0 + abs(c))


def _face_point(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, face: Face) -> Vec3 | None:
    """The minimiser over one face other than the free one (None: unusable, singular)."""
    p00, p01, p02, p11, p12, p22 = p
    rows = ((p00, p01, p02), (p01, p11, p12), (p02, p12, p22))
    x = [0.0, 0.0, 0.0]
    free = []
    act = []
    for i in range(3):
        f = face[i]
        if f:
            v = lb[i] if f < 0 else ub[i]
            if not math.isfinite(v):
                return None
            x[i] = v
            act.append(i)
        else:
            free.append(i)
    rhs = []
    for i in free:
        r = -c[i]
        row = rows[i]
        for j in act:
            r = r - row[j] * x[j]
        rhs.append(r)
    try:
        if len(free) == 1:
            i = free[0]
            x[i] = rhs[0] / rows[i][i]
        elif len(free) == 2:
            i, j = free
            a00, a01, a11 = rows[i][i], rows[i][j], rows[j][j]
            det = a00 * a11 - a01 * a01
            x[i] = (a11 * rhs[0] - a01 * rhs[1]) / det
            x[j] = (a00 * rhs[1] - a01 * rhs[0]) / det
    except ZeroDivisionError:
        return None
    return x[0], x[1], x[2]


def solve_box_qp3(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, skip_free: bool = False) -> Vec3 | None:
    """``solve_box_qp_small`` of the 3 × 3 QP (``p``: P's upper triangle), the same bits.

    None when the QP has a non-finite entry or no face gives a feasible minimiser.
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    isfinite = math.isfinite
    if not (isfinite(c0) and isfinite(c1) and isfinite(c2)
            and isfinite(p00) and isfinite(p01) and isfinite(p02)
            and isfinite(p11) and isfinite(p12) and isfinite(p22)):  # fmt: skip
        return None
    sl = (_slack(c0, lb[0], ub[0]), _slack(c1, lb[1], ub[1]), _slack(c2, lb[2], ub[2]))
    top = 0.0
    for v in (abs(c0), abs(c1), abs(c2)):
        if v > top:
            top = v
    gtol = 1e-12 * (1.0 + top)
    # the free face: P x = -c by Cramer's rule (small_linalg.sym_solve's arithmetic)
    k00 = p11 * p22 - p12 * p12
    k01 = p02 * p12 - p01 * p22
    k02 = p01 * p12 - p02 * p11
    k11 = p00 * p22 - p02 * p02
    k12 = p01 * p02 - p00 * p12
    k22 = p00 * p11 - p01 * p01
    det = p00 * k00 + p01 * k01 + p02 * k02
    if det == 0.0:
        return _enumerate(p, c, lb, ub, skip_free)
    b0, b1, b2 = -c0, -c1, -c2
    x: Vec3 = (
        (k00 * b0 + k01 * b1 + k02 * b2) / det,
        (k01 * b0 + k11 * b1 + k12 * b2) / det,
        (k02 * b0 + k12 * b1 + k22 * b2) / det,
    )
    if _feasible(x, lb, ub, sl):
        return _enumerate(p, c, lb, ub, skip_free) if skip_free else _into(x, lb, ub)
    face = _clamp(x, lb, ub, sl)
    tried: list[Face] = [(0, 0, 0)]
    rows = ((p00, p01, p02), (p01, p11, p12), (p02, p12, p22))
    for _ in range(2):
        if face in tried:
            break
        tried.append(face)
        got = _face_point(p, c, lb, ub, face)
        if got is None:
            break
        x = got
        g = [
            ((r[0] * x[0] + r[1] * x[1]) + r[2] * x[2]) + ci for r, ci in zip(rows, c, strict=True)
        ]
        if _feasible(x, lb, ub, sl) and all(
            not f or f * gi <= gtol for f, gi in zip(face, g, strict=True)
        ):
            return _into(x, lb, ub)
        clamp = _clamp(x, lb, ub, sl)
        face = tuple(  # type: ignore[assignment]
            (f if f * g[i] <= gtol else 0) if f else clamp[i] for i, f in enumerate(face)
        )
    return _enumerate(p, c, lb, ub, skip_free)


def _feasible(x: Vec3, lb: Vec3, ub: Vec3, sl: Vec3) -> bool:
    """Whether ``x`` is within the box up to the slack (False for NaN)."""
    return (
        lb[0] - sl[0] <= x[0] <= ub[0] + sl[0]
        and lb[1] - sl[1] <= x[1] <= ub[1] + sl[1]
        and lb[2] - sl[2] <= x[2] <= ub[2] + sl[2]
    )


def _clamp(x: Vec3, lb: Vec3, ub: Vec3, sl: Vec3) -> Face:
    """The face that clamps each bound ``x`` violates beyond the slack (0 where none)."""
    return (
        -1 if x[0] < lb[0] - sl[0] else 1 if x[0] > ub[0] + sl[0] else 0,
        -1 if x[1] < lb[1] - sl[1] else 1 if x[1] > ub[1] + sl[1] else 0,
        -1 if x[2] < lb[2] - sl[2] else 1 if x[2] > ub[2] + sl[2] else 0,
    )


def _into(x: Vec3, lb: Vec3, ub: Vec3) -> Vec3:
    """``x`` clipped into the box (``min(max(v, lo), hi)``)."""
    return (
        min(max(x[0], lb[0]), ub[0]),
        min(max(x[1], lb[1]), ub[1]),
        min(max(x[2], lb[2]), ub[2]),
    )


def _enumerate(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, skip_free: bool) -> Vec3 | None:
    """The general code's face enumeration (neither guessed face passed)."""
    p00, p01, p02, p11, p12, p22 = p
    P = [[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]]
    x = solve_box_qp_small(P, list(c), list(lb), list(ub), skip_free, guess=False)
    return None if x is None else (x[0], x[1], x[2])
