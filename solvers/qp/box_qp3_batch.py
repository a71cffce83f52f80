r"""Many three-variable box QPs at once: :func:`solve_box_qp3`'s guessed faces, vectorised.

.. math:: \min_x\ \tfrac12 x^T P_k x + c_k^T x \quad \text{s.t.} \quad l_k \le x \le u_k,
   \qquad k = 1 \dots M

For each column, the path :func:`~ikcompare.solvers.qp.box_qp3.solve_box_qp3` takes on
its QP: the free face's minimiser by Cramer's rule; if it is not feasible, the face that
clamps the bounds it violates, then one active-set correction. Each face's minimiser,
the gradient :math:`g = P x + c` and the KKT test are the same operations in the same
order on whole columns, so a column that ends on a guessed face has the per-column bits.
Every face pattern is computed on every column and the column's own is selected (six
patterns, a few dozen numpy calls), which costs less than grouping the columns by face.
A column that leaves that path (a non-finite input, a singular system, a free face that
the caller has ruled out, neither guess passing) is solved by ``solve_box_qp3`` itself:
the same answer, bit for bit, on every column.
"""

from __future__ import annotations

import numpy as np

from ikcompare.models.arrays import FloatArray
from ikcompare.solvers.qp.box_qp import FEASIBLE_TOL
from ikcompare.solvers.qp.box_qp3 import solve_box_qp3


def solve_box_qp3_batch(
    P: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, skip_free: bool = False
) -> FloatArray:
    """Minimisers (3, M) of M box QPs: P (3, 3, M) symmetric; c, lb, ub (3, M).

    Column k is ``solve_box_qp3`` of its QP (P's upper triangle), NaN where that is None.
    """
    p = (P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2])
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    with np.errstate(all="ignore"):  # the columns that overflow or divide by 0 go per column
        total = c0 + c1 + c2 + p00 + p01 + p02 + p11 + p12 + p22
        slow = ~np.isfinite(total)  # a non-finite entry, or an overflow: per column
        lo, hi, gtol = _widened(c, lb, ub)
        # the free face: P x = -c by Cramer's rule (small_linalg.sym_solve's arithmetic)
        k00 = p11 * p22 - p12 * p12
        k01 = p02 * p12 - p01 * p22
        k02 = p01 * p12 - p02 * p11
        det = p00 * k00 + p01 * k01 + p02 * k02
        slow |= ~np.isfinite(det) | (det == 0.0)
        k11 = p00 * p22 - p02 * p02
        k12 = p01 * p02 - p00 * p12
        k22 = p00 * p11 - p01 * p01
        b0, b1, b2 = -c0, -c1, -c2
        x = np.stack(
            (
                (k00 * b0 + k01 * b1 + k02 * b2) / det,
                (k01 * b0 + k11 * b1 + k12 * b2) / det,
                (k02 * b0 + k12 * b1 + k22 * b2) / det,
            )
        )
        free = np.all((lo <= x) & (x <= hi), axis=0)
        slow |= ~np.all(np.isfinite(x), axis=0)  # an overflow: per column
        if skip_free:
            slow |= free  # the free face is ruled out: solve_box_qp3 enumerates
        out = np.full_like(x, np.nan)
        done = free & ~slow
        out[:, done] = _clamped(x[:, done], lb[:, done], ub[:, done])
        # the face that clamps the bounds the free minimiser violates, then one correction
        f = np.where(x < lo, -1.0, np.where(x > hi, 1.0, 0.0))
        left = ~free & ~slow
        for second in (False, True):
            xf, g, ok = _face(p, c, lb, ub, f)
            left &= ok  # a non-finite bound or a singular face: per column
            passed = left & _kkt(xf, g, f, lo, hi, gtol)
            out[:, passed] = _clamped(xf[:, passed], lb[:, passed], ub[:, passed])
            left &= ~passed
            if second or not left.any():
                break
            n = np.where(
                f != 0.0,
                np.where(f * g <= gtol, f, 0.0),
                np.where(xf < lo, -1.0, np.where(xf > hi, 1.0, 0.0)),
            )
            left &= np.any(n != 0.0, axis=0) & np.any(n != f, axis=0)  # else it enumerates
            f = n
        slow |= left  # neither guess passed
    for k in np.flatnonzero(slow).tolist():  # Python floats: a division by 0 raises there
        (q00, q01, q02), (_, q11, q12), (_, _, q22) = P[:, :, k].tolist()
        ck, lk, uk = c[:, k].tolist(), lb[:, k].tolist(), ub[:, k].tolist()
        got = solve_box_qp3((q00, q01, q02, q11, q12, q22), (ck[0], ck[1], ck[2]),
                            (lk[0], lk[1], lk[2]), (uk[0], uk[1], uk[2]), skip_free)  # fmt: skip
        out[:, k] = np.nan if got is None else got
    return out


