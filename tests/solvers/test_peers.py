"""Other IK libraries behind the solver interface, judged by Pinocchio FK and the closed form."""

from __future__ import annotations

import dataclasses
import gzip
import math

import numpy as np
import pinocchio as pin
import pytest

from ikcompare.compare.verify import verify
from ikcompare.models import load_chain, make_chain
from ikcompare.models.exceptions import (
    ChainError,
    SolverError,
    TargetError,
    UnknownSolverError,
)
from ikcompare.models.urdf_writer import TIP_LINK, chain_urdf
from ikcompare.solvers import closed_form
from ikcompare.solvers.peers.registry import PEERS, missing, peer_names
from ikcompare.solvers.peers.solver import PeerNotInstalledError, PeerSolver, resolve_peer
from ikcompare.solvers.solver import make_solver
from tests.helpers import quiet_robot, random_q

CHAINS = ["rp", "rr", "rr_limited", "rrr"]


@pytest.mark.parametrize("name", CHAINS)
def test_written_urdf_is_the_same_chain(name) -> None:
    """Pinocchio loads the written URDF as the same kinematics and limits."""
    chain = load_chain(name)
    model = chain.build()
    for mujoco in (False, True):
        urdf = pin.buildModelFromXML(chain_urdf(chain, mujoco=mujoco))
        data = urdf.createData()
        fid = urdf.getFrameId(TIP_LINK)
        np.testing.assert_allclose(urdf.lowerPositionLimit, chain.lower)
        np.testing.assert_allclose(urdf.upperPositionLimit, chain.upper)
        for q in random_q(chain, np.random.default_rng(3), 50):
            pin.framesForwardKinematics(urdf, data, q)
            np.testing.assert_allclose(data.oMf[fid].translation[:2], model.fk(q)[:2], atol=1e-12)


def test_urdf_chains_are_not_written_back() -> None:
    with pytest.raises(ChainError, match="comes from a URDF"):
        chain_urdf(quiet_robot("ur5"))


POSITION_PEERS = sorted(n for n, i in PEERS.items() if 2 in i.target_sizes)
POSE_PEERS = sorted(n for n, i in PEERS.items() if 3 in i.target_sizes)


@pytest.mark.parametrize("peer", POSITION_PEERS)
def test_peer_answers_verify_against_the_closed_form(peer) -> None:
    """From starts near a legal solution every peer succeeds, on the branch of that solution,
    inside the limits; on unreachable targets none claims success."""
    chain = make_chain("rr_lim", "RR", [1.0, 0.7], [(-3.0, 3.0), (0.1, 2.6)])
    model = chain.build()
    solver = make_solver(model, f"peer:{peer}")
    assert isinstance(solver, PeerSolver) and solver.batch_reason
    rng = np.random.default_rng(5)
    ok = 0
    for _ in range(25):
        q_star = np.array([rng.uniform(-2.5, 2.5), rng.uniform(0.3, 2.4)])
        target = model.fk(q_star)[:2]
        q0 = q_star + rng.normal(0.0, 0.05, 2)
        res = solver.solve(target, q0)
        v = verify(model, closed_form.solve(chain, target, model=model), res, target, q0)
        assert res.max_limit_violation <= 1e-9, res
        assert not v.false_success, (peer, v)
        if v.success:
            ok += 1
            assert v.branch == "elbow_down"
    assert ok >= 24
    for target in [(2.5, 0.0), (0.0, -3.0)]:
        res = solver.solve(target, np.array([0.2, 1.0]))
        assert not res.claimed_success and res.status != "converged"
        assert np.all(np.isfinite(res.q))


@pytest.mark.parametrize("peer", POSE_PEERS)
def test_pose_peers_verify_against_the_closed_form_on_pose_targets(peer) -> None:
    """RRR pose targets (x, y, phi): from starts near a legal branch, every pose peer succeeds
    there, inside the limits, with no false success; on an unreachable pose none claims one."""
    chain = load_chain("rrr")
    model = chain.build()
    solver = make_solver(model, f"peer:{peer}")
    assert 3 in solver.target_sizes
    rng = np.random.default_rng(8)
    ok = 0
    for _ in range(20):
        q_star = rng.uniform(-2.0, 2.0, 3)
        target = model.fk(q_star)
        q0 = q_star + rng.normal(0.0, 0.03, 3)
        res = solver.solve(target, q0)
        sol = closed_form.solve(chain, target, model=model)
        v = verify(model, sol, res, target, q0)
        assert res.max_limit_violation <= 1e-9 and not v.false_success, (peer, v)
        if v.success:
            ok += 1
            assert v.branch == sol.nearest(chain, q_star)[0]
    assert ok >= 18
    res = solver.solve((3.0, 0.0, 0.0), np.zeros(3))  # beyond the reach (2.1 m)
    assert not res.claimed_success and np.all(np.isfinite(res.q))


