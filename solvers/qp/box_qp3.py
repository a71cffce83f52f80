r"""The three-variable box QP of one IK step, written out on floats.

.. math:: \min_x\ \tfrac12 x^T P x + c^T x \quad \text{s.t.} \quad l \le x \le u

with :math:`P` symmetric positive definite, given by its upper triangle. This is
:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp_small` for n = 3 with the guessed
faces written out: the free face's minimiser (Cramer's rule), the face that clamps
the bounds it violates, then one active-set correction. Each face's minimiser, the
feasibility slack, the gradient :math:`g = P x + c` and the KKT test use the same
operations in the same order as the general code, so a face that passes here gives
its bits; when neither guess passes, the faces are enumerated in the general code's
order and arithmetic (:func:`_enumerate`; 16 of the 10,077 QPs of 1,000 RRR pose solves,
and 1,058 of the 245,469 of batched ``qp`` on 20,000). The guessed path is written out
on locals, with one call for the guesses after the free face and no list or tuple but the
guesses' bounds and the result. This is most of the QP solver's time on a three-joint chain:
3.02 → 2.46 µs per QP (those 10,077 QPs, old and new code alternating), from a guess
loop with the face and the slack as helpers and a list of the faces tried (13.1–16.6 µs
with a helper call per test, 7.8–9.2 µs with those helpers, in an earlier and slower
phase of the machine).
"""

from __future__ import annotations

import math

from ikcompare.solvers.qp.box_qp import FEASIBLE_TOL, faces, feasibility_slack

Vec3 = tuple[float, float, float]
Sym3 = tuple[float, float, float, float, float, float]  # p00, p01, p02, p11, p12, p22
#: The widened bounds and the sign tolerance: lo0, lo1, lo2, hi0, hi1, hi2, gtol.
Widened = tuple[float, float, float, float, float, float, float]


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
    l0, l1, l2 = lb
    u0, u1, u2 = ub
    # the bounds widened by each variable's feasibility slack (``box_qp.feasibility_slack``:
    # FEASIBLE_TOL · (1 + max(|l|, |u|)), 1 + |c| where a bound is infinite) and the sign
    # tolerance 1e-12 · (1 + max |c|), the largest |c_i| compared in order
    a, b, a0 = abs(l0), abs(u0), abs(c0)
    w = 1.0 + (b if b > a else a)
    s = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a0)
    lo0, hi0 = l0 - s, u0 + s
    a, b, a1 = abs(l1), abs(u1), abs(c1)
    w = 1.0 + (b if b > a else a)
    s = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a1)
    lo1, hi1 = l1 - s, u1 + s
    a, b, a2 = abs(l2), abs(u2), abs(c2)
    w = 1.0 + (b if b > a else a)
    s = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a2)
    lo2, hi2 = l2 - s, u2 + s
    top = a0 if a0 > 0.0 else 0.0
    top = a1 if a1 > top else top
    top = a2 if a2 > top else top
    gtol = 1e-12 * (1.0 + top)
    # the free face: P x = -c by Cramer's rule (small_linalg.sym_solve's arithmetic)
    k00 = p11 * p22 - p12 * p12
    k01 = p02 * p12 - p01 * p22
    k02 = p01 * p12 - p02 * p11
    det = p00 * k00 + p01 * k01 + p02 * k02
    if det == 0.0:
        return _enumerate(p, c, lb, ub, skip_free)
    k11 = p00 * p22 - p02 * p02
    k12 = p01 * p02 - p00 * p12
    k22 = p00 * p11 - p01 * p01
    b0, b1, b2 = -c0, -c1, -c2
    x0 = (k00 * b0 + k01 * b1 + k02 * b2) / det
    x1 = (k01 * b0 + k11 * b1 + k12 * b2) / det
    x2 = (k02 * b0 + k12 * b1 + k22 * b2) / det
    if lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1 and lo2 <= x2 <= hi2:
        if skip_free:
            return _enumerate(p, c, lb, ub, skip_free)
        m0, m1, m2 = (l0 if l0 > x0 else x0), (l1 if l1 > x1 else x1), (l2 if l2 > x2 else x2)
        return (u0 if u0 < m0 else m0), (u1 if u1 < m1 else m1), (u2 if u2 < m2 else m2)
    # the face that clamps the bounds the free minimiser violates beyond the slack (not the
    # free face: some bound is violated), then one active-set correction
    f0 = -1 if x0 < lo0 else 1 if x0 > hi0 else 0
    f1 = -1 if x1 < lo1 else 1 if x1 > hi1 else 0
    f2 = -1 if x2 < lo2 else 1 if x2 > hi2 else 0
    got = _guessed(p, c, lb, ub, (lo0, lo1, lo2, hi0, hi1, hi2, gtol), f0, f1, f2)
    return _enumerate(p, c, lb, ub, skip_free) if got is None else got


