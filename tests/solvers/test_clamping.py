"""The clamping loop: against a numpy reference, batched against per-target, and in a solve."""

from __future__ import annotations

import numpy as np
import pytest

from ikcompare.compare.verify import verify
from ikcompare.models import load_chain
from ikcompare.models.exceptions import SolverError
from ikcompare.solvers import closed_form
from ikcompare.solvers.core.clamping import clamp_step, clamp_step_batch
from ikcompare.solvers.methods.dls import DLSOptions, dls_step, dls_step_batch
from ikcompare.solvers.solver import make_solver

LAM2 = 0.01


def _reference(jac: np.ndarray, e: np.ndarray, lam2: float) -> np.ndarray:
    """The damped step Jᵀ (J Jᵀ + λ² I)⁻¹ e by numpy (an independent reference)."""
    return jac.T @ np.linalg.solve(jac @ jac.T + lam2 * np.eye(jac.shape[0]), e)


def _step(e: list[float], jac: list[list[float]]) -> list[float]:
    return dls_step(e, jac, LAM2)


def test_a_joint_pushed_out_of_its_limit_is_held_and_the_others_take_the_task() -> None:
    jac = np.array([[-0.9, -0.5, -0.2], [1.1, 0.6, 0.3]])
    e = np.array([-0.3, -0.4])
    free = _reference(jac, e, LAM2)
    assert free[1] > 0.0  # the unclamped step pushes joint 1 upwards
    q = [0.0, 1.0, 0.0]  # joint 1 on its upper limit
    got = clamp_step(_step, q, e.tolist(), jac.tolist(), [-2.0, -1.0, -2.0], [2.0, 1.0, 2.0],
                     [False, False, False])  # fmt: skip
    assert got[1] == 0.0
    rest = _reference(jac[:, [0, 2]], e, LAM2)
    assert np.allclose([got[0], got[2]], rest, rtol=0, atol=1e-12)


def test_a_joint_that_would_overshoot_moves_to_its_limit_and_the_rest_is_resolved() -> None:
    jac = np.array([[-0.9, -0.5, -0.2], [1.1, 0.6, 0.3]])
    e = np.array([-0.3, -0.4])
    free = _reference(jac, e, LAM2)
    hi1 = 0.5 * free[1]  # joint 1 may take half of its free step
    got = clamp_step(_step, [0.0, 0.0, 0.0], e.tolist(), jac.tolist(), [-2.0, -1.0, -2.0],
                     [2.0, hi1, 2.0], [False, False, False])  # fmt: skip
    assert got[1] == hi1
    rest = _reference(jac[:, [0, 2]], e - jac[:, 1] * hi1, LAM2)
    assert np.allclose([got[0], got[2]], rest, rtol=0, atol=1e-12)


def test_a_step_inside_the_box_and_full_circle_joints_are_left_as_they_are() -> None:
    jac = [[-0.9, -0.5, -0.2], [1.1, 0.6, 0.3]]
    e = [0.3, 0.4]
    plain = _step(e, jac)
    wide = clamp_step(_step, [0.0] * 3, e, jac, [-9.0] * 3, [9.0] * 3, [False] * 3)
    assert wide == plain  # the same bits: nothing clamped, nothing re-solved
    tight = clamp_step(_step, [0.0] * 3, e, jac, [-1e-9] * 3, [1e-9] * 3, [True] * 3)
    assert tight == plain  # full-circle joints wrap; they are never clamped


def test_every_joint_clamped_ends_the_loop_on_the_limits() -> None:
    jac = [[-0.9, -0.5, -0.2], [1.1, 0.6, 0.3]]
    e = [3.0, 4.0]
    got = clamp_step(_step, [0.0] * 3, e, jac, [-1e-3] * 3, [1e-3] * 3, [False] * 3)
    assert all(abs(v) == 1e-3 for v in got)


def test_the_batched_loop_is_the_per_target_loop_bit_for_bit() -> None:
    """Random rows on and near their limits, two and three task rows, and singular ones."""
    rng = np.random.default_rng(7)
    for rows in (2, 3):
        m, n = 400, 3
        jac = rng.normal(size=(rows, n, m))
        jac[:, 2, :40] = 0.0  # a zero column: a singular system for the undamped rows
        e = rng.normal(size=(rows, m))
        lo = np.array([-1.0, -0.5, -2.0])[:, None]
        hi = np.array([1.0, 0.5, 2.0])[:, None]
        q = rng.uniform(-1.2, 1.2, size=(n, m))
        q = np.clip(q, lo, hi)
        q[1, :100] = hi[1, 0]  # on a limit
        lam2 = np.where(np.arange(m) < 20, 0.0, rng.uniform(1e-4, 0.1, m))
        box = np.array([True, True, False]) if rows == 2 else np.ones(n, dtype=bool)
        with np.errstate(all="ignore"):  # the undamped rows of a zero column: NaN steps
            got = clamp_step_batch(dls_step_batch, q, e, jac, lam2, lo, hi, box)
        clamped_rows = 0
        for i in range(m):
            jac_i = jac[:, :, i].tolist()
            want = clamp_step(
                lambda e_, j_, w=float(lam2[i]): dls_step(e_, j_, w),
                q[:, i].tolist(), e[:, i].tolist(), jac_i, lo[:, 0].tolist(), hi[:, 0].tolist(),
                (~box).tolist(),
            )  # fmt: skip
            assert np.array_equal(got[:, i], want, equal_nan=True), (rows, i)
            clamped_rows += want != dls_step(e[:, i].tolist(), jac_i, float(lam2[i]))
        assert clamped_rows > m // 4  # the loop was exercised, not only its first step


def test_clamping_needs_a_damped_step() -> None:
    with pytest.raises(SolverError, match="damping = 'none'"):
        DLSOptions(limits="clamp", damping="none")


def test_clamped_dls_does_not_creep_along_a_limit_where_projected_dls_does() -> None:
    """RRR position targets reachable within the limits, from random legal starts, judged
    by Pinocchio's FK, the limits and the closed form (a legal member of the family): the
    projected step creeps along a limit (hundreds of iterations) where the clamping loop
    does not, and the clamping loop succeeds at least as often."""
    chain = load_chain("rrr")
    model = chain.build()
    rng = np.random.default_rng(11)
    lo, hi = chain.lower, chain.upper
    q_star = lo + rng.random((300, 3)) * (hi - lo)
    targets = model.fk_many(q_star)[:, :2]
    q0 = lo + rng.random((300, 3)) * (hi - lo)
    outcome = {}
    for spec in ("dls[max_iterations=1000]", "dls_clamp[max_iterations=1000]"):
        solver = make_solver(model, spec)
        results = [solver.solve(t, q) for t, q in zip(targets, q0, strict=True)]
        iterations = np.array([r.iterations for r in results])
        wins = []
        for t, q, r in zip(targets, q0, results, strict=True):
            v = verify(model, closed_form.solve(model, t), r, t, q)
            assert v.within_limits and not v.false_success
            wins.append(v.success and v.on_legal_family)  # a legal member of the exact family
        outcome[spec] = (int((iterations > 100).sum()), float(np.mean(wins)))
    creep, projected = outcome["dls[max_iterations=1000]"]
    no_creep, clamped = outcome["dls_clamp[max_iterations=1000]"]
    assert creep >= 15 and no_creep == 0
    assert clamped >= projected and clamped > 0.95