def test_rtb_own_flag_and_restarts_are_recorded() -> None:
    chain = load_chain("rr_limited")
    model = chain.build()
    one = make_solver(model, "peer:rtb_ik_LM").solve((1.2, 0.4), np.array([0.0, 0.1]))
    assert one.extras["own_flag"] is True and one.claimed_success and one.restarts == 0
    many = make_solver(model, "peer:rtb_ik_LM_restarts")
    outs = [many.solve((-1.3, 0.2), np.array([0.5, 2.5])) for _ in range(3)]
    assert all(r.claimed_success for r in outs)
    pink = make_solver(model, "peer:pink").solve((1.2, 0.4), np.array([0.0, 0.1]))
    assert pink.extras["own_flag"] is None  # pink has no success flag of its own


def test_the_peer_fast_path_equals_the_checked_path_and_refuses_bad_input() -> None:
    """Plain numbers (list, tuple, 1-D array) take the fast path with the same answer;
    anything else (NaN, a string, a bool, a wrong length, a 2-D array) the full checks."""
    model = load_chain("rrr").build()
    solver = make_solver(model, "peer:rtb_ik_LM")
    rng = np.random.default_rng(3)
    for _ in range(20):
        t = rng.uniform(-1.5, 1.5, 2)
        q = rng.uniform(-2.5, 2.5, 3)
        ref = solver.solve(t.reshape(1, 2)[0].copy(), q.reshape(3, 1))  # (3, 1): full checks
        for tt, qq in ((t, q), (t.tolist(), q.tolist()), (tuple(t), tuple(q))):
            r = solver.solve(tt, qq)
            assert np.array_equal(r.q, ref.q) and (r.status, r.iterations) == (
                ref.status, ref.iterations,
            )  # fmt: skip
            assert r.max_limit_violation == ref.max_limit_violation
        # its time is the library's own call, which is its latency in the reports
        assert r.time_s == r.extras["library_call_s"] > 0
    for bad, what in (([1.0, math.nan], "finite"), ([1.0, True], "True"), ("ab", "string"),
                      ([1.0, 0.2, 0.3, 0.4], "4 values")):  # fmt: skip
        with pytest.raises((SolverError, TargetError), match=what):
            solver.solve(bad, np.zeros(3))
    with pytest.raises(SolverError, match="expected 3"):
        solver.solve([1.0, 0.2], [0.0, 0.0])
    with pytest.raises(SolverError, match="finite"):
        solver.solve([1.0, 0.2], [0.0, math.inf, 0.0])


def test_a_peer_that_times_its_library_is_charged_that_call(monkeypatch) -> None:
    """``call_time_s``: the library's own call where the adapter timed it, else the wall
    time. With 20 ms of adapter work outside ``ik_LM`` (its seed), the reports' latency
    sample and the bench still charge roboticstoolbox its ``ik_LM`` call alone."""
    import time

    from ikcompare.bench import bench_json, run_bench
    from ikcompare.compare.latency import latency_sample
    from ikcompare.compare.plan import RunSpec, make_chunks
    from ikcompare.compare.targets import make_targets
    from ikcompare.solvers.core.result import LIBRARY_CALL_S, call_time_s
    from ikcompare.solvers.peers import rtb_adapter
    from ikcompare.solvers.peers.info import LIBRARY_CALL, WHOLE_CALL

    model = load_chain("rr_limited").build()
    rtb = make_solver(model, "peer:rtb_ik_LM").solve((1.2, 0.4), [0.0, 0.1])
    dls = make_solver(model, "dls").solve((1.2, 0.4), [0.0, 0.1])
    assert call_time_s(rtb.extras, 1.0) == rtb.extras[LIBRARY_CALL_S] == rtb.time_s < 1.0
    assert call_time_s(dls.extras, 1.0) == 1.0
    # run.json says what each peer's time covers (the report's Peer libraries table)
    timed = {n: resolve_peer(f"peer:{n}").to_dict()["adapter"]["timed"] for n in PEERS}
    assert timed["rtb_ik_LM"] == timed["trac_ik"] == timed["ikpy"] == LIBRARY_CALL
    assert timed["pink"] == timed["mink"] == WHOLE_CALL  # their adapter's loop drives them
    ikpy = make_solver(model, "peer:ikpy").solve((1.2, 0.4), [0.0, 0.1])
    assert ikpy.time_s == ikpy.extras[LIBRARY_CALL_S] > 0
    trac = make_solver(load_chain("rrr").build(), "peer:trac_ik").solve((1.2, 0.4, 0.3), [0.1] * 3)
    assert trac.time_s == trac.extras[LIBRARY_CALL_S] > 0
    seed = rtb_adapter.call_seed
    monkeypatch.setattr(rtb_adapter, "call_seed", lambda t, q: (time.sleep(0.02), seed(t, q))[1])
    chain = load_chain("rr_limited")
    spec = RunSpec("rr_limited", chain, ("dls", "peer:rtb_ik_LM"), n_legal=2, n_disc=1)
    targets = make_targets(chain, model, 2, 1, 0, False, 0)
    chunks = make_chunks(spec, targets)
    rows, us = latency_sample(spec, chunks, 10**9)
    assert rows.size == us.size > 0
    assert np.all(us < 15_000) and np.all(us > 0)  # µs: neither pays the 20 ms
    doc = bench_json(run_bench([chain], 4, 0, ["peer:rtb_ik_LM"], scalar_targets=4))
    row = {(r["solver"], r["mode"]): r for r in doc["rr_limited"]}[("peer:rtb_ik_LM", "scalar")]
    assert row["latency_us_p50"] < 15_000 and row["adapter_call_us_p50"] >= 20_000


