r"""The three-variable box QP of one IK step, written out on floats.

.. math:: \min_x\ \tfrac12 x^T P x + c^T x \quad \text{s.t.} \quad l \le x \le u

with :math:`P` symmetric positive definite, given by its upper triangle. This is
:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp_small` for n = 3 with the guessed
faces written out: the free face's minimiser (Cramer's rule), the face that clamps
the bounds it violates, then one active-set correction. Each face's minimiser, the
feasibility slack, the gradient :math:`g = P x + c` and the KKT test use the same
operations in the same order as the general code, so a face that passes here gives
its bits; when neither guess passes, the general code enumerates the faces (one IK
step in ten). Everything is written out on locals, without helper calls, lists or
tuples on the guessed path but the face being tried: this is most of the QP solver's
time on a three-joint chain (7.8–9.2 µs per QP against 13.1–16.6 µs with a helper call
per test, on the QPs of 500 RRR solves).
"""

from __future__ import annotations

import math

from ikcompare.solvers.qp.box_qp import FEASIBLE_TOL, solve_box_qp_small

Vec3 = tuple[float, float, float]
Face = tuple[int, int, int]  # per variable 0 (free), -1 (at lower) or +1 (at upper)
Sym3 = tuple[float, float, float, float, float, float]  # p00, p01, p02, p11, p12, p22
Rows = tuple[Vec3, Vec3, Vec3]


def _face_point(rows: Rows, c: Vec3, lb: Vec3, ub: Vec3, face: Face) -> Vec3 | None:
    """The minimiser over one face other than the free one (None: unusable, singular).

    The free rows solve :math:`P_{FF} x_F = -(c_F + P_{FA} x_A)`, the right-hand side
    summed over the active variables in order (``box_qp._face_rhs``), by division (one
    free variable) or Cramer's rule (two); each of the six kinds of face written out.
    """
    f0, f1, f2 = face
    isfinite = math.isfinite
    x0 = x1 = x2 = 0.0
    if f0:
        x0 = lb[0] if f0 < 0 else ub[0]
        if not isfinite(x0):
            return None
    if f1:
        x1 = lb[1] if f1 < 0 else ub[1]
        if not isfinite(x1):
            return None
    if f2:
        x2 = lb[2] if f2 < 0 else ub[2]
        if not isfinite(x2):
            return None
    r0_, r1_, r2_ = rows
    c0, c1, c2 = c
    try:
        if not f0 and not f1:
            if not f2:
                return None  # the free face is not one of these
            # x0, x1 free, x2 active
            a = -c0 - r0_[2] * x2
            b = -c1 - r1_[2] * x2
            a00, a01, a11 = r0_[0], r0_[1], r1_[1]
            det = a00 * a11 - a01 * a01
            x0 = (a11 * a - a01 * b) / det
            x1 = (a00 * b - a01 * a) / det
        elif not f0 and not f2:  # x0, x2 free, x1 active
            a = -c0 - r0_[1] * x1
            b = -c2 - r2_[1] * x1
            a00, a01, a11 = r0_[0], r0_[2], r2_[2]
            det = a00 * a11 - a01 * a01
            x0 = (a11 * a - a01 * b) / det
            x2 = (a00 * b - a01 * a) / det
        elif not f1 and not f2:  # x1, x2 free, x0 active
            a = -c1 - r1_[0] * x0
            b = -c2 - r2_[0] * x0
            a00, a01, a11 = r1_[1], r1_[2], r2_[2]
            det = a00 * a11 - a01 * a01
            x1 = (a11 * a - a01 * b) / det
            x2 = (a00 * b - a01 * a) / det
        elif not f0:  # x0 free
            x0 = ((-c0 - r0_[1] * x1) - r0_[2] * x2) / r0_[0]
        elif not f1:  # x1 free
            x1 = ((-c1 - r1_[0] * x0) - r1_[2] * x2) / r1_[1]
        elif not f2:  # x2 free
            x2 = ((-c2 - r2_[0] * x0) - r2_[1] * x1) / r2_[2]
    except ZeroDivisionError:
        return None
    return x0, x1, x2


def _widened(
    c0: float, c1: float, c2: float, lb: Vec3, ub: Vec3
) -> tuple[float, float, float, float, float, float, float]:
    """The bounds widened by each variable's feasibility slack, and the sign tolerance.

    ``_scales_small``'s arithmetic (``box_qp.feasibility_slack`` for each variable, 1e-12 ·
    (1 + max |c|) for the sign), written out: three calls per QP were measurable here.
    """
    isfinite = math.isfinite
    l0, l1, l2 = lb
    u0, u1, u2 = ub
    a, b, a0 = abs(l0), abs(u0), abs(c0)
    w = 1.0 + (b if b > a else a)
    s0 = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a0)
    a, b, a1 = abs(l1), abs(u1), abs(c1)
    w = 1.0 + (b if b > a else a)
    s1 = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a1)
    a, b, a2 = abs(l2), abs(u2), abs(c2)
    w = 1.0 + (b if b > a else a)
    s2 = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a2)
    top = 0.0  # the largest |c_i|, compared in order
    top = a0 if a0 > top else top
    top = a1 if a1 > top else top
    top = a2 if a2 > top else top
    return l0 - s0, l1 - s1, l2 - s2, u0 + s0, u1 + s1, u2 + s2, 1e-12 * (1.0 + top)


