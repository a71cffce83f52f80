"""Numerical IK, one test body per solver, judged by Pinocchio FK and the closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.compare.verify import verify
from ikcompare.models import make_chain
from ikcompare.models.exceptions import SolverError, TargetError, UnknownSolverError
from ikcompare.solvers import closed_form, run_solver
from ikcompare.solvers.config.presets import PRESETS
from ikcompare.solvers.core.problem import IKProblem, JointBox
from ikcompare.solvers.qp.problem import build_qp
from ikcompare.solvers.qp.registry import installed_backends
from ikcompare.solvers.solver import make_solver

#: Presets this test body does not hold for, each with the reason (every other preset,
#: a new one included, is tested here by default).
EXEMPT = {
    "dls_nolimits": "ignores the limits on purpose (a baseline): it lands outside them",
}
#: Option variants tested beside the presets.
VARIANTS = ["lm[rule=levenberg]", "lsq[algorithm=dogbox]", "lm[limits=clamp]"]
LIMITED = [p for p in PRESETS if p not in EXEMPT] + VARIANTS
#: (solver, qp backend) pairs: every limit-aware solver at its own backend ("" for
#: DLS), qp on each direct backend, and qp_qpsolvers on every qpsolvers backend.
SOLVER_CASES = (
    [(s, "") for s in LIMITED if s != "qp"]
    + [("qp", b) for b in ("exact", "osqp", "daqp")]
    + [("qp_qpsolvers", b) for b in installed_backends() if b not in ("osqp", "exact")]
)
#: Per-solver minimum success near a branch, with the reason (1.0 unless stated).
NEAR_BRANCH_RATE = {
    # fixed damping λ = 0.05 still converges (damping only slows it), but more slowly
    "dls_fixed": 0.97,
}


def case_id(case: tuple[str, str]) -> str:
    return f"{case[0]}[{case[1]}]"


@pytest.fixture(scope="module")
def rr_lim():
    chain = make_chain("rr_lim", "RR", [1.0, 0.7], [(-3.1416, 3.1416), (0.1, 2.6)])
    return chain, chain.build()


@pytest.mark.parametrize("case", SOLVER_CASES, ids=case_id)
def test_converges_near_a_branch_and_lands_on_it(case, rr_lim) -> None:
    name, backend = case
    chain, model = rr_lim
    rng = np.random.default_rng(7)
    opt = dict(backend=backend) if backend else {}
    n, ok = 60, 0
    for _ in range(n):
        q_star = np.array([rng.uniform(-3.0, 3.0), rng.uniform(0.3, 2.4)])
        target = model.fk(q_star)[:2]
        br = closed_form.solve(chain, target, model=model)
        q0 = q_star + rng.normal(0.0, 0.05, 2)
        res = run_solver(name, model, target, q0, opt)
        v = verify(model, br, res, target, q0)
        assert v.within_limits, v
        if v.success:
            assert v.branch == "elbow_down"  # the branch of q_star (sin q2 > 0)
            ok += 1
    assert ok / n >= NEAR_BRANCH_RATE.get(name, 1.0)


@pytest.mark.parametrize("case", SOLVER_CASES, ids=case_id)
def test_limits_never_violated_and_no_false_claims(case, rr_lim) -> None:
    name, backend = case
    chain, model = rr_lim
    rng = np.random.default_rng(11)
    opt = {"max_iterations": 60, **({"backend": backend} if backend else {})}
    classes = set()
    for _ in range(60):
        r, a = rng.uniform(0.0, 2.0), rng.uniform(-math.pi, math.pi)
        target = (r * math.cos(a), r * math.sin(a))
        br = closed_form.solve(chain, target, model=model)
        classes.add(br.target_class)
        q0 = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        res = run_solver(name, model, target, q0, opt)
        v = verify(model, br, res, target, q0)
        assert res.max_limit_violation <= 1e-9
        assert not v.false_success, v
        if br.target_class in ("unreachable", "limit_blocked"):
            assert not res.claimed_success
            assert not v.success
    assert {"feasible", "unreachable", "limit_blocked"} <= classes


def test_limit_unaware_dls_lands_outside_the_limits(rr_lim) -> None:
    chain, model = rr_lim
    target, q0 = (1.2, 0.4), np.array([0.8, -1.0])  # started near the illegal elbow_up
    br = closed_form.solve(chain, target, model=model)
    v = verify(model, br, run_solver("dls_nolimits", model, target, q0), target, q0)
    assert v.converged and not v.within_limits and v.branch == "elbow_up"
    assert v.false_success  # it claims a success that breaks the q2 limit
    v2 = verify(model, br, run_solver("qp", model, target, q0), target, q0)
    assert v2.success and v2.branch == "elbow_down"


def test_fast_path_and_qpsolvers_path_agree(rr_lim) -> None:
    chain, model = rr_lim
    rng = np.random.default_rng(3)
    for _ in range(80):
        q_star = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        target = model.fk(q_star)[:2]
        q0 = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        br = closed_form.solve(chain, target, model=model)
        outs = []
        for name in ("qp", "qp_osqp", "qp_qpsolvers"):
            res = run_solver(name, model, target, q0)
            v = verify(model, br, res, target, q0)
            outs.append((v.success, v.branch))
        assert outs[0] == outs[1] == outs[2], (target, q0, outs)


def test_qp_rows_hold_the_joint_limits(rr_lim) -> None:
    _, model = rr_lim
    q = np.array([0.5, 0.2])
    prob = IKProblem(model, JointBox(model, True), (1.2, 0.4), q)
    e, jac, _ = prob.residual(q)
    qp = build_qp(prob.limits, q.tolist(), e, jac, 1e-3, np.inf)
    np.testing.assert_allclose(qp.lb, [-np.inf, 0.1 - 0.2])  # q1 is a full circle: wrapped
    np.testing.assert_allclose(qp.ub, [np.inf, 2.6 - 0.2])
    jac_np = np.array(jac)
    np.testing.assert_allclose(qp.P, jac_np.T @ jac_np + 1e-3 * np.eye(2))
    np.testing.assert_allclose(qp.c, -(jac_np.T @ np.array(e)))
    qp_box = build_qp(JointBox(model, False), q.tolist(), e, jac, 1e-3, 0.3)
    np.testing.assert_allclose(qp_box.lb, [max(-3.1416 - 0.5, -0.3), -0.1])
    np.testing.assert_allclose(qp_box.ub, [0.3, 0.3])


@pytest.mark.parametrize("name", ["dls", "qp", "qp_qpsolvers"])
def test_non_convergence_is_a_status(name, rr_lim) -> None:
    _, model = rr_lim
    res = run_solver(name, model, (5.0, 0.0), np.zeros(2), dict(max_iterations=5))
    assert res.status in ("max_iterations", "stalled")
    assert res.claimed_success is False
    res1 = run_solver(name, model, (1.2, 0.4), np.zeros(2), dict(max_iterations=1))
    assert res1.status == "max_iterations" and res1.iterations == 1


def test_misuse_raises_project_exceptions(rr_lim) -> None:
    _, model = rr_lim
    with pytest.raises(UnknownSolverError, match=r"unknown solver 'zz'.*dls"):
        run_solver("zz", model, (1.0, 0.0), np.zeros(2))
    with pytest.raises(SolverError, match="q0 has 3 values"):
        run_solver("dls", model, (1.0, 0.0), np.zeros(3))
    with pytest.raises(SolverError, match="must be finite"):
        run_solver("qp", model, (1.0, 0.0), np.array([np.nan, 0.0]))
    with pytest.raises(TargetError, match="x = nan"):
        run_solver("dls", model, (np.nan, 0.0), np.zeros(2))
    # a Python int beyond float range: refused on the kernel's fast path as on the full one
    with pytest.raises(TargetError, match="integer of 1329 bits"):
        run_solver("dls", model, (10**400, 0.0), np.zeros(2))
    with pytest.raises(SolverError, match="q0 holds an integer of 1329 bits"):
        run_solver("dls", model, (1.0, 0.0), [0, 10**400])
    with pytest.raises(SolverError, match=r"q0 \{0: 1.0, 1: 2.0\} is a mapping"):
        run_solver("dls", model, (1.0, 0.0), {0: 1.0, 1: 2.0})
    with pytest.raises(TargetError, match="is a set"):
        run_solver("qp", model, {1.0, 0.5}, [0.0, 0.2])


@pytest.mark.parametrize("spec", ["dls", "lm", "qp"])
def test_a_kernel_solver_refuses_a_start_of_another_chains_arity(rrr, rr_lim, spec) -> None:
    """A plain-float q0 of the wrong length never reaches a kernel of the other size: the
    three-joint kernel given two joints (a target of either kind) and the two-joint one given
    three, each a SolverError naming the values."""
    solver = make_solver(rrr.build(), spec)
    assert solver.path_for(2) == solver.path_for(3) == "kernel"
    for target in ((1.0, 0.5), (1.0, 0.5, 0.2)):
        with pytest.raises(SolverError, match=r"q0 has 2 values \[0.1, 0.2\]; expected 3"):
            solver.solve(target, [0.1, 0.2])
    solver = make_solver(rr_lim[1], spec)
    assert solver.path == "kernel"
    with pytest.raises(SolverError, match=r"q0 has 3 values .*; expected 2"):
        solver.solve((1.0, 0.5), (0.1, 0.2, 0.3))


@pytest.mark.parametrize("spec", ["dls", "qp", "dls_midrange"])  # two kernels, the general loop
def test_a_pose_angle_beyond_phi_max_is_refused_on_every_path(rrr, spec) -> None:
    """|φ| > 1e6 rad: a TargetError from one solve and from a batch, never a "convergence"
    to the noise left of φ modulo 2π; |φ| = 1e6 rad is still solved and verified."""
    solver = make_solver(rrr.build(), spec)
    for target in ((0.5, 0.5, 1e300), np.array([0.5, 0.5, -1.0e7])):
        with pytest.raises(TargetError, match=r"expected \|phi\| <= 1e\+06 rad"):
            solver.solve(target, np.zeros(3))
    with pytest.raises(TargetError, match=r"target 1: target phi = 1e\+300 rad"):
        solver.solve_batch([[0.5, 0.5, 0.0], [0.5, 0.5, 1e300]], np.zeros(3))
    model = rrr.build()
    pose = model.fk(np.array([0.3, 0.4, 0.5]))
    far = (pose[0], pose[1], pose[2] + 2 * math.pi * 159154)  # the same angle, near 1e6 rad
    res = solver.solve(far, np.array([0.3, 0.4, 0.4]))
    assert res.status == "converged"
    assert verify(model, closed_form.solve(rrr, far, model=model), res, far, np.zeros(3)).success
    with pytest.raises(SolverError, match="damping = 'magic'"):
        run_solver("dls", model, (1.0, 0.0), np.zeros(2), dict(damping="magic"))
    with pytest.raises(UnknownSolverError, match="QP backend"):
        run_solver("qp_qpsolvers", model, (1.0, 0.0), np.zeros(2), dict(backend="zz"))


def test_rrr_pose_and_position_targets(rrr) -> None:
    model = rrr.build()
    rng = np.random.default_rng(5)
    for name in ("dls", "qp"):
        for _ in range(20):
            q_star = rng.uniform(-2.0, 2.0, 3)
            pose = model.fk(q_star)
            q0 = q_star + rng.normal(0, 0.05, 3)
            res = run_solver(name, model, pose, q0)
            br = closed_form.solve(rrr, pose, model=model)
            v = verify(model, br, res, pose, q0)
            assert v.success and v.branch in br.labels
            fam = closed_form.solve(rrr, pose[:2], model=model)
            res2 = run_solver(name, model, pose[:2], q0)
            v2 = verify(model, fam, res2, pose[:2], q0)
            assert v2.success and v2.on_legal_family


def test_trace_and_determinism(rr_lim) -> None:
    _, model = rr_lim
    opt = dict(trace=True, restarts=5, seed=42)
    a = run_solver("dls", model, (1.2, 0.4), np.array([2.0, 2.5]), opt)
    b = run_solver("dls", model, (1.2, 0.4), np.array([2.0, 2.5]), opt)
    assert a.trace is not None and len(a.trace) == a.iterations + 1 + a.restarts
    assert a.trace[-1] <= 1e-6
    assert np.array_equal(a.q, b.q) and a.iterations == b.iterations


def test_backends_print_nothing_to_stdout(rr_lim, capfd) -> None:
    _, model = rr_lim
    for name in ("qp", "qp_osqp", "qp_qpsolvers"):
        run_solver(name, model, (1.2, 0.4), np.array([0.8, -1.0]))
    out, _ = capfd.readouterr()
    assert out == ""


def test_secondary_step_is_in_the_null_space(rrr) -> None:
    from ikcompare.solvers.methods.dls import DLSOptions, secondary_step

    model = rrr.build()
    q = np.array([0.4, 1.1, -0.7])
    opt = DLSOptions(secondary="mid_range", secondary_gain=0.5)
    box = JointBox(model, True)
    prob = IKProblem(model, box, (1.0, 0.5), np.zeros(3))
    _, jac, _ = prob.residual(q)
    dz = np.array(secondary_step(prob, opt, q.tolist(), jac, 1e-12))
    assert np.linalg.norm(np.array(jac) @ dz) < 1e-9  # no task motion
    assert np.linalg.norm(dz) > 1e-3  # but it moves the joints
    pose_prob = IKProblem(model, box, (1.0, 0.5, 0.2), np.zeros(3))
    _, jac3, _ = pose_prob.residual(q)
    assert secondary_step(pose_prob, opt, q.tolist(), jac3, 1e-6) == [0.0, 0.0, 0.0]
    res = run_solver("dls_midrange", model, (1.0, 0.5), np.zeros(3))
    assert res.converged and res.max_limit_violation <= 1e-9


@pytest.mark.parametrize("name", ["dls", "dls_restarts", "qp", "qp_qpsolvers"])
def test_absurd_target_gives_a_status_and_a_finite_q(name, rr_lim) -> None:
    _, model = rr_lim
    res = run_solver(name, model, (1e308, 1e308), np.zeros(2))
    assert res.status in (
        "non_finite",
        "qp_failed",
        "stalled",
        "max_iterations",
        "budget_exhausted",
    )
    assert not res.claimed_success
    assert np.all(np.isfinite(res.q))


def test_gauss_newton_converges_near_a_branch_and_fails_at_the_singular_start(rr_lim) -> None:
    """Undamped Gauss-Newton: quadratic near a branch; no step at the stretched arm q = 0."""
    from ikcompare.solvers.solver import make_solver

    _, model = rr_lim
    gn = make_solver(model, "gn")
    rng = np.random.default_rng(3)
    for _ in range(30):
        q_star = np.array([rng.uniform(-3.0, 3.0), rng.uniform(0.3, 2.4)])
        target = model.fk(q_star)[:2]
        res = gn.solve(target, q_star + rng.normal(0.0, 0.05, 2))
        v = verify(model, closed_form.solve(model, target), res, target, q_star)
        assert v.success and v.branch == "elbow_down"
    straight = make_chain("s", "RR", [1.0, 0.7], [(-3.1416, 3.1416), (-3.1416, 3.1416)]).build()
    res = make_solver(straight, "gn").solve((1.2, 0.4), np.zeros(2))  # J singular at q = 0
    assert res.status == "non_finite" and not res.claimed_success
    batch = make_solver(straight, "gn").solve_batch([(1.2, 0.4)], np.zeros(2))
    assert batch.mode == "batch" and batch.status.tolist() == ["non_finite"]
    dls = make_solver(straight, "dls").solve((1.2, 0.4), np.zeros(2))
    assert dls.status == "converged"  # damping is what gets DLS off the singular start


def test_qp_refuses_an_undamped_step() -> None:
    from ikcompare.models.exceptions import SolverError
    from ikcompare.solvers.config.resolve import resolve

    with pytest.raises(SolverError, match="damping = 'none'"):
        resolve("qp[damping=none]")


@pytest.mark.parametrize("spec", ["lm", "lm_chan", "lm[rule=levenberg,mu_init=100]"])
def test_lm_keeps_only_steps_that_reduce_the_error(spec, rr_lim) -> None:
    """With step acceptance the error of the kept iterates never rises, from any start."""
    chain, model = rr_lim
    rng = np.random.default_rng(5)
    rejected = 0
    for _ in range(40):
        target = model.fk(chain.lower + rng.random(2) * (chain.upper - chain.lower))[:2]
        q0 = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        res = run_solver(spec, model, target, q0, {"trace": True})
        trace = np.array(res.trace)
        assert np.all(np.diff(trace) <= 0.0), trace
        rejected += int(np.sum(np.diff(trace) == 0.0))
        br = closed_form.solve(chain, target, model=model)
        v = verify(model, br, res, target, q0)
        assert v.within_limits and not v.false_success
    assert rejected > 0  # the rule was exercised: some steps were refused


def test_lsq_stays_inside_the_bounds_and_reports_time_limits(rr_lim) -> None:
    chain, model = rr_lim
    rng = np.random.default_rng(9)
    for _ in range(30):
        target = (rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0))
        q0 = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        res = run_solver("lsq", model, target, q0)
        assert res.max_limit_violation == 0.0
        assert 0.1 <= res.q[1] <= 2.6
        assert res.extras["backend"] == "scipy.optimize.least_squares"
        assert res.status in ("converged", "stalled", "max_iterations")
        br = closed_form.solve(chain, target, model=model)
        v = verify(model, br, res, target, q0)
        assert v.success == (br.target_class == "feasible" and res.claimed_success)
    slow = run_solver("lsq[time_limit_ms=1e-6]", model, (1.2, 0.4), np.array([0.0, 2.5]))
    assert slow.status == "time_limit" and not slow.claimed_success
    far = run_solver("lsq", model, (9.0, 0.0), np.zeros(2))
    reach = math.hypot(1.0 + 0.7 * math.cos(0.1), 0.7 * math.sin(0.1))  # q2 >= 0.1
    assert far.status == "stalled" and far.error == pytest.approx(9.0 - reach, abs=1e-6)


def test_lsq_analytic_jacobians_agree(rr_lim) -> None:
    """The planar form and Pinocchio's frame Jacobian give the same solve."""
    _, model = rr_lim
    for target in [(1.2, 0.4), (-0.3, 1.1), (0.0, -1.5)]:
        a = run_solver("lsq", model, target, np.array([0.3, 1.0]))
        b = run_solver("lsq[kinematics=pinocchio]", model, target, np.array([0.3, 1.0]))
        assert a.status == b.status == "converged"
        np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_backend_defaults_leave_the_box_and_tight_settings_do_not() -> None:
    """With qpsolvers' OSQP defaults the steps are taken as returned (no clipping): q leaves
    the box on targets whose solution is on a limit. Every backend at ikcompare's settings
    holds the limits exactly and solves them all."""
    chain = make_chain("rr_lim", "RR", [1.0, 0.7], [(-3.1416, 3.1416), (0.1, 2.6)])
    model = chain.build()
    rng = np.random.default_rng(2)
    n = 40
    q_star = np.column_stack([rng.uniform(-3, 3, n), np.where(rng.random(n) < 0.5, 0.1, 2.6)])
    targets = model.fk_many(q_star)[:, :2]
    q0 = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(0.1, 2.6, n)])
    loose = make_solver(model, "qp_qpsolvers[backend=osqp,defaults=true]").solve_batch(targets, q0)
    assert np.sum(loose.max_limit_violation > 1e-9) >= 1
    for backend in installed_backends():
        if backend == "exact":
            continue
        tight = make_solver(model, f"qp_qpsolvers[backend={backend}]").solve_batch(targets, q0)
        assert np.all(tight.max_limit_violation == 0.0), backend
        assert np.mean(tight.claimed_success) >= 0.95, backend