def test_limit_violation_in_plain_floats_equals_numpys() -> None:
    """The one-q path gives numpy's value bit for bit, inside, outside, NaN and ±inf."""
    from ikcompare.solvers.core.result import limit_violation

    rng = np.random.default_rng(5)
    lower, upper = np.array([-2.5, 0.1, -math.pi]), np.array([2.5, 2.6, math.pi])
    cases = [rng.uniform(-4, 4, 3) for _ in range(500)]
    cases += [np.array([math.nan, 0.0, 0.0]), np.array([math.inf, 0.0, 0.0]), lower, upper]
    for q in cases:
        ref = float(max(0.0, float(np.max(lower - q)), float(np.max(q - upper))))
        got = limit_violation(q, lower, upper)
        assert (got == ref) or (math.isnan(got) and math.isnan(ref))
    half = (np.array([-math.inf, 0.0]), np.array([math.inf, 1.0]))
    assert limit_violation(np.array([5.0, 1.5]), *half) == 0.5


def test_peer_specs_and_misuse() -> None:
    model = load_chain("rr_limited").build()
    config = resolve_peer("peer:ikpy[tol=1e-8,max_iterations=50]")
    assert config.options.tol == 1e-8 and config.options.max_iterations == 50
    doc = config.to_dict()
    assert doc["method"] == "peer" and doc["version"] and doc["adapter"]["failure_signal"]
    assert set(doc["loop"]) >= {"tol", "max_iterations", "restarts"}
    assert resolve_peer("peer:pink", {"tol": 1e-7, "restarts": 3}).options.tol == 1e-7
    with pytest.raises(UnknownSolverError, match="peer:pink"):
        make_solver(model, "peer:nope")
    with pytest.raises(SolverError, match="a peer takes tol, max_iterations"):
        make_solver(model, "peer:pink[damping=1]")
    with pytest.raises(SolverError, match="position targets"):
        make_solver(model, "peer:rtb_ik_LM").solve((1.0, 0.2, 0.3), np.zeros(2))
    with pytest.raises(SolverError, match="finite"):
        make_solver(model, "peer:mink").solve((1.0, 0.2), np.array([math.nan, 0.2]))
    assert set(peer_names()) >= {"peer:pink", "peer:mink", "peer:ikpy", "peer:rtb_ik_LM"}


def test_a_missing_peer_says_how_to_install_it(monkeypatch) -> None:
    info = dataclasses.replace(PEERS["pink"], module="no_such_module_here")
    monkeypatch.setitem(PEERS, "pink", info)
    assert "pip install 'ikcompare[peers]'" in missing(info)
    with pytest.raises(PeerNotInstalledError, match="pin-pink, which is not installed"):
        make_solver(load_chain("rr_limited").build(), "peer:pink")


@pytest.mark.parametrize("peer", ["rtb_ik_LM", "rtb_ik_LM_restarts"])
def test_roboticstoolbox_answers_are_reproducible(peer) -> None:
    """Its failure q and its own restarts come from rand(): seeded per call, the same call
    gives the same answer, in any order; another call gives another (still random) q."""
    model = load_chain("rr_limited").build()
    solver = make_solver(model, f"peer:{peer}")
    calls = [((2.5, 0.0), np.array([0.2, 1.0])), ((-1.3, 0.2), np.array([0.5, 2.5])),
             ((0.0, -3.0), np.array([1.0, 0.5]))]  # fmt: skip
    first = [solver.solve(t, q) for t, q in calls]
    again = [solver.solve(t, q) for t, q in reversed(calls)][::-1]
    for a, b in zip(first, again, strict=True):
        assert np.array_equal(a.q, b.q) and a.status == b.status and a.iterations == b.iterations
    assert not first[0].claimed_success  # unreachable: the returned q is the library's random one
    assert not np.array_equal(first[0].q, first[2].q)


def test_a_peers_report_is_byte_identical_run_twice(tmp_path) -> None:
    """``report`` with roboticstoolbox twice, one seed: the same results.csv, rtb rows included."""
    from ikcompare.cli.main import main

    argv = ["report", "rr_limited", "--targets", "20", "--grid", "3", "--workers", "2",
            "--solvers", "dls,peer:rtb_ik_LM,peer:rtb_ik_LM_restarts", "--name", "p"]  # fmt: skip
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    assert main([*argv, "--out", str(tmp_path / "b")]) == 0
    a = (tmp_path / "a" / "p" / "results.csv.gz").read_bytes()
    b = (tmp_path / "b" / "p" / "results.csv.gz").read_bytes()
    assert a == b and b"peer:rtb_ik_LM" in gzip.decompress(a)
    report = (tmp_path / "a" / "p" / "report.md").read_text()
    assert "| timed |" in report and "the library's call alone, timed inside the adapter" in report
