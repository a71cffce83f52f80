r"""A batch's small box QPs solved column by column, as the per-target path does.

.. math:: \min_x\ \tfrac12 x^T P_k x + c_k^T x \quad \text{s.t.} \quad l_k \le x \le u_k,
   \qquad k = 1 \dots M

A batched QP IK iteration hands over the QPs of the columns whose damped step broke a
bound. On a two- or three-joint chain the per-target path's guessed faces
(:func:`~ikcompare.solvers.qp.box_qp2.solve_box_qp2`,
:func:`~ikcompare.solvers.qp.box_qp3.solve_box_qp3`) end in one or two faces, where the
vectorised enumeration (:func:`~ikcompare.solvers.qp.box_qp.solve_box_qp`) visits all
:math:`3^n` for every column, each with a few dozen numpy calls. Up to
:data:`COLUMNS` QPs, each column is solved by the function the per-target path calls, so
the batched row also has the per-target row's bits for a degenerate QP (two KKT faces);
more QPs of three variables take the same guesses on whole columns
(:mod:`~ikcompare.solvers.qp.box_qp3_batch`, the same bits), more of two the enumeration.
The measurements that set :data:`COLUMNS` are in ``docs/DECISIONS.md``.
"""

from __future__ import annotations

import math

import numpy as np

from ikcompare.models.arrays import FloatArray
from ikcompare.solvers.qp.box_qp2 import solve_box_qp2
from ikcompare.solvers.qp.box_qp3 import solve_box_qp3

#: Per number of variables, at most this many QPs are solved column by column (more: the
#: enumeration of two variables, the vectorised guesses of three, ``box_qp3_batch``; each
#: faster per QP on wider batches).
COLUMNS = {2: 64, 3: 96}


def solve_box_qp_columns(
    P: FloatArray, c: FloatArray, lb: FloatArray, ub: FloatArray, skip_free: bool = False
) -> FloatArray:
    """Minimisers (n, M) of M box QPs, n = 2 or 3: P (n, n, M) symmetric; c, lb, ub (n, M).

    Column k is ``solve_box_qp3`` or ``solve_box_qp2`` of its QP (clamped into its box),
    NaN where that is None (a non-finite input, no feasible face). ``skip_free``: as in
    :func:`~ikcompare.solvers.qp.box_qp.solve_box_qp`.
    """
    n, m = c.shape
    cs, ls, us = c.T.tolist(), lb.T.tolist(), ub.T.tolist()
    out: list[tuple[float, ...]] = []
    if n == 3:
        none: tuple[float, ...] = (math.nan, math.nan, math.nan)
        for r, ck, lk, uk in zip(P.reshape(9, m).T.tolist(), cs, ls, us, strict=True):
            p = (r[0], r[1], r[2], r[4], r[5], r[8])  # the upper triangle
            x3 = solve_box_qp3(p, (ck[0], ck[1], ck[2]), (lk[0], lk[1], lk[2]),
                               (uk[0], uk[1], uk[2]), skip_free)  # fmt: skip
            out.append(none if x3 is None else x3)
    else:
        none = (math.nan, math.nan)
        for r, ck, lk, uk in zip(P.reshape(4, m).T.tolist(), cs, ls, us, strict=True):
            x2 = solve_box_qp2(r[0], r[1], r[3], (ck[0], ck[1]), (lk[0], lk[1]),
                               (uk[0], uk[1]), skip_free)  # fmt: skip
            out.append(none if x2 is None else x2)
    res: FloatArray = np.array(out, dtype=np.float64).reshape(m, n).T
    return res
