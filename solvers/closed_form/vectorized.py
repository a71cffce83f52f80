r"""Vectorised closed form of the RR arm (and the RRR pose by its wrist centre), over N targets.

The same equations as :mod:`closed_form_rr`, evaluated with numpy on arrays:
for each target both branches in model coordinates, whether each has a
representative within the limits (revolute angles modulo :math:`2\pi`), and
the reachability mask. Used for workspace maps and the speed benchmark; the
scalar :func:`closed_form.solve` remains the reference (the tests compare them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.arrays import TWO_PI
from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.closed_form.solutions import FloatArray

if TYPE_CHECKING:
    from ikcompare.models import Chain


@dataclass(frozen=True)
class VectorBranches:
    """Both RR branches of N targets.

    Attributes:
        reachable: (N,) bool, inside the annulus (boundary tolerance 5e-13 m).
        q_down: (N, n) model q of ``elbow_down`` (meaningless where unreachable).
        q_up: (N, n) model q of ``elbow_up``.
        legal_down: (N,) bool, ``elbow_down`` has a representative within limits.
        legal_up: (N,) bool, ``elbow_up`` has a representative within limits.
    """

    reachable: np.ndarray
    q_down: FloatArray
    q_up: FloatArray
    legal_down: np.ndarray
    legal_up: np.ndarray


def _legal_column(q: FloatArray, lower: float, upper: float, revolute: bool) -> np.ndarray:
    """Whether each value has a representative (mod 2π if revolute) within [lower, upper]."""
    lo = lower - LIMIT_TOL
    if revolute:
        # smallest representative >= lo: q + 2π·ceil((lo - q) / 2π)
        rep = q + TWO_PI * np.ceil((lo - q) * (1.0 / TWO_PI))
        return rep <= upper + LIMIT_TOL
    return (q >= lo) & (q <= upper + LIMIT_TOL)


def _principal(q: FloatArray) -> FloatArray:
    r"""``q`` wrapped to :math:`[-\pi, \pi]` (the principal value, as ``angles.wrap``)."""
    out: FloatArray = q - TWO_PI * np.round(q * (1.0 / TWO_PI))
    return out


def _in_box(v: FloatArray, lower: float, upper: float) -> FloatArray:
    r"""The representative :math:`v + 2\pi k` in [lower, upper] nearest ``v``, clipped to it.

    Ties go to the lower one; where none is in the box, the first above ``lower``.
    """
    best = v + TWO_PI * np.ceil((lower - LIMIT_TOL - v) * (1.0 / TWO_PI))
    r = best + TWO_PI
    while bool(np.any(r <= upper + LIMIT_TOL)):
        closer = (r <= upper + LIMIT_TOL) & (np.abs(r - v) < np.abs(best - v))
        best = np.where(closer, r, best)
        r = r + TWO_PI
    out: FloatArray = np.clip(best, lower, upper)
    return out


#: Targets per block: blocks that fit in cache make the elementwise passes ~2x faster.
BLOCK = 16384


def rr_vectorized(
    chain: Chain, x: FloatArray, y: FloatArray, phi: FloatArray | None = None
) -> VectorBranches:
    """Both branches of the RR arm (or the RRR arm at pose angles ``phi``) for arrays x, y [m].

    Evaluated in blocks of :data:`BLOCK` targets.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n = x.size
    if n <= BLOCK:
        return _rr_block(chain, x, y, phi)
    k = 3 if phi is not None else 2
    reach = np.empty(n, dtype=bool)
    q_down, q_up = np.empty((n, k)), np.empty((n, k))
    legal_down, legal_up = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
    for s in range(0, n, BLOCK):
        e = min(n, s + BLOCK)
        vb = _rr_block(chain, x[s:e], y[s:e], None if phi is None else phi[s:e])
        reach[s:e] = vb.reachable
        q_down[s:e] = vb.q_down
        q_up[s:e] = vb.q_up
        legal_down[s:e] = vb.legal_down
        legal_up[s:e] = vb.legal_up
    return VectorBranches(reach, q_down, q_up, legal_down, legal_up)


def _rr_block(
    chain: Chain, x: FloatArray, y: FloatArray, phi: FloatArray | None = None
) -> VectorBranches:
    lengths = chain.lengths
    l1, l2 = float(lengths[0]), float(lengths[1])
    if phi is not None:
        l3 = float(lengths[2])
        x = x - l3 * np.cos(phi)
        y = y - l3 * np.sin(phi)
    r2 = x * x + y * y
    r = np.sqrt(r2)
    reachable = (r - (l1 + l2) <= 5e-13) & (abs(l1 - l2) - r <= 5e-13)
    c2 = np.clip((r2 - l1 * l1 - l2 * l2) * (1.0 / (2.0 * l1 * l2)), -1.0, 1.0)
    s2 = np.sqrt(1.0 - c2 * c2)
    base = np.arctan2(y, x)
    delta = np.arctan2(l2 * s2, l1 + l2 * c2)
    t2 = np.arccos(c2)
    signs, offsets = chain.plane.signs, chain.plane.offsets
    lower, upper = chain.lower.tolist(), chain.upper.tolist()
    out = []
    for sign in (1.0, -1.0):
        t1 = base - delta if sign > 0 else base + delta
        cols = [t1, t2 if sign > 0 else -t2]
        if phi is not None:
            cols.append(phi - cols[0] - cols[1])
        legal = reachable.copy()
        qcols = []
        for i, th in enumerate(cols):
            qi = th if (signs[i] == 1.0 and offsets[i] == 0.0) else signs[i] * (th - offsets[i])
            legal &= _legal_column(qi, lower[i], upper[i], True)
            qcols.append(qi)
        # as the scalar closed form: a legal branch at its representatives in the box (the
        # nearest to the principal value), an illegal one at its principal values
        final = [
            np.where(legal, _in_box(principal, lower[i], upper[i]), principal)
            for i, principal in enumerate(_principal(qc) for qc in qcols)
        ]
        out.append((np.column_stack(final), legal))
    return VectorBranches(reachable, out[0][0], out[1][0], out[0][1], out[1][1])
