r"""The clamping loop: a joint the step would push past a limit is held there, the rest re-solved.

Projecting a damped step onto the box wastes the part of it that a joint on its limit
cannot take: the other joints move only by what they would have moved anyway, and a
start whose path runs along a limit creeps (hundreds of iterations on RRR position
targets). The clamping loop (Baerlocher & Boulic, "An inverse kinematics architecture
enforcing an arbitrary number of strict priority levels", The Visual Computer 20(6),
2004) re-solves the step without the joints it clamps. With :math:`F` the clamped
joints (none at first), each pass computes

.. math::

    \Delta q_{\bar F} = \mathrm{step}\big(e - J_F\,\Delta q_F,\ J_{\bar F}\big), \qquad
    \Delta q_j = b_j - q_j \quad (j \in F),

the method's damped step on the Jacobian with the clamped columns set to zero and the
error less what the clamped joints' moves to their limits :math:`b_j` do. A box joint
:math:`j \notin F` with :math:`q_j + \Delta q_j` outside :math:`[l_j, u_j]` joins
:math:`F`, with :math:`b_j` the limit it would pass; the loop ends at the first pass
that clamps nothing, or when every joint is clamped (at most n + 1 steps). Full-circle
joints are never clamped (they wrap). A joint on its limit that the step pushes
outwards is clamped with :math:`\Delta q_j = 0`, and the others take the whole task.

The error is updated joint by joint in order, row by row (:math:`e_r \leftarrow e_r -
J_{rj}\,\Delta q_j`), in both functions, so a batched row and a per-target solve give
the same bits.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ikcompare.solvers.core.result import FloatArray

#: ``step(e, jac) -> Δq``: a method's damped step on plain floats (task rows × joints).
Step = Callable[[list[float], list[list[float]]], list[float]]
#: ``step(e, jac, λ²) -> Δq`` on (r, M), (r, n, M) and (M,) arrays: (n, M).
BatchStep = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


def clamp_step(
    step: Step,
    q: Sequence[float],
    e: list[float],
    jac: list[list[float]],
    lo: Sequence[float],
    hi: Sequence[float],
    circ: Sequence[bool],
) -> list[float]:
    """The clamping loop's step at ``q`` (see the module); ``e`` and ``jac`` are not changed.

    A NaN entry is never clamped (a singular step, all NaN, is returned as it is: the
    loop's ``non_finite``); an infinite one is, like any other past a limit.
    """
    n = len(q)
    dq = step(e, jac)
    clamped: list[float | None] = [None] * n
    e_left: list[float] | None = None
    jac_left: list[list[float]] = jac
    while True:
        moved = False
        for j in range(n):
            if clamped[j] is not None or circ[j]:
                continue
            v = q[j] + dq[j]
            if not (v < lo[j] or v > hi[j]):  # in the box, or NaN (returned as it is)
                continue
            if e_left is None:
                e_left, jac_left = list(e), [list(row) for row in jac]
            d = (lo[j] if v < lo[j] else hi[j]) - q[j]
            clamped[j] = d
            for r, row in enumerate(jac_left):
                e_left[r] = e_left[r] - row[j] * d
                row[j] = 0.0
            moved = True
        if not moved or all(c is not None for c in clamped):
            break
        assert e_left is not None
        dq = step(e_left, jac_left)
    return [d if d is not None else v for d, v in zip(clamped, dq, strict=True)]


def clamp_step_batch(
    step: BatchStep,
    q: FloatArray,
    e: FloatArray,
    jac: FloatArray,
    lam2: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    box: np.ndarray,
) -> FloatArray:
    """:func:`clamp_step` for M iterates: ``q`` (n, M), ``e`` (r, M), ``jac`` (r, n, M).

    ``lam2``: (M,) the damping; ``lo``, ``hi``: (n, 1) limits; ``box``: (n,) the joints
    that may be clamped. ``step`` works row by row (a row's step depends on its own
    entries only). The first step is taken for every row; the passes after it re-solve
    only the rows that clamped a joint in the pass before.
    """
    n = q.shape[0]
    dq = step(e, jac, lam2)
    hit = ((q + dq < lo) | (q + dq > hi)) & box[:, None]
    rows = np.flatnonzero(hit.any(axis=0))
    if rows.size == 0:
        return dq
    qs, d = q[:, rows], dq[:, rows]
    e_left, jac_left = e[:, rows], jac[:, :, rows]  # copies (fancy indexing)
    lam2_left = np.broadcast_to(lam2, q.shape[1:])[rows]
    clamped = np.zeros(qs.shape, dtype=bool)
    moves = np.zeros(qs.shape)
    going = np.ones(rows.size, dtype=bool)
    box_col = box[:, None]
    for _ in range(n):
        new = qs + d
        below = new < lo
        hit = (below | (new > hi)) & ~clamped & box_col & going
        going = hit.any(axis=0)
        move = np.where(below, lo, hi) - qs  # to the limit each joint would pass
        moves = np.where(hit, move, moves)
        for j in np.flatnonzero(hit.any(axis=1)):  # in joint order, every task row at once
            at = hit[j]
            e_left = np.where(at, e_left - jac_left[:, j] * move[j], e_left)
            jac_left[:, j] = np.where(at, 0.0, jac_left[:, j])
        clamped |= hit
        going &= ~clamped.all(axis=0)
        if not going.any():
            break
        d = np.where(going, step(e_left, jac_left, lam2_left), d)
    out = dq.copy()
    out[:, rows] = np.where(clamped, moves, d)
    return out
