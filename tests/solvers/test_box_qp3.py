"""The written-out three-variable box QP returns the general per-target solver's bits."""

from __future__ import annotations

import numpy as np

from ikcompare.solvers.qp.box_qp import solve_box_qp_small
from ikcompare.solvers.qp.box_qp3 import solve_box_qp3

QP = tuple[list[list[float]], list[float], list[float], list[float]]


def _qps(seed: int, m: int) -> list[QP]:
    """IK-like QPs: P = JᵀJ + λ²I (exactly symmetric), some with infinite or pinned bounds."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(m):
        jac = rng.normal(size=(3 if k % 2 else 2, 3))
        P = jac.T @ jac + rng.uniform(1e-6, 1e-1) * np.eye(3)
        P = np.triu(P) + np.triu(P, 1).T  # the upper triangle mirrored: symmetric bits
        c = -(jac.T @ rng.normal(size=jac.shape[0]))
        lb, ub = -rng.uniform(0.0, 0.4, 3), rng.uniform(0.0, 0.4, 3)
        if k % 7 == 0:
            lb[0], ub[0] = -np.inf, np.inf
        if k % 11 == 0:
            lb[1] = ub[1] = 0.0  # a joint on its bound: a zero-width range
        if k % 13 == 0:
            c *= 1e-14  # near the free face's origin
        out.append((P.tolist(), c.tolist(), lb.tolist(), ub.tolist()))
    return out


def test_it_returns_the_bits_of_the_general_solver() -> None:
    """6000 QPs, with and without the free face: equal tuples, bit for bit; the written-out
    guesses end most of them (counted through the enumeration it falls back to)."""
    import ikcompare.solvers.qp.box_qp3 as mod

    fallbacks = 0
    original = mod._enumerate

    def counting(*args):  # type: ignore[no-untyped-def]
        nonlocal fallbacks
        fallbacks += 1
        return original(*args)

    mod._enumerate = counting
    try:
        qps = _qps(5, 3000)
        for i, (P, c, lb, ub) in enumerate(qps):
            p = (P[0][0], P[0][1], P[0][2], P[1][1], P[1][2], P[2][2])
            for skip in (False, True):
                want = solve_box_qp_small(P, c, lb, ub, skip)
                got = solve_box_qp3(p, tuple(c), tuple(lb), tuple(ub), skip)  # type: ignore[arg-type]
                assert (got is None) == (want is None), (i, skip)
                if want is not None:
                    assert got == tuple(want), (i, skip, got, want)
    finally:
        mod._enumerate = original
    assert 0 < fallbacks < 0.7 * 2 * len(qps)  # skip_free enumerates where the free face holds


def test_a_non_finite_qp_has_no_solution() -> None:
    p = (1.0, 0.0, 0.0, 1.0, 0.0, 1.0)
    box = (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)
    assert solve_box_qp3(p, (float("nan"), 0.0, 0.0), *box) is None
    assert solve_box_qp3((1.0, float("inf"), 0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 0.0), *box) is None
    assert solve_box_qp3(p, (0.5, 0.0, -3.0), *box) == (-0.5, 0.0, 1.0)
