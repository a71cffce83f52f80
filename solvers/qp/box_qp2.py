r"""The two-variable box QP of one IK step, written out on floats.

.. math:: \min_x\ \tfrac12 x^T P x + c^T x \quad \text{s.t.} \quad l \le x \le u

with :math:`P` symmetric positive definite, given by its upper triangle. This is
:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp_small` for n = 2 with the guessed
faces written out, as :mod:`~ikcompare.solvers.qp.box_qp3` does for three: the free
face's minimiser (Cramer's rule), the face that clamps the bounds it violates, then one
active-set correction; each face's minimiser, the feasibility slack, the gradient
:math:`g = P x + c` and the KKT test use the general code's operations in its order, so
a face that passes here gives its bits. When neither guess passes, the general code
enumerates the faces. The slack is written out and the two guesses unrolled, as in
``box_qp3``: 1.75 → 1.28 µs per QP on the 25,480 QPs of 2,000 `rr_limited` solves (old
and new alternating, the same bits on those and on 40,000 random QPs).
"""

from __future__ import annotations

import math

from ikcompare.solvers.qp.box_qp import FEASIBLE_TOL, solve_box_qp_small

Vec2 = tuple[float, float]


def solve_box_qp2(
    p00: float, p01: float, p11: float, c: Vec2, lb: Vec2, ub: Vec2, skip_free: bool = False
) -> Vec2 | None:
    """``solve_box_qp_small`` of the 2 × 2 QP (P = [[p00, p01], [p01, p11]]), the same bits.

    None when the QP has a non-finite entry or no face gives a feasible minimiser.
    """
    c0, c1 = c
    isfinite = math.isfinite
    if not (isfinite(c0) and isfinite(c1) and isfinite(p00) and isfinite(p01)
            and isfinite(p11)):  # fmt: skip
        return None
    l0, l1 = lb
    u0, u1 = ub
    # the slack (feasibility_slack, written out) and the sign tolerance, as box_qp3's
    a, b, a0 = abs(l0), abs(u0), abs(c0)
    w = 1.0 + (b if b > a else a)
    s = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a0)
    lo0, hi0 = l0 - s, u0 + s
    a, b, a1 = abs(l1), abs(u1), abs(c1)
    w = 1.0 + (b if b > a else a)
    s = FEASIBLE_TOL * (w if isfinite(w) else 1.0 + a1)
    lo1, hi1 = l1 - s, u1 + s
    top = a0 if a0 > 0.0 else 0.0  # the largest |c_i|, compared in order
    top = a1 if a1 > top else top
    gtol = 1e-12 * (1.0 + top)
    det = p00 * p11 - p01 * p01  # the free face: P x = -c (small_linalg.sym_solve)
    if det == 0.0:
        return _enumerate(p00, p01, p11, c, lb, ub, skip_free)
    b0, b1 = -c0, -c1
    x0 = (p11 * b0 - p01 * b1) / det
    x1 = (p00 * b1 - p01 * b0) / det
    if lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1:
        if skip_free:
            return _enumerate(p00, p01, p11, c, lb, ub, skip_free)
        return _into(x0, x1, lb, ub)
    # the face clamping what the free minimiser violates (not the free face), then one
    # active-set correction; a face tried before ends the guesses
    f0 = -1 if x0 < lo0 else 1 if x0 > hi0 else 0
    f1 = -1 if x1 < lo1 else 1 if x1 > hi1 else 0
    for second in (False, True):
        # the face's minimiser: active variables at their bound, a free one by division
        if f0:
            x0 = l0 if f0 < 0 else u0
            if not isfinite(x0):
                break
        if f1:
            x1 = l1 if f1 < 0 else u1
            if not isfinite(x1):
                break
        if (not f0 and p00 == 0.0) or (not f1 and p11 == 0.0):
            break  # the general code's ZeroDivisionError
        if not f0:
            x0 = (-c0 - p01 * x1) / p00
        elif not f1:
            x1 = (-c1 - p01 * x0) / p11
        g0 = p00 * x0 + p01 * x1 + c0  # g = P x + c, each row in order
        g1 = p01 * x0 + p11 * x1 + c1
        if (
            lo0 <= x0 <= hi0 and lo1 <= x1 <= hi1
            and (not f0 or f0 * g0 <= gtol) and (not f1 or f1 * g1 <= gtol)
        ):  # fmt: skip
            return _into(x0, x1, lb, ub)
        if second:
            break
        # drop a bound whose multiplier has the wrong sign, clamp a free variable that left
        n0 = (f0 if f0 * g0 <= gtol else 0) if f0 else -1 if x0 < lo0 else 1 if x0 > hi0 else 0
        n1 = (f1 if f1 * g1 <= gtol else 0) if f1 else -1 if x1 < lo1 else 1 if x1 > hi1 else 0
        if not (n0 or n1) or (n0 == f0 and n1 == f1):
            break
        f0, f1 = n0, n1
    return _enumerate(p00, p01, p11, c, lb, ub, skip_free)


def _into(x0: float, x1: float, lb: Vec2, ub: Vec2) -> Vec2:
    """``(min(max(x_i, l_i), u_i))``, written out (``max(a, b)`` is ``b if b > a else a``)."""
    m0 = lb[0] if lb[0] > x0 else x0
    m1 = lb[1] if lb[1] > x1 else x1
    return (ub[0] if ub[0] < m0 else m0), (ub[1] if ub[1] < m1 else m1)


def _enumerate(
    p00: float, p01: float, p11: float, c: Vec2, lb: Vec2, ub: Vec2, skip_free: bool
) -> Vec2 | None:
    """The general code's face enumeration (neither guessed face passed)."""
    x = solve_box_qp_small([[p00, p01], [p01, p11]], list(c), list(lb), list(ub), skip_free,
                           guess=False)  # fmt: skip
    return None if x is None else (x[0], x[1])
