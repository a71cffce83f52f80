"""The batched engine against the per-target path, and its parts against independent references."""

from __future__ import annotations

import math

import numpy as np
import pytest
import qpsolvers

from ikcompare.models import load_chain, make_chain
from ikcompare.models.exceptions import SolverError, TargetError
from ikcompare.solvers import closed_form
from ikcompare.solvers.batch import loop as batch_loop
from ikcompare.solvers.config.presets import PRESETS
from ikcompare.solvers.core.kinematics import PlanarKinematics
from ikcompare.solvers.qp.box_qp import solve_box_qp, solve_box_qp_small
from ikcompare.solvers.solver import make_solver
from tests.helpers import quiet_robot, same_but_path

#: Every preset that runs batched (from the registry: a new one is tested by default), and
#: option variants of the loop and methods.
_RR = load_chain("rr").build()
BATCHED = [p for p in PRESETS if not make_solver(_RR, p).batch_reason] + [
    "dls[secondary=initial]",
    "dls[step_max=0.2,stall_window=5]",
    "dls_restarts[restarts=3,budget=40]",
    "lm[rule=levenberg,mu_up=3]",
    "lm[restarts=3,budget=60,limits=ignore]",
    "lm[limits=clamp,rule=chan]",
    "dls_clamp[damping=sigma,step_max=0.3]",
    "qp[shortcut=false]",
    "qp[damping=sigma,step_max=0.3]",
]


