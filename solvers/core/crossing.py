r"""Limit crossings: a start stuck on a joint limit continues from the limit's other side.

A revolute joint whose range :math:`[l, u]` is narrower than :math:`2\pi` leaves
a gap :math:`(u, l + 2\pi)` on the circle. A projected method cannot pass it: a
start whose path to a solution runs through the gap ends pinned on :math:`u` (or
:math:`l`), stalled, although turning on through the gap would reach a legal
configuration from :math:`l` (or :math:`u`). A **crossing** is the next start,
from where the failed start ended with one joint moved to its other bound: the
search's jump through the gap (every iterate stays within the limits).

The joint crossed is, among the crossable joints on a bound (within
:data:`PIN_TOL`), one whose descent direction :math:`g = J^T e` (the gradient of
:math:`-\tfrac12\|e\|^2`) points out of its range, the largest :math:`|g_i|`
first (else the largest :math:`|g_i|` of any joint on a bound), never one that
would undo a crossing made earlier in the solve. At most ``crossings`` per solve
(:class:`~ikcompare.solvers.core.loop_options.LoopOptions`), after a start that
ended ``stalled`` or at its iteration cap. Every start loop (per target, the
kernels' and the batched engine's) decides with these functions, so the three
give the same answer bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.core.result import MAX_ITERATIONS, STALLED, FloatArray

#: How close to a bound a joint counts as on it [rad].
PIN_TOL = LIMIT_TOL
#: The statuses after which a crossing may follow.
CROSSABLE = (STALLED, MAX_ITERATIONS)


def descent(e: Sequence[float], jac: Sequence[Sequence[float]]) -> list[float]:
    r""":math:`g_j = \sum_r e_r J_{rj}` [m or rad per rad], summed in row order."""
    n = len(jac[0])
    out = []
    for j in range(n):
        acc = e[0] * jac[0][j]
        for r in range(1, len(e)):
            acc = acc + e[r] * jac[r][j]
        out.append(acc)
    return out


def pick(
    q: Sequence[float],
    g: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    crossable: Sequence[bool],
    used: int,
) -> tuple[int, int] | None:
    """The joint to cross and the bit that records it (see the module), or None.

    ``used``: the bits of the crossings made so far, bit 2j for joint j crossed from
    its lower bound to its upper one, bit 2j + 1 for upper to lower.
    """
    best: tuple[int, int] | None = None
    best_out, best_mag = False, -1.0
    for j, ok in enumerate(crossable):
        if not ok:
            continue
        if abs(q[j] - lower[j]) <= PIN_TOL:
            bit, undo, out = 1 << (2 * j), 1 << (2 * j + 1), g[j] < 0.0
        elif abs(q[j] - upper[j]) <= PIN_TOL:
            bit, undo, out = 1 << (2 * j + 1), 1 << (2 * j), g[j] > 0.0
        else:
            continue
        if used & undo:
            continue
        mag = abs(g[j])
        if (out and not best_out) or (out == best_out and mag > best_mag):
            best, best_out, best_mag = (j, bit), out, mag
    return best


def crossed(
    q: Sequence[float], j: int, lower: Sequence[float], upper: Sequence[float]
) -> list[float]:
    """``q`` with joint ``j`` moved to its other bound."""
    out = list(q)
    out[j] = upper[j] if abs(q[j] - lower[j]) <= PIN_TOL else lower[j]
    return out


def pick_columns(
    q: FloatArray,
    g: FloatArray,
    lower: Sequence[float],
    upper: Sequence[float],
    crossable: Sequence[bool],
    used: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pick` for columns ``q``, ``g`` (n, M): (joint (M,), −1 for none; its bit)."""
    m = q.shape[1]
    joint = np.full(m, -1, dtype=np.int64)
    bits = np.zeros(m, dtype=np.int64)
    best_out = np.zeros(m, dtype=bool)
    best_mag = np.full(m, -1.0)
    for j, ok in enumerate(crossable):
        if not ok:
            continue
        at_lo = np.abs(q[j] - lower[j]) <= PIN_TOL
        at_hi = ~at_lo & (np.abs(q[j] - upper[j]) <= PIN_TOL)
        bit = np.where(at_lo, 1 << (2 * j), 1 << (2 * j + 1))
        undo = np.where(at_lo, 1 << (2 * j + 1), 1 << (2 * j))
        out = np.where(at_lo, g[j] < 0.0, g[j] > 0.0)
        mag = np.abs(g[j])
        cand = (at_lo | at_hi) & ((used & undo) == 0)
        take = cand & ((out & ~best_out) | ((out == best_out) & (mag > best_mag)))
        joint[take], bits[take] = j, bit[take]
        best_out[take], best_mag[take] = out[take], mag[take]
    return joint, bits


def descent_columns(e: FloatArray, jac: FloatArray) -> FloatArray:
    """:func:`descent` for columns: ``e`` (r, M), ``jac`` (r, n, M) → (n, M), in row order."""
    out: FloatArray = e[0] * jac[0]
    for r in range(1, e.shape[0]):
        out = out + e[r] * jac[r]
    return out