def _guessed(
    p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, widened: Widened, f0: int, f1: int, f2: int
) -> Vec3 | None:
    """The first guessed face ``(f0, f1, f2)`` and its one correction (None: neither passed).

    ``widened``: the bounds widened by the slack and the sign tolerance (``lo``, ``hi``,
    ``gtol``). A face tried before (the free one, the first) ends the guesses.
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    l0, l1, l2 = lb
    u0, u1, u2 = ub
    lo0, lo1, lo2, hi0, hi1, hi2, gtol = widened
    isfinite = math.isfinite
    x0 = x1 = x2 = 0.0
    for second in (False, True):
        # the face's minimiser: the active variables at their bound; the free rows solve
        # P_FF x_F = -(c_F + P_FA x_A), the right-hand side summed over the active
        # variables in order (``box_qp._face_rhs``), by division or Cramer's rule
        if f0:
            x0 = l0 if f0 < 0 else u0
            if not isfinite(x0):
                break
        if f1:
            x1 = l1 if f1 < 0 else u1
            if not isfinite(x1):
                break
        if f2:
            x2 = l2 if f2 < 0 else u2
            if not isfinite(x2):
                break
        try:
            if not f0 and not f1:  # x0, x1 free, x2 active
                a, b = -c0 - p02 * x2, -c1 - p12 * x2
                det = p00 * p11 - p01 * p01
                x0 = (p11 * a - p01 * b) / det
                x1 = (p00 * b - p01 * a) / det
            elif not f0 and not f2:  # x0, x2 free, x1 active
                a, b = -c0 - p01 * x1, -c2 - p12 * x1
                det = p00 * p22 - p02 * p02
                x0 = (p22 * a - p02 * b) / det
                x2 = (p00 * b - p02 * a) / det
            elif not f1 and not f2:  # x1, x2 free, x0 active
                a, b = -c1 - p01 * x0, -c2 - p02 * x0
                det = p11 * p22 - p12 * p12
                x1 = (p22 * a - p12 * b) / det
                x2 = (p11 * b - p12 * a) / det
            elif not f0:  # x0 free
                x0 = ((-c0 - p01 * x1) - p02 * x2) / p00
            elif not f1:  # x1 free
                x1 = ((-c1 - p01 * x0) - p12 * x2) / p11
            elif not f2:  # x2 free
                x2 = ((-c2 - p02 * x0) - p12 * x1) / p22
        except ZeroDivisionError:
            break
        g0 = ((p00 * x0 + p01 * x1) + p02 * x2) + c0  # g = P x + c, each row in order
        g1 = ((p01 * x0 + p11 * x1) + p12 * x2) + c1
        g2 = ((p02 * x0 + p12 * x1) + p22 * x2) + c2
        if (
            lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1 and lo2 <= x2 <= hi2
            and (not f0 or f0 * g0 <= gtol)
            and (not f1 or f1 * g1 <= gtol)
            and (not f2 or f2 * g2 <= gtol)
        ):  # fmt: skip
            m0, m1, m2 = (l0 if l0 > x0 else x0), (l1 if l1 > x1 else x1), (l2 if l2 > x2 else x2)
            return (u0 if u0 < m0 else m0), (u1 if u1 < m1 else m1), (u2 if u2 < m2 else m2)
        if second:
            break
        # the correction: drop a bound whose multiplier has the wrong sign, clamp a free
        # variable that left the box; a face tried before (the free one, this one) ends it
        n0 = (f0 if f0 * g0 <= gtol else 0) if f0 else -1 if x0 < lo0 else 1 if x0 > hi0 else 0
        n1 = (f1 if f1 * g1 <= gtol else 0) if f1 else -1 if x1 < lo1 else 1 if x1 > hi1 else 0
        n2 = (f2 if f2 * g2 <= gtol else 0) if f2 else -1 if x2 < lo2 else 1 if x2 > hi2 else 0
        if not (n0 or n1 or n2) or (n0 == f0 and n1 == f1 and n2 == f2):
            break
        f0, f1, f2 = n0, n1, n2
    return None


def _enumerate(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, skip_free: bool) -> Vec3 | None:
    """The general code's face enumeration (neither guessed face passed), written out.

    :func:`~ikcompare.solvers.qp.box_qp.solve_box_qp_small` without its guesses, for
    three variables: the faces in :func:`~ikcompare.solvers.qp.box_qp.faces`' order (by
    their number of active bounds), each face's minimiser by :func:`_face_point` (the
    general code's arithmetic), the first that satisfies the KKT conditions, else the
    feasible one of least objective ½ xᵀ(g + c); None when no face has a feasible
    minimiser. Its bits (a test pins them): 7.0 against 26.7 µs per enumeration (2,000
    IK-like QPs without the free face).
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    l0, l1, l2 = lb
    u0, u1, u2 = ub
    s0, s1, s2 = (feasibility_slack(ci, lo, hi) for ci, lo, hi in zip(c, lb, ub, strict=True))
    top = 0.0
    for ci in c:
        top = aci if (aci := abs(ci)) > top else top
    gtol = 1e-12 * (1.0 + top)
    best: Vec3 | None = None
    best_f = math.inf
    for f0, f1, f2 in _FACES3:
        if skip_free and not (f0 or f1 or f2):
            continue
        x = _face_point(p, c, lb, ub, f0, f1, f2)
        if x is None:
            continue
        x0, x1, x2 = x
        if not (l0 - s0 <= x0 <= u0 + s0 and l1 - s1 <= x1 <= u1 + s1
                and l2 - s2 <= x2 <= u2 + s2):  # fmt: skip
            continue
        g0 = ((p00 * x0 + p01 * x1) + p02 * x2) + c0  # g = P x + c, each row in order
        g1 = ((p01 * x0 + p11 * x1) + p12 * x2) + c1
        g2 = ((p02 * x0 + p12 * x1) + p22 * x2) + c2
        obj = 0.5 * ((x0 * (g0 + c0) + x1 * (g1 + c1)) + x2 * (g2 + c2))
        if obj < best_f:
            best, best_f = x, obj
        if (
            (not f0 or f0 * g0 <= gtol)
            and (not f1 or f1 * g1 <= gtol)
            and (not f2 or f2 * g2 <= gtol)
        ):
            best = x
            break
    if best is None:
        return None
    x0, x1, x2 = best
    m0, m1, m2 = (l0 if l0 > x0 else x0), (l1 if l1 > x1 else x1), (l2 if l2 > x2 else x2)
    return (u0 if u0 < m0 else m0), (u1 if u1 < m1 else m1), (u2 if u2 < m2 else m2)