def test_highs_small_gradient_is_solved_in_rescaled_units() -> None:
    """HiGHS returns a zero step for a gradient below ~1e-6; the rescaled call does not."""
    from ikcompare.solvers.qp.problem import QPStep
    from ikcompare.solvers.qp.registry import make_backend

    if "highs" not in installed_backends():
        pytest.fail("the dev extra installs highspy: reinstall with ./run test")
    P = np.array([[2.0, 0.3], [0.3, 1.0]])
    c = np.array([-1.0, 0.5]) * 1e-7
    step = QPStep(P, c, np.array([-np.inf, -0.2]), np.array([np.inf, 0.3]))
    x = make_backend("highs", "qpsolvers").solve(step)
    assert x is not None
    np.testing.assert_allclose(x, np.linalg.solve(P, -c), rtol=1e-6)


def test_lsq_records_its_trace(rr_lim) -> None:
    _, model = rr_lim
    res = run_solver("lsq[trace=true]", model, (1.2, 0.4), np.array([0.0, 0.5]))
    assert res.status == "converged" and len(res.trace) >= 2
    assert res.trace[-1] == pytest.approx(res.error, rel=1e-9, abs=1e-15)
    assert res.trace[0] > res.trace[-1]
    assert np.all(np.diff(res.trace) <= 0.0)  # TRF's accepted iterates reduce the cost here