def solve_box_qp3(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, skip_free: bool = False) -> Vec3 | None:
    """``solve_box_qp_small`` of the 3 × 3 QP (``p``: P's upper triangle), the same bits.

    None when the QP has a non-finite entry or no face gives a feasible minimiser.
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    isfinite = math.isfinite
    # a finite sum has finite terms; a sum that is not finite (a term, or an overflow)
    # is settled term by term
    if not isfinite(c0 + c1 + c2 + p00 + p01 + p02 + p11 + p12 + p22) and not (
        isfinite(c0) and isfinite(c1) and isfinite(c2)
        and isfinite(p00) and isfinite(p01) and isfinite(p02)
        and isfinite(p11) and isfinite(p12) and isfinite(p22)
    ):  # fmt: skip
        return None
    lo0, lo1, lo2, hi0, hi1, hi2, gtol = _widened(c0, c1, c2, lb, ub)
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
    x0 = (k00 * b0 + k01 * b1 + k02 * b2) / det
    x1 = (k01 * b0 + k11 * b1 + k12 * b2) / det
    x2 = (k02 * b0 + k12 * b1 + k22 * b2) / det
    if lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1 and lo2 <= x2 <= hi2:
        if skip_free:
            return _enumerate(p, c, lb, ub, skip_free)
        return _into(x0, x1, x2, lb, ub)
    # the face that clamps the bounds the free minimiser violates beyond the slack
    face: Face = (
        -1 if x0 < lo0 else 1 if x0 > hi0 else 0,
        -1 if x1 < lo1 else 1 if x1 > hi1 else 0,
        -1 if x2 < lo2 else 1 if x2 > hi2 else 0,
    )
    tried: list[Face] = [(0, 0, 0)]
    rows: Rows = ((p00, p01, p02), (p01, p11, p12), (p02, p12, p22))
    for _ in range(2):
        if face in tried:
            break
        tried.append(face)
        got = _face_point(rows, c, lb, ub, face)
        if got is None:
            break
        x0, x1, x2 = got
        g0 = ((p00 * x0 + p01 * x1) + p02 * x2) + c0  # g = P x + c, each row in order
        g1 = ((p01 * x0 + p11 * x1) + p12 * x2) + c1
        g2 = ((p02 * x0 + p12 * x1) + p22 * x2) + c2
        f0, f1, f2 = face
        if (
            lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1 and lo2 <= x2 <= hi2
            and (not f0 or f0 * g0 <= gtol)
            and (not f1 or f1 * g1 <= gtol)
            and (not f2 or f2 * g2 <= gtol)
        ):  # fmt: skip
            return _into(x0, x1, x2, lb, ub)
        # one active-set correction: drop a bound whose multiplier has the wrong sign,
        # clamp a free variable that left the box
        face = (
            (f0 if f0 * g0 <= gtol else 0) if f0 else -1 if x0 < lo0 else 1 if x0 > hi0 else 0,
            (f1 if f1 * g1 <= gtol else 0) if f1 else -1 if x1 < lo1 else 1 if x1 > hi1 else 0,
            (f2 if f2 * g2 <= gtol else 0) if f2 else -1 if x2 < lo2 else 1 if x2 > hi2 else 0,
        )
    return _enumerate(p, c, lb, ub, skip_free)


def _into(x0: float, x1: float, x2: float, lb: Vec3, ub: Vec3) -> Vec3:
    """``(min(max(x_i, l_i), u_i))``, written out (``max(a, b)`` is ``b if b > a else a``)."""
    l0, l1, l2 = lb
    u0, u1, u2 = ub
    m0 = l0 if l0 > x0 else x0
    m1 = l1 if l1 > x1 else x1
    m2 = l2 if l2 > x2 else x2
    return (u0 if u0 < m0 else m0), (u1 if u1 < m1 else m1), (u2 if u2 < m2 else m2)


def _enumerate(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, skip_free: bool) -> Vec3 | None:
    """The general code's face enumeration (neither guessed face passed)."""
    p00, p01, p02, p11, p12, p22 = p
    P = [[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]]
    x = solve_box_qp_small(P, list(c), list(lb), list(ub), skip_free, guess=False)
    return None if x is None else (x[0], x[1], x[2])