def _widened(
    c: FloatArray, lb: FloatArray, ub: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The bounds widened by each variable's feasibility slack, and the sign tolerance.

    ``solve_box_qp3``'s: FEASIBLE_TOL · (1 + max(|l|, |u|)) (1 + |c| where a bound is
    infinite); 1e-12 · (1 + max |c|), the largest compared in order. Not
    ``box_qp._scales``: its ``np.maximum`` takes a NaN bound where these comparisons do not.
    """
    a, b, ac = np.abs(lb), np.abs(ub), np.abs(c)
    w = 1.0 + np.where(b > a, b, a)
    s = FEASIBLE_TOL * np.where(np.isfinite(w), w, 1.0 + ac)
    top = np.where(ac[0] > 0.0, ac[0], 0.0)
    top = np.where(ac[1] > top, ac[1], top)
    top = np.where(ac[2] > top, ac[2], top)
    return lb - s, ub + s, 1e-12 * (1.0 + top)


def _clamped(x: FloatArray, lb: FloatArray, ub: FloatArray) -> FloatArray:
    """``x`` clamped into its box: ``min(u, max(l, x))`` written as ``solve_box_qp3`` does."""
    m = np.where(lb > x, lb, x)
    out: FloatArray = np.where(ub < m, ub, m)
    return out


def _face(
    p: tuple[FloatArray, ...], c: FloatArray, lb: FloatArray, ub: FloatArray, f: FloatArray
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Each column's minimiser on its face ``f`` (-1, 0, 1 per variable), and g = P x + c.

    And where that is ``solve_box_qp3``'s (an active bound finite, the free system
    regular). The free rows solve :math:`P_{FF} x_F = -(c_F + P_{FA} x_A)` as ``_guessed`` does: by
    Cramer's rule for two free variables, by division for one.
    """
    p00, p01, p02, p11, p12, p22 = p
    c0, c1, c2 = c
    act = f != 0.0
    bound = np.where(f < 0.0, lb, ub)
    ok = np.all(~act | np.isfinite(bound), axis=0)
    a0, a1, a2 = act
    y0, y1, y2 = bound
    # two free variables, the third active: its Cramer's rule
    d01, d02, d12 = p00 * p11 - p01 * p01, p00 * p22 - p02 * p02, p11 * p22 - p12 * p12
    r0, r1 = -c0 - p02 * y2, -c1 - p12 * y2  # x0, x1 free
    s0, s2 = -c0 - p01 * y1, -c2 - p12 * y1  # x0, x2 free
    t1, t2 = -c1 - p01 * y0, -c2 - p02 * y0  # x1, x2 free
    two01, two02, two12 = ~a0 & ~a1 & a2, ~a0 & a1 & ~a2, a0 & ~a1 & ~a2
    one0, one1, one2 = ~a0 & a1 & a2, a0 & ~a1 & a2, a0 & a1 & ~a2
    x0 = np.where(two01, (p11 * r0 - p01 * r1) / d01, np.where(
        two02, (p22 * s0 - p02 * s2) / d02, np.where(
            one0, ((-c0 - p01 * y1) - p02 * y2) / p00, y0)))  # fmt: skip
    x1 = np.where(two01, (p00 * r1 - p01 * r0) / d01, np.where(
        two12, (p22 * t1 - p12 * t2) / d12, np.where(
            one1, ((-c1 - p01 * y0) - p12 * y2) / p11, y1)))  # fmt: skip
    x2 = np.where(two02, (p00 * s2 - p02 * s0) / d02, np.where(
        two12, (p11 * t2 - p12 * t1) / d12, np.where(
            one2, ((-c2 - p02 * y0) - p12 * y1) / p22, y2)))  # fmt: skip
    ok &= ~(two01 & (d01 == 0.0)) & ~(two02 & (d02 == 0.0)) & ~(two12 & (d12 == 0.0))
    ok &= ~(one0 & (p00 == 0.0)) & ~(one1 & (p11 == 0.0)) & ~(one2 & (p22 == 0.0))
    g = np.stack(
        (
            ((p00 * x0 + p01 * x1) + p02 * x2) + c0,
            ((p01 * x0 + p11 * x1) + p12 * x2) + c1,
            ((p02 * x0 + p12 * x1) + p22 * x2) + c2,
        )
    )
    return np.stack((x0, x1, x2)), g, ok


def _kkt(
    x: FloatArray, g: FloatArray, f: FloatArray, lo: FloatArray, hi: FloatArray, gtol: FloatArray
) -> np.ndarray:
    """Feasible within the slack, and every active bound's multiplier of the right sign."""
    inside = (lo <= x) & (x <= hi)
    signs = (f == 0.0) | (f * g <= gtol)
    out: np.ndarray = np.all(inside & signs, axis=0)
    return out
