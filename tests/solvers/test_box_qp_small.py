"""The written-out two- and three-variable box QPs return the general per-target solver's bits."""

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


def test_a_batch_column_by_column_is_the_per_target_solver_and_the_enumeration() -> None:
    """``solve_box_qp_columns``: column k is ``solve_box_qp3`` of QP k (NaN where None), and
    equals the vectorised enumeration's bits on these QPs (none degenerate)."""
    from ikcompare.solvers.qp.box_qp import solve_box_qp
    from ikcompare.solvers.qp.box_qp_columns import solve_box_qp_columns

    qps = _qps(9, 600)
    qps[3] = (qps[3][0], [float("nan"), 0.0, 0.0], qps[3][2], qps[3][3])  # no solution
    P = np.stack([np.array(q[0]) for q in qps], axis=2)
    c, lb, ub = (np.array([q[i] for q in qps]).T for i in (1, 2, 3))
    for skip in (False, True):
        got = solve_box_qp_columns(P, c, lb, ub, skip)
        assert got.shape == (3, len(qps))
        for k, (Pk, ck, lk, uk) in enumerate(qps):
            p = (Pk[0][0], Pk[0][1], Pk[0][2], Pk[1][1], Pk[1][2], Pk[2][2])
            want = solve_box_qp3(p, tuple(ck), tuple(lk), tuple(uk), skip)  # type: ignore[arg-type]
            if want is None:
                assert np.isnan(got[:, k]).all(), k
            else:
                assert tuple(got[:, k].tolist()) == want, (k, skip)
        enumerated = solve_box_qp(P, c, lb, ub, skip_free=skip)
        assert enumerated.tobytes() == got.tobytes()
    assert np.isnan(got[:, 3]).all() and np.isfinite(np.delete(got, 3, axis=1)).all()