def work(chain, n, seed, pose=False):
    """Seeded targets and starts.

    Targets: a quarter reachable within limits (FK of legal q), a quarter scaled towards
    the base or beyond (often limit-blocked), a quarter out of reach (1.05 to 1.6 ×
    the reach), a quarter uniform over the disc of radius 1.3 × reach; starts random
    legal, q = 0 and near-singular (the stretched arm plus 1e-4 rad).
    """
    model = chain.build()
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(chain.lower, -4.0), np.minimum(chain.upper, 4.0)
    qs = lo + rng.random((n, chain.n)) * (hi - lo)
    targets = np.array([model.fk(q) for q in qs])
    k = n // 4
    targets[k : 2 * k, :2] *= rng.uniform(0.0, 1.4, (k, 1))
    angle = rng.uniform(-math.pi, math.pi, 2 * k)
    radius = np.r_[rng.uniform(1.05, 1.6, k), 1.3 * np.sqrt(rng.random(k))] * chain.reach
    targets[2 * k : 4 * k, 0] = radius * np.cos(angle)
    targets[2 * k : 4 * k, 1] = radius * np.sin(angle)
    if not pose:
        targets = targets[:, :2]
    q0 = lo + rng.random((n, chain.n)) * (hi - lo)
    q0[n // 2 : n // 2 + n // 8] = 0.0
    q0[: n // 8] = np.clip(1e-4 * rng.standard_normal((n // 8, chain.n)), chain.lower, chain.upper)
    return model, targets, q0


CHAINS = [
    ("rr_limited", False),
    ("rr", False),
    ("rp", False),
    ("rrr", False),
    ("rrr", True),
    ("ur5", False),
    ("ur5_limited", False),
    ("double_pendulum_simple", False),
]


#: Every spec on every chain and target kind: a null-space objective (``dls_midrange``,
#: ``dls[secondary=initial]``) acts on RRR positions; on the other tasks, which have no
#: null space, both paths take the plain step.
CASES = [(c, p, s) for c, p in CHAINS for s in BATCHED]


@pytest.mark.parametrize(("chain_name", "pose", "spec"), CASES)
def test_batched_and_per_target_paths_agree(chain_name, pose, spec, monkeypatch) -> None:
    """Row i of a batch is ``solve(i)``: the same status, iterations, restarts and q, bit for bit.

    Both paths compute with the same arithmetic in the same order (``small_linalg``),
    so even iterations that amplify rounding (an unreachable target, a near-singular
    start, an undamped step) agree; on reachable, limit-blocked and unreachable targets,
    from random, zero and near-singular starts, and for a batch of one row.
    """
    chain = (
        quiet_robot(chain_name)
        if chain_name.startswith(("ur5", "double"))
        else load_chain(chain_name)
    )
    model, targets, q0 = work(chain, 160, seed=5, pose=pose)
    solver = make_solver(model, spec)
    monkeypatch.setattr(batch_loop, "TAIL", -1)  # the engine alone: no row leaves for the tail
    monkeypatch.setattr(batch_loop, "LAST", -1)
    batch = solver.solve_batch(targets, q0, mode="batch")
    scalar = solver.solve_batch(targets, q0, mode="scalar")
    assert batch.mode == "batch" and scalar.mode == "scalar"
    assert batch.status.tolist() == scalar.status.tolist()
    assert batch.claimed_success.tolist() == scalar.claimed_success.tolist()
    assert batch.restarts.tolist() == scalar.restarts.tolist()
    assert batch.iterations.tolist() == scalar.iterations.tolist()
    assert np.abs(batch.q - scalar.q).max(initial=0.0) <= 1e-12
    assert np.array_equal(batch.error, scalar.error)
    for i in (0, 50, 100, 159):  # a batch of one row
        one = solver.solve_batch(targets[i : i + 1], q0[i : i + 1], mode="batch")
        assert one.status[0] == scalar.status[i] and np.array_equal(one.q[0], scalar.q[i])
    classes = {closed_form.solve(model, t).target_class for t in targets}
    assert "feasible" in classes and classes & {"unreachable", "limit_blocked"}


@pytest.mark.parametrize("columns", [{}, {2: 10**9, 3: 10**9}], ids=["wide", "column_by_column"])
@pytest.mark.parametrize(
    ("chain_name", "pose", "spec"),
    [
        ("rrr", False, "qp"),
        ("rrr", True, "qp"),
        ("rrr", False, "qp[shortcut=false]"),
        ("rrr", True, "qp_box"),
        ("rr_limited", False, "qp"),
        ("rr_limited", False, "qp[shortcut=false]"),
        ("rr", False, "qp_box"),
    ],
)
def test_batched_qp_agrees_on_every_box_qp_path(
    columns, chain_name, pose, spec, monkeypatch
) -> None:
    """The batch's box QPs solved column by column (the per-target arithmetic, up to
    ``COLUMNS``), or wider: three joints' by the vectorised guesses (``box_qp3_batch``), two
    joints' by the enumeration (every face at once); each gives the per-target rows."""
    import ikcompare.solvers.methods.qp as qp_method

    calls = {"columns": 0, "guessed": 0, "enumerated": 0}
    originals = {
        "columns": ("solve_box_qp_columns", qp_method.solve_box_qp_columns),
        "guessed": ("solve_box_qp3_batch", qp_method.solve_box_qp3_batch),
        "enumerated": ("solve_box_qp", qp_method.solve_box_qp),
    }

    def count(name, fn):  # type: ignore[no-untyped-def]
        def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
            calls[name] += 1
            return fn(*args, **kwargs)

        return counted

    monkeypatch.setattr(qp_method, "COLUMNS", columns)
    for name, (attr, fn) in originals.items():
        monkeypatch.setattr(qp_method, attr, count(name, fn))
    monkeypatch.setattr(batch_loop, "TAIL", -1)
    monkeypatch.setattr(batch_loop, "LAST", -1)
    model, targets, q0 = work(load_chain(chain_name), 120, seed=11, pose=pose)
    solver = make_solver(model, spec)
    batch = solver.solve_batch(targets, q0, mode="batch")
    scalar = solver.solve_batch(targets, q0, mode="scalar")
    path = "columns" if columns else "guessed" if chain_name == "rrr" else "enumerated"
    assert calls[path] > 0 and sum(calls.values()) == calls[path], calls
    assert batch.status.tolist() == scalar.status.tolist()
    assert batch.iterations.tolist() == scalar.iterations.tolist()
    assert np.array_equal(batch.q, scalar.q) and np.array_equal(batch.error, scalar.error)


def spy_tail(solver, monkeypatch):  # type: ignore[no-untyped-def]
    """Count what ``solver``'s batches hand to its per-target side: whole rows (and how many
    of them after their first start) and rows whose start it finishes."""
    seen = {"rows": 0, "later": 0, "finished": 0, "resumed": 0, "midway": 0, "late": 0}

    def spied(per):  # type: ignore[no-untyped-def]
        def rows(t, q, given):  # type: ignore[no-untyped-def]
            seen["rows"] += len(t)
            seen["later"] += int((~given.first).sum())
            return per.rows(t, q, given)

        def finish(t, q, caps, it, history, mu):  # type: ignore[no-untyped-def]
            seen["finished"] += len(t)
            seen["midway"] += len(t) if it > 0 else 0  # taken up at the iterate reached
            seen["late"] += len(t) if it > history.shape[1] else 0  # past the stall window
            return per.start(t, q, caps, it, history, mu)

        return batch_loop.PerTarget(rows, finish if per.start is not None else None)

    if solver._resume is not None:
        resume = solver._resume

        def counted(*args):  # type: ignore[no-untyped-def]
            seen["resumed"] += 1
            return resume(*args)

        monkeypatch.setattr(solver, "_resume", counted)
    for name in ("_per_target", "_per_target_general"):  # the kernel's targets, and the rest
        monkeypatch.setattr(solver, name, spied(getattr(solver, name)))
    return seen


def assert_rows_equal(batch, scalar) -> None:  # type: ignore[no-untyped-def]
    assert batch.status.tolist() == scalar.status.tolist()
    assert batch.iterations.tolist() == scalar.iterations.tolist()
    assert batch.restarts.tolist() == scalar.restarts.tolist()
    assert np.array_equal(batch.q, scalar.q) and np.array_equal(batch.error, scalar.error)


@pytest.mark.parametrize(
    ("chain_name", "spec", "path"),
    [
        ("rr_limited", "dls", "kernel"),
        ("rr_limited", "dls_restarts", "kernel"),
        ("rrr", "lm", "kernel"),
        ("rrr", "qp", "kernel"),
        ("rrr", "dls_midrange", "kernel"),
        ("rrr", "dls[secondary=initial,restarts=3]", "general"),
    ],
)
def test_the_tail_hands_the_last_rows_to_the_per_target_solver(
    chain_name, spec, path, monkeypatch
) -> None:
    """With the tail on, a start's last rows are finished per target (the kernels' own start,
    taken up at the iterate the block had reached, with its stall history and LM's μ), or on
    the general path leave the block whole; no row changes."""
    model, targets, q0 = work(load_chain(chain_name), 160, seed=7)
    solver = make_solver(model, spec)
    assert solver.path == path
    seen = spy_tail(solver, monkeypatch)
    batch = solver.solve_batch(targets, q0, mode="batch")
    scalar = solver.solve_batch(targets, q0, mode="scalar")
    if path == "kernel":
        assert 0 < seen["finished"] and seen["rows"] < len(targets)
        assert seen["late"] > 0
    else:
        assert seen["finished"] == 0 and 0 < seen["rows"] < len(targets)
        assert seen["resumed"] == 0
    assert_rows_equal(batch, scalar)


@pytest.mark.parametrize(
    ("chain_name", "pose"),
    [("rr_limited", False), ("rp", False), ("rrr", False), ("rrr", True), ("ur5", True)],
)
@pytest.mark.parametrize(
    "spec",
    ["dls", "gn", "lm", "lm[rule=levenberg,mu_up=3]", "qp", "dls_clamp", "dls_sigma",
     "dls[step_max=0.2,stall_window=5]", "qp[shortcut=false]"],
)  # fmt: skip
def test_rows_taken_up_midway_by_the_tail_are_the_per_target_rows(
    chain_name, pose, spec, monkeypatch
) -> None:
    """A large tail hands many rows to the kernel midway through a start (LM with its μ):
    every row still equals its per-target solve, bit for bit."""
    monkeypatch.setattr(batch_loop, "TAIL", 100)
    chain = quiet_robot(chain_name) if chain_name == "ur5" else load_chain(chain_name)
    model, targets, q0 = work(chain, 160, seed=17, pose=pose)
    solver = make_solver(model, spec)
    seen = spy_tail(solver, monkeypatch)
    batch = solver.solve_batch(targets, q0, mode="batch")
    scalar = solver.solve_batch(targets, q0, mode="scalar")
    if solver.path_for(targets.shape[1]) == "kernel":
        assert seen["midway"] > 0
    else:  # sigma damping of a pose: the general loop, whose rows leave the block whole
        assert seen["finished"] == 0 and seen["rows"] > 0
    assert_rows_equal(batch, scalar)


@pytest.mark.parametrize(
    ("chain_name", "pose", "spec"),
    [
        ("rr_limited", False, "dls_restarts"),
        ("rr_limited", False, "dls_restarts[restarts=4,budget=150]"),
        ("rr_limited", False, "qp[restarts=3]"),
        ("rrr", False, "dls_restarts"),
        ("rrr", True, "lm[restarts=3,budget=200]"),
    ],
)
def test_the_tail_takes_up_a_row_at_the_start_it_was_in(
    chain_name, pose, spec, monkeypatch
) -> None:
    """The block's last rows of a multi-start solve leave it at the start they are at, and the
    kernel's ``resume`` takes each up there, not from its guess again; the rows do not change.

    A large tail makes rows leave at many points of a solve (after crossings, restarts,
    with a budget running out).
    """
    monkeypatch.setattr(batch_loop, "TAIL", 150)
    model, targets, q0 = work(load_chain(chain_name), 200, seed=13, pose=pose)
    solver = make_solver(model, spec)
    assert solver.path == "kernel"
    seen = spy_tail(solver, monkeypatch)
    batch = solver.solve_batch(targets, q0, mode="batch")
    scalar = solver.solve_batch(targets, q0, mode="scalar")
    assert seen["later"] > 0 and seen["resumed"] == seen["later"]
    assert_rows_equal(batch, scalar)


def test_batched_results_verify_with_pinocchio_and_respect_limits() -> None:
    chain = load_chain("rr_limited")
    model, targets, q0 = work(chain, 300, seed=9)
    res = make_solver(model, "qp").solve_batch(targets, q0)
    assert res.mode == "batch"
    assert res.max_limit_violation.max() <= 1e-12
    for i in np.nonzero(res.claimed_success)[0]:
        x, y, _ = model.fk(res.q[i])
        assert math.hypot(x - targets[i, 0], y - targets[i, 1]) <= 1e-6


def test_batch_row_equals_a_single_solve() -> None:
    chain = load_chain("rrr")
    model, targets, q0 = work(chain, 30, seed=2)
    solver = make_solver(model, "dls_restarts")
    batch = solver.solve_batch(targets, q0)
    for i in (0, 7, 29):
        one = solver.solve(targets[i], q0[i])
        row = batch.result(i)
        assert row.status == one.status and row.iterations == one.iterations
        assert np.allclose(row.q, one.q, atol=1e-7)


def test_unbatchable_configs_fall_back_or_refuse() -> None:
    model = load_chain("rr_limited").build()
    targets, q0 = np.array([[1.0, 0.5]]), np.zeros(2)
    for spec in ("qp[backend=osqp]", "dls[time_limit_ms=50]", "dls[trace=true]"):
        solver = make_solver(model, spec)
        assert solver.solve_batch(targets, q0).mode == "scalar"
        with pytest.raises(SolverError, match="cannot run batched"):
            solver.solve_batch(targets, q0, mode="batch")


@pytest.mark.parametrize(
    ("targets", "q0", "match"),
    [
        ([[1.0, float("nan")]], [0.0, 0.0], "target 0 y"),
        ([[1.0, 0.0, 0.0, 1.0]], [0.0, 0.0], "shape"),
        ([[1.0, 0.0]], [0.0, 0.0, 0.0], "q0 has shape"),
        ([[1.0, 0.0]], [[0.0, float("inf")]], "q0 must be finite"),
        ("abc", [0.0, 0.0], "targets"),
    ],
)
def test_bad_batch_input_is_a_project_error(targets, q0, match) -> None:
    solver = make_solver(load_chain("rr").build(), "dls")
    with pytest.raises((TargetError, SolverError), match=match):
        solver.solve_batch(targets, q0)


def test_planar_kinematics_match_pinocchio_on_every_robot() -> None:
    for chain in (
        load_chain("rp"),
        load_chain("rrr"),
        quiet_robot("ur5"),
        quiet_robot("double_pendulum_simple"),
    ):
        model = chain.build()
        kin = PlanarKinematics(model)
        rng = np.random.default_rng(0)
        qs = rng.uniform(-3.0, 3.0, (50, chain.n))
        fk, jac = kin.fk_jacobian(qs)
        for i, q in enumerate(qs):
            ref, ref_jac = model.fk_jacobian(q)
            assert np.allclose(fk[i, :2], ref[:2], atol=1e-12)
            assert abs(math.remainder(fk[i, 2] - ref[2], 2 * math.pi)) < 1e-12
            assert np.allclose(jac[i], ref_jac, atol=1e-12)


def test_planar_kinematics_refuse_a_model_they_do_not_describe() -> None:
    model = make_chain("a", "RR", [1.0, 0.5], [(-3.0, 3.0)] * 2).build()
    model.chain = make_chain("b", "RR", [1.0, 0.6], [(-3.0, 3.0)] * 2)  # lengths disagree
    with pytest.raises(SolverError, match="disagree with Pinocchio"):
        PlanarKinematics(model)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_exact_box_qp_matches_daqp(n) -> None:
    """Random SPD box QPs, some bounds infinite or at zero: both exact solvers against DAQP."""
    rng = np.random.default_rng(n)
    m = 400
    a = rng.normal(size=(m, n, n))
    P = a @ a.transpose(0, 2, 1) + 1e-3 * np.eye(n)
    c = rng.normal(size=(m, n)) * 3.0
    lb, ub = -rng.random((m, n)), rng.random((m, n))
    lb[:40, 0], ub[:40, 0] = -np.inf, np.inf
    lb[40:80, -1] = 0.0
    x = solve_box_qp(np.moveaxis(P, 0, -1), c.T, lb.T, ub.T).T
    for i in range(m):
        ref = qpsolvers.solve_qp(P[i], c[i], lb=lb[i], ub=ub[i], solver="daqp")
        small = solve_box_qp_small(P[i].tolist(), c[i].tolist(), lb[i].tolist(), ub[i].tolist())
        assert np.allclose(x[i], ref, atol=1e-9), i
        assert np.allclose(small, ref, atol=1e-9), i
        assert np.all(x[i] >= lb[i]) and np.all(x[i] <= ub[i])


@pytest.mark.parametrize("n", [2, 3])
def test_guessed_faces_return_the_enumerations_bits(n) -> None:
    """The per-target box QP's two guessed faces change no answer: 3000 random QPs, IK-like.

    The guess ends most QPs (checked: the test sees it work), the answer has the
    bits of the face enumeration (``guess=False``) and of the batched solver.
    """
    rng = np.random.default_rng(30 + n)
    m = 3000
    jac = rng.normal(size=(m, 3, n))
    P = jac.transpose(0, 2, 1) @ jac + rng.uniform(1e-4, 1e-1, (m, 1, 1)) * np.eye(n)
    c = -(jac.transpose(0, 2, 1) @ rng.normal(size=(m, 3, 1)))[..., 0]
    lb, ub = -rng.uniform(0.0, 0.4, (m, n)), rng.uniform(0.0, 0.4, (m, n))
    lb[:100, 0], ub[:100, 0] = -np.inf, np.inf
    batched = solve_box_qp(np.moveaxis(P, 0, -1), c.T, lb.T, ub.T, skip_free=True).T
    from ikcompare.solvers.qp import box_qp

    ended = 0
    for i in range(m):
        args = (P[i].tolist(), c[i].tolist(), lb[i].tolist(), ub[i].tolist())
        for skip in (False, True):
            got = solve_box_qp_small(*args, skip_free=skip)
            assert got == solve_box_qp_small(*args, skip_free=skip, guess=False), (i, skip)
        assert np.array_equal(got, batched[i]), i
        slack, gtol = box_qp._scales_small(args[1], args[2], args[3])
        ended += box_qp._guess_small(*args, slack, gtol, True) is not None
    assert ended > 0.5 * m


KERNEL_SPECS = [
    "dls",
    "dls_fixed",
    "dls_restarts",
    "dls_nolimits",
    "dls_box",
    "dls[step_max=0.2]",
    "dls_restarts[restarts=4,budget=30]",
    "dls[stall_window=0,max_iterations=40]",
    "lm",
    "lm_chan",
    "lm[rule=levenberg,mu_up=3,mu_down=0.5]",
    "lm[restarts=3,budget=40,step_max=0.3]",
    "lm[limits=ignore]",
    "gn",
    "gn[restarts=2]",
    "qp",
    "qp_box",
    "qp[shortcut=false]",
    "qp[damping=fixed]",
    "qp[step_max=0.2]",
    "qp[restarts=3,budget=60]",
    "dls_clamp",
    "dls_clamp[step_max=0.2,damping=fixed]",
    "dls_clamp[restarts=3,budget=40,wrap_full_circle=false]",
    "lm[limits=clamp]",
    "lm[limits=clamp,rule=chan,step_max=0.3]",
]


#: The two-joint kernel also covers sigma damping (σ_min² in closed form for two task rows).
TWO_JOINT_SPECS = [
    *KERNEL_SPECS,
    "dls_sigma",
    "dls[damping=sigma,sigma_threshold=0.4,damping_value=0.2]",
    "qp[damping=sigma]",
    "qp[damping=sigma,sigma_threshold=0.4,step_max=0.3,restarts=2]",
    "dls_clamp[damping=sigma]",
    # a null-space objective moves no two-joint task: the plain loop, the general loop's bits
    "dls_midrange",
    "dls[secondary=initial,secondary_gain=0.5]",
    "dls_clamp[secondary=mid_range,restarts=2]",
]


@pytest.mark.parametrize(
    "chain_name", ["rr_limited", "rr", "rp", "rp_limited", "double_pendulum_simple", "asr_twodof"]
)
@pytest.mark.parametrize("spec", TWO_JOINT_SPECS)
def test_two_joint_kernel_equals_the_general_loop(chain_name, spec) -> None:
    """The written-out RR and RP kernel against the general loop: the same bits (status,
    q, error). ``rp_limited``: the RP arm with its revolute joint limited (no full circle)
    and its lengths not zero."""
    if chain_name == "rp_limited":
        chain = load_chain("rp", limits=[(-2.0, 2.5), (0.2, 1.5)]).with_lengths([0.3, 0.5])
    elif chain_name.startswith("r"):
        chain = load_chain(chain_name)
    else:
        chain = quiet_robot(chain_name)
    model, targets, q0 = work(chain, 80, seed=3)
    solver = make_solver(model, spec)
    assert solver._kernel is not None  # the fast path is the one under test
    _assert_kernel_is_the_general_loop(model, solver, spec, targets, q0)


def _assert_kernel_is_the_general_loop(model, solver, spec, targets, q0) -> None:
    """Every solve of ``solver`` (its kernel) against the general loop: the same bits, and
    each result names the path that ran it (the one ``path_for`` gives)."""
    from ikcompare.solvers.core.loop import run
    from ikcompare.solvers.core.problem import IKProblem

    for t, q in zip(targets, q0, strict=True):
        fast = solver.solve(t, q)
        problem = IKProblem(model, solver._limits, t, q, solver._kin)
        ref = run(problem, solver.method, solver.config.loop, spec)
        assert (fast.status, fast.iterations, fast.restarts) == (
            ref.status, ref.iterations, ref.restarts,
        )  # fmt: skip
        assert fast.claimed_success == ref.claimed_success
        assert np.array_equal(fast.q, ref.q) and fast.error == ref.error
        assert fast.max_limit_violation == ref.max_limit_violation
        path = solver.path_for(len(t))
        assert same_but_path(fast, ref, path)  # a QP's backend and failed QPs, as the loop records


THREE_JOINT_SPECS = [*KERNEL_SPECS, "dls[damping=fixed,damping_value=0.2]"]
#: sigma damping: σ_min² in closed form for two task rows, by Jacobi rotations for three.
SIGMA_SPECS = [
    "dls_sigma",
    "dls[damping=sigma,sigma_threshold=0.4,damping_value=0.2]",
    "qp[damping=sigma]",
    "qp[damping=sigma,sigma_threshold=0.4,step_max=0.3,restarts=2]",
    "dls_clamp[damping=sigma]",
]


def _random_rrr(seed: int):
    """An RRR chain with seeded lengths and limits (a full-circle joint on even seeds)."""
    rng = np.random.default_rng(seed)
    lengths = (0.2 + rng.random(3)).tolist()
    half = rng.uniform(0.5, 3.0, 3)
    limits = [(-h, h) for h in half.tolist()]
    if seed % 2 == 0:
        limits[0] = (-math.pi, math.pi)
    return load_chain("rrr", limits=limits).with_lengths(lengths)


@pytest.mark.parametrize("chain_name", ["rrr", "ur5", "random_1", "random_2"])
@pytest.mark.parametrize("pose", [False, True], ids=["position", "pose"])
@pytest.mark.parametrize("spec", THREE_JOINT_SPECS)
def test_three_joint_kernel_equals_the_general_loop(chain_name, pose, spec) -> None:
    """The written-out RRR kernel against the general loop, on position and pose targets:
    the same status, iterations, restarts and claim, and q and error to the bit."""
    if chain_name.startswith("random"):
        chain = _random_rrr(int(chain_name[-1]))
    else:
        chain = load_chain(chain_name) if chain_name == "rrr" else quiet_robot(chain_name)
    model, targets, q0 = work(chain, 60, seed=5, pose=pose)
    solver = make_solver(model, spec)
    assert solver._kernel is not None and solver.path == "kernel"
    _assert_kernel_is_the_general_loop(model, solver, spec, targets, q0)


@pytest.mark.parametrize(
    ("chain_name", "spec", "taken"),
    [
        ("rrr", "dls", (True, True)),
        ("rrr", "lm[step_max=0.3]", (True, True)),
        ("rrr", "qp[shortcut=false]", (True, True)),
        ("random_1", "gn", (True, True)),
        ("rrr", "dls_clamp", (True, True)),
        ("random_1", "lm[limits=clamp]", (True, True)),
        ("rrr", "dls_midrange", (True, True)),  # the pull on positions; a pose has none
        ("rrr", "dls[secondary=initial]", (False, True)),  # its pull: the general loop
        ("random_1", "dls_clamp[secondary=mid_range]", (False, True)),
        ("random_2", "dls", (False, False)),  # a full-circle joint
        ("ur5", "dls", (False, False)),  # joint signs of -1
        ("rrr", "dls_sigma", (True, True)),  # sigma's σ_min²: closed form, Jacobi on poses
        ("rrr", "lm[limits=ignore]", (True, True)),
        ("random_1", "dls_nolimits", (True, True)),
    ],
)
def test_plain_bounded_joints_take_the_plain_loops(chain_name, spec, taken, monkeypatch) -> None:
    """``_start_pose`` and ``_start_position`` run exactly where they apply, each on its
    target kind (so the property tests above pin them and the general ``_start`` both)."""
    from ikcompare.solvers.methods import three_joint_kernel

    calls: list[str] = []
    for name in ("_start_pose", "_start_position"):
        original = getattr(three_joint_kernel, name)

        def counted(*args, _name=name, _original=original):
            calls.append(_name)
            return _original(*args)

        monkeypatch.setattr(three_joint_kernel, name, counted)
    if chain_name.startswith("random"):
        chain = _random_rrr(int(chain_name[-1]))
    else:
        chain = load_chain(chain_name) if chain_name == "rrr" else quiet_robot(chain_name)
    for pose, loop, expected in ((False, "_start_position", taken[0]),
                                 (True, "_start_pose", taken[1])):  # fmt: skip
        model, targets, q0 = work(chain, 5, seed=5, pose=pose)
        solver = make_solver(model, spec)
        assert solver.path_for(targets.shape[1]) == "kernel" or not expected
        for t, q in zip(targets, q0, strict=True):
            solver.solve(t, q)
        assert set(calls) == ({loop} if expected else set()), pose
        calls.clear()


@pytest.mark.parametrize(
    "spec",
    ["dls[time_limit_ms=50]", "dls[kinematics=pinocchio]", "qp[backend=osqp,defaults=true]"],
)  # fmt: skip
def test_options_the_three_joint_kernel_does_not_cover_run_the_general_path(spec) -> None:
    solver = make_solver(load_chain("rrr").build(), spec)
    assert solver.path == "general" and solver.path_for(3) == "general"
    res = solver.solve([1.2, 0.4], [0.1, 0.2, 0.3])
    assert res.status == "converged"


#: The mid-range null-space pull: the three-joint kernel takes both target kinds (a pose
#: is not redundant: the plain loop), on positions with the pull written out.
MID_RANGE_SPECS = [
    "dls_midrange",
    "dls[secondary=mid_range,secondary_gain=0.5,step_max=0.3]",
    "dls_midrange[damping=fixed,restarts=2,budget=300]",
    "dls_midrange[damping=sigma]",
]


#: A pull the kernel does not write out on positions (``initial``'s reference is each solve's
#: q0; the pull under ``clamp``): the kernel takes pose targets only, where none acts.
POSE_ONLY_SPECS = [
    "dls[secondary=initial]",
    "dls[secondary=initial,secondary_gain=0.5,restarts=2,budget=300]",
    "dls_clamp[secondary=mid_range]",
    "dls_clamp[secondary=initial,step_max=0.3]",
]


@pytest.mark.parametrize("chain_name", ["rrr", "random_1", "random_2", "ur5"])
@pytest.mark.parametrize("spec", SIGMA_SPECS + MID_RANGE_SPECS + POSE_ONLY_SPECS)
def test_three_joint_kernel_takes_each_target_kind_it_writes_out(chain_name, spec) -> None:
    """sigma damping and the mid-range pull: the kernel on both kinds (a pose's σ_min² by
    Jacobi rotations, as the general loop's; a pose leaves no null space); ``initial`` and
    a clamped pull: the kernel on poses only. Wherever it runs, the general loop's bits;
    batched rows of both kinds equal the per-target solves."""
    if chain_name.startswith("random"):
        chain = _random_rrr(int(chain_name[-1]))
    else:  # ur5: joint signs of -1, so the general kernel loop with its angle row
        chain = load_chain(chain_name) if chain_name == "rrr" else quiet_robot(chain_name)
    for pose in (False, True):
        model, targets, q0 = work(chain, 60, seed=9, pose=pose)
        solver = make_solver(model, spec)
        kernel = pose or spec not in POSE_ONLY_SPECS
        assert solver.path_for(3 if pose else 2) == ("kernel" if kernel else "general")
        _assert_kernel_is_the_general_loop(model, solver, spec, targets, q0)
        batch = solver.solve_batch(targets, q0, mode="batch")
        assert_rows_equal(batch, solver.solve_batch(targets, q0, mode="scalar"))


def test_a_zero_dimensional_array_is_refused_with_a_target_error() -> None:
    for chain, q0 in (("rr", [0.0, 0.0]), ("rrr", [0.0, 0.0, 0.0])):
        solver = make_solver(load_chain(chain).build(), "dls")
        with pytest.raises(TargetError):
            solver.solve(np.array(1.0), q0)
        with pytest.raises(TargetError):
            solver.solve(np.array([[1.0, 0.2]]), q0)


def test_a_string_target_is_refused() -> None:
    solver = make_solver(load_chain("rr").build(), "dls")
    with pytest.raises(TargetError, match="is a string"):
        solver.solve("12", [0.0, 0.0])


@pytest.mark.parametrize(
    ("chain_name", "pose"),
    [("rr_limited", False), ("rrr", False), ("rrr", True), ("random_2", True)],
)
@pytest.mark.parametrize(
    "spec", ["qp[backend=osqp]", "qp[backend=daqp]", "qp_osqp", "qp_qpsolvers[backend=daqp]"]
)
def test_kernels_with_an_external_qp_backend_equal_the_general_loop(chain_name, pose, spec) -> None:
    """QP IK with OSQP, DAQP or qpsolvers runs in the kernels, the backend called on
    ``build_qp``'s QP: the same bits as the general loop. A warm-started backend keeps
    state between solves, so the general loop runs on a second solver of the same spec
    that sees the same QPs in the same order."""
    from ikcompare.solvers.core.loop import run
    from ikcompare.solvers.core.problem import IKProblem

    chain = _random_rrr(2) if chain_name == "random_2" else load_chain(chain_name)
    model, targets, q0 = work(chain, 50, seed=9, pose=pose)
    fast, general = make_solver(model, spec), make_solver(model, spec)
    assert fast.path == "kernel"
    failed_qps = 0
    for t, q in zip(targets, q0, strict=True):
        got = fast.solve(t, q)
        ref = run(IKProblem(model, general._limits, t, q, general._kin), general.method,
                  general.config.loop, spec)  # fmt: skip
        assert (got.status, got.iterations, got.restarts) == (
            ref.status,
            ref.iterations,
            ref.restarts,
        )
        assert np.array_equal(got.q, ref.q) and got.error == ref.error
        assert same_but_path(got, ref) and got.extras["backend"] == general.method.backend_name
        failed_qps += got.status == "qp_failed"
    assert failed_qps <= len(targets) // 10


def test_the_three_joint_kernels_rounding_is_pythons_round() -> None:
    """``w - remainder(w, 1.0)`` (the kernel's angle wrap) is ``float(round(w))`` bit for
    bit: halves (to even), signed zeros, small and large values, integers past 2**52."""
    import struct

    rng = np.random.default_rng(12)
    values = [k + 0.5 for k in range(-60, 60)] + [-0.0, 0.0, 0.49999999999999994, -0.5]
    values += (rng.normal(size=3000) * rng.choice([1e-300, 1e-3, 1.0, 1e3, 1e9], 3000)).tolist()
    values += [2.0**52 + 0.5, -(2.0**52) - 1.0, 2.0**53 + 2.0, 1e300, -1e300]
    for w in values:
        assert struct.pack("<d", w - math.remainder(w, 1.0)) == struct.pack("<d", float(round(w)))
