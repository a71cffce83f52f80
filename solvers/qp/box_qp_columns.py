r"""A batch's three-variable box QPs solved column by column, as the per-target path does.

.. math:: \min_x\ \tfrac12 x^T P_k x + c_k^T x \quad \text{s.t.} \quad l_k \le x \le u_k,
   \qquad k = 1 \dots M

A batched QP IK iteration hands over the QPs of the columns whose damped step broke a
bound. On a three-joint chain the per-target path's guessed faces
(:func:`~ikcompare.solvers.qp.box_qp3.solve_box_qp3`) end in one or two faces, where the
vectorised enumeration (:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp`) visits all 27
for every column, each with a few dozen numpy calls: up to :data:`COLUMNS` QPs, each
column is solved by the function the per-target path calls, so the batched row also has
the per-target row's bits for a degenerate QP (two KKT faces). The measurement that set
:data:`COLUMNS` is in ``docs/DECISIONS.md``; with two variables (9 faces) the
enumeration is the faster one from a few dozen columns on, and stays.
"""

from __future__ import annotations

import math

import numpy as np

from ikcompare.models.arrays import FloatArray
from ikcompare.solvers.qp.box_qp3 import solve_box_qp3

#: At most this many three-variable QPs are solved column by column (more: enumerated).
COLUMNS = 512


def solve_box_qp_columns(
    P: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, skip_free: bool = False
) -> FloatArray:
    """Minimisers (3, M) of M box QPs: P (3, 3, M) symmetric; c, lb, ub (3, M).

    Column k is ``solve_box_qp3`` of its QP (clamped into its box), NaN where that is
    None (a non-finite input, no feasible face). ``skip_free``: as in
    :func:`~ikcompare.solvers.qp.box_qp.solve_box_qp`.
    """
    m = c.shape[1]
    none = (math.nan, math.nan, math.nan)
    out = []
    for r, ck, lk, uk in zip(
        P.reshape(9, m).T.tolist(), c.T.tolist(), lb.T.tolist(), ub.T.tolist(), strict=True
    ):
        p = (r[0], r[1], r[2], r[4], r[5], r[8])  # the upper triangle
        x = solve_box_qp3(p, (ck[0], ck[1], ck[2]), (lk[0], lk[1], lk[2]),
                          (uk[0], uk[1], uk[2]), skip_free)  # fmt: skip
        out.append(none if x is None else x)
    res: FloatArray = np.array(out, dtype=np.float64).reshape(m, 3).T
    return res