def _qps2(seed: int, m: int) -> list[QP]:
    """Two-variable IK-like QPs (P = JᵀJ + λ²I), some with infinite, pinned or crossed bounds."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(m):
        jac = rng.normal(size=(2, 2))
        P = jac.T @ jac + rng.uniform(1e-6, 1e-1) * np.eye(2)
        P[1, 0] = P[0, 1]
        c = -(jac.T @ rng.normal(size=2))
        lb, ub = -rng.uniform(0.0, 0.4, 2), rng.uniform(0.0, 0.4, 2)
        if k % 7 == 0:
            lb[0], ub[0] = -np.inf, np.inf
        if k % 11 == 0:
            lb[1] = ub[1] = 0.0
        if k % 13 == 0:
            c *= 1e-14
        if k % 17 == 0:
            lb[0], ub[0] = -np.inf, -0.5  # the free minimiser far above a one-sided bound
        out.append((P.tolist(), c.tolist(), lb.tolist(), ub.tolist()))
    return out


def test_the_two_variable_qp_returns_the_bits_of_the_general_solver() -> None:
    """``solve_box_qp2`` on 4000 QPs, with and without the free face: the general solver's
    tuples, bit for bit; and None exactly where it gives None."""
    from ikcompare.solvers.qp.box_qp2 import solve_box_qp2

    for i, (P, c, lb, ub) in enumerate(_qps2(3, 4000)):
        for skip in (False, True):
            want = solve_box_qp_small(P, c, lb, ub, skip)
            got = solve_box_qp2(P[0][0], P[0][1], P[1][1], (c[0], c[1]), (lb[0], lb[1]),
                                (ub[0], ub[1]), skip)  # fmt: skip
            assert (got is None) == (want is None), (i, skip)
            if want is not None:
                assert got == tuple(want), (i, skip, got, want)
    nan, inf = float("nan"), float("inf")
    box = (-1.0, -1.0), (1.0, 1.0)
    assert solve_box_qp2(1.0, 0.0, 1.0, (nan, 0.0), *box) is None
    assert solve_box_qp2(1.0, inf, 1.0, (0.0, 0.0), *box) is None
    want = solve_box_qp_small([[0.0, 0.0], [0.0, 0.0]], [1.0, -1.0], [-1.0, -1.0], [1.0, 1.0])
    got = solve_box_qp2(0.0, 0.0, 0.0, (1.0, -1.0), *box)
    assert want is not None and got == tuple(want)  # singular P: the enumeration's corner


def _bits(x: np.ndarray) -> np.ndarray:
    """The float64 bits of ``x``, every NaN as one pattern (signed zeros kept apart)."""
    return np.where(np.isnan(x), np.nan, x).view(np.int64)


def test_the_vectorised_guesses_are_solve_box_qp3_column_by_column() -> None:
    """``solve_box_qp3_batch``: column k has ``solve_box_qp3``'s bits (NaN where None), with
    and without the free face, on IK-like QPs with infinite and pinned bounds, QPs with a
    singular P or a non-finite entry, an overflowing sum and a free face on its bound; and
    most columns end on a guessed face without the per-column solver."""
    import ikcompare.solvers.qp.box_qp3_batch as mod

    qps = _qps(21, 4000)
    rng = np.random.default_rng(4)
    singular = [[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    qps[5] = (singular, qps[5][1], qps[5][2], qps[5][3])
    qps[6] = (qps[6][0], [float("nan"), 0.0, 0.0], qps[6][2], qps[6][3])
    qps[7] = (qps[7][0], [1e308, 1e308, 0.0], qps[7][2], qps[7][3])  # an overflowing sum
    qps[8] = ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [-0.5, 0.0, 0.0],
              [-1.0, -1.0, -1.0], [0.5, 1.0, 1.0])  # fmt: skip
    qps[9] = (qps[9][0], qps[9][1], [-np.inf, -np.inf, 0.0], [np.inf, 0.0, np.inf])
    for k in rng.choice(np.arange(10, len(qps)), 200, replace=False).tolist():
        lo = qps[k][2]
        qps[k] = (qps[k][0], qps[k][1], lo, [lo[0], *qps[k][3][1:]])  # a zero-width range
    P = np.stack([np.array(q[0]) for q in qps], axis=2)
    c, lb, ub = (np.array([q[i] for q in qps]).T for i in (1, 2, 3))
    original, slow = mod.solve_box_qp3, 0

    def counting(*args):  # type: ignore[no-untyped-def]
        nonlocal slow
        slow += 1
        return original(*args)

    mod.solve_box_qp3 = counting  # type: ignore[assignment]
    try:
        for skip in (False, True):
            got = mod.solve_box_qp3_batch(P, c, lb, ub, skip)
            for k, (Pk, ck, lk, uk) in enumerate(qps):
                p = (Pk[0][0], Pk[0][1], Pk[0][2], Pk[1][1], Pk[1][2], Pk[2][2])
                want = original(p, tuple(ck), tuple(lk), tuple(uk), skip)  # type: ignore[arg-type]
                ref = np.full(3, np.nan) if want is None else np.array(want)
                assert np.array_equal(_bits(got[:, k]), _bits(ref)), (k, skip, got[:, k], want)
    finally:
        mod.solve_box_qp3 = original  # type: ignore[assignment]
    assert slow < 0.4 * 2 * len(qps)  # skip_free sends the feasible free faces per column


def test_the_written_out_enumeration_is_the_general_one() -> None:
    """``box_qp3._enumerate`` (where the guesses end) against ``solve_box_qp_small`` without
    its guesses: the same tuple, bit for bit, or None, with and without the free face, on
    IK-like QPs, singular ones (a face's division by zero), infinite and pinned bounds and a
    degenerate QP (a bound met with a zero multiplier: two KKT faces)."""
    import struct

    from ikcompare.solvers.qp.box_qp3 import _enumerate

    qps = _qps(33, 3000)
    qps[0] = ([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [0.3, -0.2, 0.1],
              [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])  # fmt: skip
    qps[1] = ([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]], [0.0, 1.0, -3.0],
              [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])  # fmt: skip
    qps[2] = ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [-1.0, 0.5, 0.0],
              [-1.0, -1.0, 0.0], [1.0, 1.0, 0.0])  # fmt: skip
    qps[3] = (qps[3][0], qps[3][1], [-np.inf, 0.0, -np.inf], [np.inf, 0.0, 0.1])
    for i, (P, c, lb, ub) in enumerate(qps):
        p = (P[0][0], P[0][1], P[0][2], P[1][1], P[1][2], P[2][2])
        for skip in (False, True):
            want = solve_box_qp_small(P, c, lb, ub, skip, guess=False)
            got = _enumerate(p, tuple(c), tuple(lb), tuple(ub), skip)  # type: ignore[arg-type]
            assert (got is None) == (want is None), (i, skip)
            if want is not None:
                assert got is not None
                pack = [struct.pack("<3d", *v) for v in (got, want)]
                assert pack[0] == pack[1], (i, skip, got, want)
