r"""The smallest eigenvalue of a symmetric 3 × 3 matrix, by cyclic Jacobi rotations.

``sigma`` damping needs :math:`\sigma_{min}^2`, the smallest eigenvalue of
:math:`G = J J^T`, at every iteration; a pose target on three joints gives a 3 × 3
:math:`G`. LAPACK's ``eigvalsh`` costs a numpy call per iteration and its bits belong to
no float code, so the per-target kernels could not run it. The cyclic Jacobi method
uses only ``+ - * /``, ``abs``, ``copysign`` and ``sqrt``, each rounded exactly or
exact, so :func:`lowest_eigenvalue` on floats and :func:`lowest_eigenvalue_rows` on (M,)
rows give the same bits, and its absolute error is of the order of
:math:`\epsilon \|G\|`, as LAPACK's is (Demmel & Veselić 1992: Jacobi is at least as
accurate as the QR algorithm on symmetric matrices).

Each sweep rotates the pairs (0, 1), (0, 2), (1, 2) in turn; the rotation of pair
:math:`(p, q)` (Rutishauser's form, as in Numerical Recipes) is

.. math::

    \theta = \frac{a_{qq} - a_{pp}}{2 a_{pq}}, \quad
    t = \frac{\operatorname{sgn}\theta}{|\theta| + \sqrt{\theta^2 + 1}}, \quad
    c = \frac{1}{\sqrt{t^2 + 1}}, \quad s = t c,

    a_{pp} \leftarrow a_{pp} - t a_{pq}, \quad a_{qq} \leftarrow a_{qq} + t a_{pq}, \quad
    a_{pq} \leftarrow 0, \quad
    a_{rp} \leftarrow c a_{rp} - s a_{rq}, \quad a_{rq} \leftarrow s a_{rp} + c a_{rq}.

A pair whose :math:`|a_{pq}|` is at most :data:`NEGLIGIBLE` × :math:`(|a_{pp}| + |a_{qq}|)`
is not rotated; the sweeps end when none was, or after :data:`SWEEPS`. On 20,000 matrices
(random, near rank 2, with two close tiny eigenvalues, and RRR pose Jacobians' Gram
matrices) four sweeps reached the fixed point every time, and the result was within
3.4e-16 × (1 + trace) of ``eigvalsh``'s.
"""

from __future__ import annotations

import math

import numpy as np

from ikcompare.solvers.core.result import FloatArray

#: Most sweeps (four sufficed on every matrix tried).
SWEEPS = 8
#: An off-diagonal entry this small relative to its two diagonal entries is not rotated.
NEGLIGIBLE = 2.0**-53


def lowest_eigenvalue(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float
) -> float:
    """The smallest eigenvalue of the symmetric matrix with this upper triangle (see module)."""
    for _ in range(SWEEPS):
        rotated = False
        got = _turn(a00, a11, a01, a02, a12)  # (p, q, r) = (0, 1, 2)
        if got is not None:
            a00, a11, a02, a12 = got
            a01, rotated = 0.0, True
        got = _turn(a00, a22, a02, a01, a12)  # (0, 2, 1)
        if got is not None:
            a00, a22, a01, a12 = got
            a02, rotated = 0.0, True
        got = _turn(a11, a22, a12, a01, a02)  # (1, 2, 0)
        if got is not None:
            a11, a22, a01, a02 = got
            a12, rotated = 0.0, True
        if not rotated:
            break
    low = a11 if a11 < a00 else a00
    return a22 if a22 < low else low


def _turn(
    app: float, aqq: float, apq: float, arp: float, arq: float
) -> tuple[float, float, float, float] | None:
    """The rotation of pair (p, q): new ``(app, aqq, arp, arq)``, or None (negligible apq)."""
    if not abs(apq) > NEGLIGIBLE * (abs(app) + abs(aqq)):
        return None
    th = (aqq - app) / (apq + apq)
    t = math.copysign(1.0, th) / (abs(th) + math.sqrt(th * th + 1.0))
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    return app - t * apq, aqq + t * apq, c * arp - s * arq, s * arp + c * arq


def lowest_eigenvalue_rows(
    a00: FloatArray,
    a01: FloatArray,
    a02: FloatArray,
    a11: FloatArray,
    a12: FloatArray,
    a22: FloatArray,
) -> FloatArray:
    """:func:`lowest_eigenvalue` of M matrices, each entry an (M,) row: the same bits.

    A row whose pair is not rotated keeps its entries as they are (``where``), so a row
    that has reached its fixed point while others go on sweeping is unchanged, as the
    float version, which stops there.
    """
    a00, a01, a02, a11, a12, a22 = (
        np.array(a, dtype=np.float64) for a in (a00, a01, a02, a11, a12, a22)
    )
    for _ in range(SWEEPS):
        do01, (a00, a11, a02, a12) = _turn_rows(a00, a11, a01, a02, a12)
        a01 = np.where(do01, 0.0, a01)
        do02, (a00, a22, a01, a12) = _turn_rows(a00, a22, a02, a01, a12)
        a02 = np.where(do02, 0.0, a02)
        do12, (a11, a22, a01, a02) = _turn_rows(a11, a22, a12, a01, a02)
        a12 = np.where(do12, 0.0, a12)
        if not (do01 | do02 | do12).any():
            break
    low = np.where(a11 < a00, a11, a00)
    out: FloatArray = np.where(a22 < low, a22, low)
    return out


def _turn_rows(
    app: FloatArray, aqq: FloatArray, apq: FloatArray, arp: FloatArray, arq: FloatArray
) -> tuple[np.ndarray, tuple[FloatArray, FloatArray, FloatArray, FloatArray]]:
    """:func:`_turn` on rows: which rows rotate, and the four entries (the others kept)."""
    with np.errstate(all="ignore"):  # rows not rotated may divide by zero
        do = np.abs(apq) > NEGLIGIBLE * (np.abs(app) + np.abs(aqq))
        t, c, s = _rotation(app, aqq, apq)
        new = (app - t * apq, aqq + t * apq, c * arp - s * arq, s * arp + c * arq)
    old = (app, aqq, arp, arq)
    return do, (
        np.where(do, new[0], old[0]),
        np.where(do, new[1], old[1]),
        np.where(do, new[2], old[2]),
        np.where(do, new[3], old[3]),
    )


def _rotation(
    app: FloatArray, aqq: FloatArray, apq: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(t, c, s)`` of the rotation that zeroes ``apq`` (rows; see the module)."""
    th = (aqq - app) / (apq + apq)
    t = np.copysign(1.0, th) / (np.abs(th) + np.sqrt(th * th + 1.0))
    c = 1.0 / np.sqrt(t * t + 1.0)
    return t, c, t * c
