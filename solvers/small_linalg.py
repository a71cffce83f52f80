r"""Many small symmetric positive definite systems at once, the batch axis last.

:func:`solve_spd` solves :math:`A_m x_m = b_m` for every :math:`m`, with ``a``
of shape (k, k, M) and ``b`` of shape (k, M): by the adjugate (Cramer's rule)
for :math:`k \le 3`, elementwise on contiguous (M,) rows, which is several
times faster than a batched LAPACK call on 2 × 2 and 3 × 3 matrices; by
``numpy.linalg.solve`` above that.
"""

from __future__ import annotations

import numpy as np

from ikcompare.solvers.ik_result import FloatArray


def solve_spd(a: FloatArray, b: FloatArray) -> FloatArray:
    """Solutions (k, M) of M symmetric k × k systems ``a`` (k, k, M), ``b`` (k, M)."""
    k = b.shape[0]
    if k == 1:
        out: FloatArray = b / a[0, 0]
        return out
    if k == 2:
        a00, a01, a11 = a[0, 0], a[0, 1], a[1, 1]
        det = a00 * a11 - a01 * a01
        out = np.empty_like(b)
        out[0] = (a11 * b[0] - a01 * b[1]) / det
        out[1] = (a00 * b[1] - a01 * b[0]) / det
        return out
    if k == 3:
        a00, a01, a02, a11, a12, a22 = a[0, 0], a[0, 1], a[0, 2], a[1, 1], a[1, 2], a[2, 2]
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        c11 = a00 * a22 - a02 * a02
        c12 = a01 * a02 - a00 * a12
        c22 = a00 * a11 - a01 * a01
        det = a00 * c00 + a01 * c01 + a02 * c02
        b0, b1, b2 = b[0], b[1], b[2]
        out = np.empty_like(b)
        out[0] = (c00 * b0 + c01 * b1 + c02 * b2) / det
        out[1] = (c01 * b0 + c11 * b1 + c12 * b2) / det
        out[2] = (c02 * b0 + c12 * b1 + c22 * b2) / det
        return out
    sol = np.linalg.solve(np.moveaxis(a, -1, 0), b.T[..., None])[..., 0]
    res: FloatArray = np.ascontiguousarray(sol.T)
    return res


def gram(jac: FloatArray, lam2: FloatArray) -> FloatArray:
    r""":math:`J J^T + \lambda^2 I`, (r, r, M), of Jacobians (r, n, M) and ``lam2`` (M,)."""
    r = jac.shape[0]
    out = np.empty((r, r, jac.shape[2]))
    for i in range(r):
        for j in range(i, r):
            v = np.einsum("km,km->m", jac[i], jac[j])
            out[i, j] = v
            out[j, i] = v
        out[i, i] += lam2
    return out


def normal(jac: FloatArray, lam2: FloatArray) -> FloatArray:
    r""":math:`J^T J + \lambda^2 I`, (n, n, M), of Jacobians (r, n, M) and ``lam2`` (M,)."""
    return gram(np.swapaxes(jac, 0, 1), lam2)


def jt_times(jac: FloatArray, w: FloatArray) -> FloatArray:
    r""":math:`J^T w`, (n, M), for Jacobians (r, n, M) and ``w`` (r, M)."""
    out: FloatArray = np.einsum("rnm,rm->nm", jac, w)
    return out


def j_times(jac: FloatArray, z: FloatArray) -> FloatArray:
    r""":math:`J z`, (r, M), for Jacobians (r, n, M) and ``z`` (n, M)."""
    out: FloatArray = np.einsum("rnm,nm->rm", jac, z)
    return out