def test_lm_accepts_by_the_cost_it_minimises_on_pose_targets() -> None:
    """LM keeps a step that lowers ‖e‖², even when max(‖Δp‖, |Δφ|) rises; on RRR pose
    targets no start is left stalled where it began (17 in 500 were, when LM compared
    the max-norm), and every success is a legal exact branch."""
    from ikcompare.models import load_chain
    from ikcompare.solvers.methods.lm import LMMethod, LMOptions

    chain = load_chain("rrr")
    model = chain.build()
    lm = LMMethod(LMOptions(), model)
    assert lm.accept([0.1, 0.0, 0.09], [0.105, 0.0, 0.0])  # max-norm up, ‖e‖² down
    assert not lm.accept([0.1, 0.0, 0.0], [0.1, 0.0, 0.01])
    rng = np.random.default_rng(11)
    solver = make_solver(model, "lm")
    successes = 0
    for _ in range(200):
        target = model.fk(chain.lower + rng.random(3) * (chain.upper - chain.lower))[:3]
        q0 = chain.lower + rng.random(3) * (chain.upper - chain.lower)
        res = solver.solve(target, q0)
        assert not (res.status == "stalled" and np.array_equal(res.q, q0)), (target, q0)
        br = closed_form.solve(chain, tuple(target), model=model)
        v = verify(model, br, res, target, q0)
        assert not v.false_success and v.within_limits
        if v.success:
            successes += 1
            assert v.branch in br.legal_labels
    assert successes >= 0.8 * 200
