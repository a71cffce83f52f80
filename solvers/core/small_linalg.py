r"""Small linear algebra written once for plain floats and for arrays (the batch axis last).

The per-target loop works on Python floats, the batched engine on (M,) rows; both call
the functions here, which use only ``+ - * /`` in a fixed order. IEEE arithmetic rounds
each of those exactly, so a batched solve and a per-target solve of the same problem
compute the same bits, whatever M (no fused, reordered or blocked reduction, as
``einsum`` or LAPACK may do). That is what lets row i of a batch equal ``solve(i)``
even on iterations that amplify rounding (an unreachable target, a near-singular start).

:func:`sym_solve` solves :math:`A x = b` for a symmetric :math:`k \times k` system,
:math:`k \le 3`, by the adjugate (Cramer's rule), which on (M,) rows is several times
faster than a batched LAPACK call on 2 × 2 and 3 × 3 matrices; larger systems (not met
on planar chains of up to three joints) go to ``numpy.linalg.solve``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ikcompare.solvers.core.result import FloatArray


def dot(a: Sequence[Any], b: Sequence[Any]) -> Any:
    r""":math:`\sum_k a_k b_k`, summed in order k = 0, 1, ... (floats or rows)."""
    out = a[0] * b[0]
    for k in range(1, len(a)):
        out = out + a[k] * b[k]
    return out


def sym_solve(a: Sequence[Sequence[Any]], b: Sequence[Any]) -> list[Any]:
    r"""The solution of the symmetric system :math:`a x = b` (entries floats or rows), k ≤ 3.

    Cramer's rule on the upper triangle; a singular system gives inf or NaN, never an
    exception (with rows, column by column).
    """
    k = len(b)
    if k == 1:
        return [b[0] / a[0][0]]
    if k == 2:
        a00, a01, a11 = a[0][0], a[0][1], a[1][1]
        det = a00 * a11 - a01 * a01
        return [(a11 * b[0] - a01 * b[1]) / det, (a00 * b[1] - a01 * b[0]) / det]
    if k == 3:
        a00, a01, a02, a11, a12, a22 = a[0][0], a[0][1], a[0][2], a[1][1], a[1][2], a[2][2]
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        c11 = a00 * a22 - a02 * a02
        c12 = a01 * a02 - a00 * a12
        c22 = a00 * a11 - a01 * a01
        det = a00 * c00 + a01 * c01 + a02 * c02
        b0, b1, b2 = b[0], b[1], b[2]
        return [
            (c00 * b0 + c01 * b1 + c02 * b2) / det,
            (c01 * b0 + c11 * b1 + c12 * b2) / det,
            (c02 * b0 + c12 * b1 + c22 * b2) / det,
        ]
    big = np.array([[np.asarray(v, dtype=float) for v in row] for row in a], dtype=float)
    rhs = np.array([np.asarray(v, dtype=float) for v in b], dtype=float)
    if big.ndim == 2:
        with np.errstate(all="ignore"):
            try:
                return list(np.linalg.solve(big, rhs))
            except np.linalg.LinAlgError:
                return [np.nan] * k
    sol = np.linalg.solve(np.moveaxis(big, -1, 0), rhs.T[..., None])[..., 0]
    return list(np.ascontiguousarray(sol.T))


def gram_entries(jac: Sequence[Sequence[Any]], lam2: Any) -> list[list[Any]]:
    r""":math:`J J^T + \lambda^2 I` of the task rows ``jac`` (r rows of n entries)."""
    r = len(jac)
    out: list[list[Any]] = [[None] * r for _ in range(r)]
    for i in range(r):
        for j in range(i, r):
            v = dot(jac[i], jac[j])
            out[i][j] = out[j][i] = v + lam2 if i == j else v
    return out


def jt_entries(jac: Sequence[Sequence[Any]], w: Sequence[Any]) -> list[Any]:
    r""":math:`J^T w`: entry k is :math:`\sum_r J_{rk} w_r`, in order r = 0, 1, ... ."""
    return [dot([row[k] for row in jac], w) for k in range(len(jac[0]))]


def j_entries(jac: Sequence[Sequence[Any]], z: Sequence[Any]) -> list[Any]:
    r""":math:`J z`: entry r is :math:`\sum_k J_{rk} z_k`, in order k = 0, 1, ... ."""
    return [dot(row, z) for row in jac]


#: Widths (M) up to which the array functions multiply whole stacks at once: fewer numpy
#: calls, which is what an iteration of a narrow working set costs; wider sets go row by
#: row, with less memory traffic. Both compute the same products and sums in the same
#: order, so the same bits (measured: the stacked form is 1.3-3x faster up to a few
#: thousand columns and up to 2x slower at 32768).
NARROW = 2048


def dot_rows(a: FloatArray, b: FloatArray, out: FloatArray | None = None) -> FloatArray:
    r""":func:`dot` of rows (n, M): plain products and sums in order, into ``out`` (M,)."""
    if a.shape[-1] <= NARROW:
        return _sum_rows(np.multiply(a, b), out)
    res = np.multiply(a[0], b[0], out=out)
    if a.shape[0] > 1:
        tmp = np.empty_like(res)
        for k in range(1, a.shape[0]):
            np.multiply(a[k], b[k], out=tmp)
            np.add(res, tmp, out=res)
    return res


def _sum_rows(prod: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """``prod[0] + prod[1] + …`` along the first axis, added in that order, into ``out``."""
    if prod.shape[0] == 1:
        if out is None:
            return prod[0].copy()
        out[...] = prod[0]
        return out
    res = np.add(prod[0], prod[1], out=out)
    for k in range(2, prod.shape[0]):
        np.add(res, prod[k], out=res)
    return res


def _sum_along(prod: FloatArray, axis: int) -> FloatArray:
    """The sum of ``prod`` over ``axis``, its entries added in order (k = 0, 1, …)."""
    at: list[Any] = [slice(None)] * prod.ndim

    def part(k: int) -> FloatArray:
        at[axis] = k
        out: FloatArray = prod[tuple(at)]
        return out

    if prod.shape[axis] == 1:
        return part(0).copy()
    res = np.add(part(0), part(1))
    for k in range(2, prod.shape[axis]):
        np.add(res, part(k), out=res)
    return res


def solve_spd(a: FloatArray, b: FloatArray) -> FloatArray:
    """Solutions (k, M) of M symmetric k × k systems ``a`` (k, k, M), ``b`` (k, M).

    :func:`sym_solve`'s arithmetic. For k = 2 in fewer numpy calls, which is what an
    iteration of a narrow working set costs: the four products
    :math:`a_{11} b_0, a_{01} b_1, a_{01} b_0, a_{00} b_1` from one multiply of the
    flipped matrix (``a`` symmetric entry for entry, as :func:`gram` makes it), then the
    same differences and quotients.
    """
    if a.shape[0] == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[0, 1]
        prod = a[::-1, ::-1] * b  # [[a11 b0, a01 b1], [a01 b0, a00 b1]]
        out = np.empty_like(b)
        np.subtract(prod[0, 0], prod[0, 1], out=out[0])
        np.subtract(prod[1, 1], prod[1, 0], out=out[1])
        out /= det
        return out
    out = np.empty_like(b)
    for i, row in enumerate(sym_solve(a, b)):
        out[i] = row
    return out


def gram(jac: FloatArray, lam2: FloatArray | float = 0.0) -> FloatArray:
    r""":math:`J J^T + \lambda^2 I`, (r, r, M), of Jacobians (r, n, M) and ``lam2`` (M,).

    The arithmetic of :func:`gram_entries`: each entry's products summed over k in order,
    then :math:`\lambda^2` added to the diagonal. Up to :data:`NARROW` columns, every
    product :math:`J_{ik} J_{jk}` comes from one multiply (both triangles: a product does
    not depend on its order).
    """
    r, m = jac.shape[0], jac.shape[2]
    if m <= NARROW:
        out = _sum_along(jac[:, None] * jac[None, :], 2)  # products (r, r, n, M)
    else:
        out = np.empty((r, r, m))
        for i in range(r):
            for j in range(i, r):
                dot_rows(jac[i], jac[j], out=out[i, j])
                if j > i:
                    out[j, i] = out[i, j]
    diagonal = out.reshape(r * r, m)[:: r + 1]  # a view of the r diagonal rows
    diagonal += lam2
    return out


def normal(jac: FloatArray, lam2: FloatArray) -> FloatArray:
    r""":math:`J^T J + \lambda^2 I`, (n, n, M), of Jacobians (r, n, M) and ``lam2`` (M,)."""
    return gram(np.swapaxes(jac, 0, 1), lam2)


def jt_times(jac: FloatArray, w: FloatArray) -> FloatArray:
    r""":math:`J^T w`, (n, M), for Jacobians (r, n, M) and ``w`` (r, M) (:func:`jt_entries`)."""
    if w.shape[1] <= NARROW:
        return _sum_rows(jac * w[:, None])
    n = jac.shape[1]
    out = np.empty((n, w.shape[1]))
    for k in range(n):
        dot_rows(jac[:, k], w, out=out[k])
    return out


def j_times(jac: FloatArray, z: FloatArray) -> FloatArray:
    r""":math:`J z`, (r, M), for Jacobians (r, n, M) and ``z`` (n, M) (:func:`j_entries`)."""
    if z.shape[1] <= NARROW:
        return _sum_along(jac * z[None], 1)  # products (r, n, M)
    r = jac.shape[0]
    out = np.empty((r, z.shape[1]))
    for i in range(r):
        dot_rows(jac[i], z, out=out[i])
    return out
