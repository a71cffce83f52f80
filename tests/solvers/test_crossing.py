"""Limit crossings (``solvers/core/crossing.py``): the rule, and what it does to solves.

Success is judged against the closed form (the exact branches), never against another
solver; the three start loops (per target, the kernels', the batched engine's) must
agree bit for bit on the solves that cross.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.bench import bench_targets
from ikcompare.models import load_chain
from ikcompare.models.exceptions import SolverError
from ikcompare.solvers import closed_form
from ikcompare.solvers.batch import loop as batch_loop
from ikcompare.solvers.core.crossing import crossed, pick, pick_columns
from ikcompare.solvers.solver import make_solver
from tests.helpers import same_but_path

LO, HI = [-2.5, -2.5, -2.5], [2.5, 2.5, 2.5]


def test_pick_prefers_an_outward_pull_then_the_largest_and_never_undoes() -> None:
    ok = [True, True, True]
    # joint 0 on its upper bound pulled out (g > 0), joint 2 on its lower bound pulled in
    assert pick([2.5, 0.0, -2.5], [0.1, 5.0, 3.0], LO, HI, ok, 0) == (0, 1 << 1)
    # both pulled out: the larger |g|
    assert pick([2.5, 0.0, -2.5], [0.1, 5.0, -3.0], LO, HI, ok, 0) == (2, 1 << 4)
    # none pulled out: the larger |g| of those on a bound
    assert pick([2.5, 0.0, -2.5], [-0.1, 5.0, 3.0], LO, HI, ok, 0) == (2, 1 << 4)
    # joint 2 was crossed from its upper bound to its lower one: not back again
    assert pick([2.5, 0.0, -2.5], [0.1, 5.0, -3.0], LO, HI, ok, 1 << 5) == (0, 1 << 1)
    assert pick([0.0, 0.0, -2.5], [0.1, 5.0, -3.0], LO, HI, ok, 1 << 5) is None
    assert pick([0.0, 1.0, 2.0], [1.0, 1.0, 1.0], LO, HI, ok, 0) is None  # nothing on a bound
    assert pick([2.5, 0.0, 0.0], [1.0, 0.0, 0.0], LO, HI, [False, True, True], 0) is None
    assert crossed([2.5, 0.3, -2.5], 0, LO, HI) == [-2.5, 0.3, -2.5]
    assert crossed([2.5, 0.3, -2.5], 2, LO, HI) == [2.5, 0.3, 2.5]


def test_the_batched_pick_is_the_per_target_pick() -> None:
    rng = np.random.default_rng(1)
    m = 4000
    q = rng.uniform(-2.5, 2.5, (3, m))
    for j in range(3):  # many joints on a bound, some on both kinds
        q[j, rng.random(m) < 0.3] = 2.5
        q[j, rng.random(m) < 0.3] = -2.5
    g = rng.normal(size=(3, m))
    g[:, :50] = 0.0
    used = rng.integers(0, 64, m)
    ok = [True, False, True]
    joint, bits = pick_columns(q, g, LO, HI, ok, used)
    for i in range(m):
        want = pick(q[:, i].tolist(), g[:, i].tolist(), LO, HI, ok, int(used[i]))
        got = None if joint[i] < 0 else (int(joint[i]), int(bits[i]))
        assert got == want, i


def test_only_revolute_box_joints_narrower_than_a_turn_are_crossable() -> None:
    limited = make_solver(load_chain("rr_limited").build(), "dls")._limits
    assert limited.crossable == [False, True]  # q1 is a full circle (wrapped); q2 in [0.1, 2.6]
    assert make_solver(load_chain("rr").build(), "dls_box")._limits.crossable == [False, False]
    assert make_solver(load_chain("rp").build(), "dls")._limits.crossable[1] is False


def _legal_branch_q(model, target) -> list[np.ndarray]:
    sols = closed_form.solve(model, tuple(float(v) for v in target))
    return [r for b in sols.branches if b.within_limits for r in b.representatives]


@pytest.mark.parametrize("spec", ["dls", "lm", "gn", "qp"])
def test_crossings_reach_the_exact_branches_that_projection_misses(spec) -> None:
    """RRR ±2.5 pose targets from random legal starts: more successes, every one exact.

    Each success is one of the closed form's legal branches (to 1e-2 rad) with an FK error
    of at most 1e-6 (Pinocchio); the solves
    without crossings (``crossings=0``) miss at least 10 points of them.
    """
    chain = load_chain("rrr")
    model = chain.build()
    targets, q0 = bench_targets(chain, 200, 3, pose=True)
    with_cross = make_solver(model, spec)
    without = make_solver(model, f"{spec}[crossings=0]")
    wins = {"with": 0, "without": 0}
    crossed_solves = 0
    for t, q in zip(targets, q0, strict=True):
        legal = _legal_branch_q(model, t)
        for key, solver in (("with", with_cross), ("without", without)):
            res = solver.solve(t, q)
            if key == "without":
                assert "crossings" not in res.extras
            else:
                crossed_solves += int(res.extras.get("crossings", 0) > 0)
            if not res.claimed_success:
                continue
            near = min(np.abs(res.q - b).max() for b in legal)  # the nearest legal branch
            assert near <= 1e-2, (key, t, res.q)  # (near the stretched arm q moves most)
            fx, fy, fphi = model.fk(res.q)
            assert (
                max(math.hypot(fx - t[0], fy - t[1]), abs(math.remainder(fphi - t[2], 2 * math.pi)))
                <= 1e-6
            )
            wins[key] += 1
    assert crossed_solves > 20
    assert wins["with"] >= wins["without"] + 20, wins


CROSSING_CASES = [("rrr", "dls"), ("rrr", "qp"), ("rrr", "lm"), ("rr_limited", "gn"),
                  ("rrr", "dls_restarts")]  # fmt: skip


@pytest.mark.parametrize(("chain_name", "spec"), CROSSING_CASES)
def test_solves_that_cross_are_the_same_on_every_path(chain_name, spec, monkeypatch) -> None:
    """Kernel, general loop and batched engine: the same bits on the solves that cross."""
    from ikcompare.solvers.core.loop import run
    from ikcompare.solvers.core.problem import IKProblem
    from tests.solvers.test_batch import work

    chain = load_chain(chain_name)
    # reachable, limit-blocked and unreachable targets (RRR: poses), random and odd starts
    model, targets, q0 = work(chain, 160, seed=4, pose=chain.topology == "RRR")
    solver = make_solver(model, spec)
    assert solver.path == "kernel"  # the fast path, against the general loop below
    rows = []
    for i, (t, q) in enumerate(zip(targets, q0, strict=True)):
        fast = solver.solve(t, q)
        if "crossings" not in fast.extras:
            continue
        rows.append(i)
        ref = run(IKProblem(model, solver._limits, t, q, solver._kin), solver.method,
                  solver.config.loop, spec)  # fmt: skip
        assert (fast.status, fast.iterations, fast.restarts) == (
            ref.status, ref.iterations, ref.restarts,
        )  # fmt: skip
        assert same_but_path(fast, ref)
        assert np.array_equal(fast.q, ref.q) and fast.error == ref.error
    assert len(rows) >= 5, rows
    monkeypatch.setattr(batch_loop, "TAIL", -1)  # the engine alone
    monkeypatch.setattr(batch_loop, "LAST", -1)
    batch = solver.solve_batch(targets[rows], q0[rows], mode="batch")
    scalar = solver.solve_batch(targets[rows], q0[rows], mode="scalar")
    assert batch.status.tolist() == scalar.status.tolist()
    assert batch.iterations.tolist() == scalar.iterations.tolist()
    assert batch.restarts.tolist() == scalar.restarts.tolist()
    assert np.array_equal(batch.q, scalar.q) and np.array_equal(batch.error, scalar.error)


def test_crossings_share_the_budget_and_are_bounded() -> None:
    model = load_chain("rrr").build()
    targets, q0 = bench_targets(load_chain("rrr"), 60, 3, pose=True)
    solver = make_solver(model, "dls[crossings=2,budget=40]")
    for t, q in zip(targets, q0, strict=True):
        res = solver.solve(t, q)
        assert res.iterations <= 40 and res.extras.get("crossings", 0) <= 2
    for bad in ("dls[crossings=-1]", "dls[crossings=101]", "dls[crossings=1.5]"):
        with pytest.raises(SolverError, match="crossings"):
            make_solver(model, bad)
    assert math.isfinite(solver.solve(targets[0], q0[0]).error)