#: :func:`~ikcompare.solvers.qp.box_qp.faces` of three variables, in its order.
_FACES3 = tuple(faces(3))


def _face_point(p: Sym3, c: Vec3, lb: Vec3, ub: Vec3, f0: int, f1: int, f2: int) -> Vec3 | None:
    """The minimiser on the face ``(f0, f1, f2)``: ``box_qp._point_small``'s arithmetic.

    The active variables at their bound, the free rows solving
    :math:`P_{FF} x_F = -(c_F + P_{FA} x_A)` (right-hand side summed over the active
    variables in order) by Cramer's rule or division. None: an active bound is not
    finite, or the free system is singular (a division by zero). :func:`_guessed` has the
    same formulas written in: a call per guess cost it 7 % per QP (1.55–1.58 against
    1.65–1.72 µs on 10,077 QPs of RRR pose solves, alternating).
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    x0 = x1 = x2 = 0.0
    if f0 and not math.isfinite(x0 := lb[0] if f0 < 0 else ub[0]):
        return None
    if f1 and not math.isfinite(x1 := lb[1] if f1 < 0 else ub[1]):
        return None
    if f2 and not math.isfinite(x2 := lb[2] if f2 < 0 else ub[2]):
        return None
    try:
        if not (f0 or f1 or f2):  # the free face: P x = -c (sym_solve's Cramer's rule)
            k00 = p11 * p22 - p12 * p12
            k01 = p02 * p12 - p01 * p22
            k02 = p01 * p12 - p02 * p11
            det = p00 * k00 + p01 * k01 + p02 * k02
            k11, k12, k22 = p00 * p22 - p02 * p02, p01 * p02 - p00 * p12, p00 * p11 - p01 * p01
            b0, b1, b2 = -c0, -c1, -c2
            x0 = (k00 * b0 + k01 * b1 + k02 * b2) / det
            x1 = (k01 * b0 + k11 * b1 + k12 * b2) / det
            x2 = (k02 * b0 + k12 * b1 + k22 * b2) / det
        elif not f0 and not f1:  # x0, x1 free, x2 active
            a, b = -c0 - p02 * x2, -c1 - p12 * x2
            det = p00 * p11 - p01 * p01
            x0, x1 = (p11 * a - p01 * b) / det, (p00 * b - p01 * a) / det
        elif not f0 and not f2:  # x0, x2 free, x1 active
            a, b = -c0 - p01 * x1, -c2 - p12 * x1
            det = p00 * p22 - p02 * p02
            x0, x2 = (p22 * a - p02 * b) / det, (p00 * b - p02 * a) / det
        elif not f1 and not f2:  # x1, x2 free, x0 active
            a, b = -c1 - p01 * x0, -c2 - p02 * x0
            det = p11 * p22 - p12 * p12
            x1, x2 = (p22 * a - p12 * b) / det, (p11 * b - p12 * a) / det
        elif not f0:  # x0 free
            x0 = ((-c0 - p01 * x1) - p02 * x2) / p00
        elif not f1:  # x1 free
            x1 = ((-c1 - p01 * x0) - p12 * x2) / p11
        elif not f2:  # x2 free
            x2 = ((-c2 - p02 * x0) - p12 * x1) / p22
    except ZeroDivisionError:
        return None
    return x0, x1, x2
