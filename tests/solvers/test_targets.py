"""Every public entry point validates its input, fast paths included (issue 17, class 9)."""

from __future__ import annotations

import numpy as np
import pytest

from ikcompare.models import load_chain
from ikcompare.models.exceptions import IKCompareError
from ikcompare.solvers import closed_form, make_solver, run_solver
from ikcompare.solvers.solver import Solver

RR = load_chain("rr")
MODEL = RR.build()
RRR = load_chain("rrr").build()
DLS = make_solver(MODEL, "dls")  # the two-joint fast path
DLS_GENERAL = make_solver(MODEL, "dls[kinematics=pinocchio]")  # the general path
QP = make_solver(MODEL, "qp")


BAD_TARGETS = [b"12", "12", (True, 0.5), (1j, 0.5), ("1", "2"), (1.0, None), (1.0,),
               (np.nan, 0.5), (1.0, np.inf), (1.0, 0.5, 0.1)]  # fmt: skip
BAD_Q0 = ["12", b"12", (True, False), (0.1j, 0.2), ("0", "1"), (0.1,), (0.1, np.nan),
          (0.1, 0.2, 0.3)]  # fmt: skip


@pytest.mark.parametrize("solver", [DLS, DLS_GENERAL, QP], ids=["kernel", "general", "qp"])
@pytest.mark.parametrize("target", BAD_TARGETS, ids=repr)
def test_a_bad_target_raises_on_every_path(solver, target) -> None:
    with pytest.raises(IKCompareError, match="target"):
        solver.solve(target, (0.0, 0.5))


@pytest.mark.parametrize("solver", [DLS, DLS_GENERAL, QP], ids=["kernel", "general", "qp"])
@pytest.mark.parametrize("q0", BAD_Q0, ids=repr)
def test_a_bad_q0_raises_on_every_path(solver, q0) -> None:
    with pytest.raises(IKCompareError, match="q0"):
        solver.solve((1.0, 0.5), q0)


@pytest.mark.parametrize(
    "targets",
    [
        np.array([[True, False]]),
        np.array([["1", "2"]]),
        np.array([[1 + 0j, 2]]),
        np.zeros((3, 3)),
        np.zeros((3,)),
        [[1.0, "x"]],
        np.array([[np.nan, 1.0]]),
    ],
    ids=["bool", "str", "complex", "pose on RR", "1-D", "mixed", "nan"],
)
@pytest.mark.parametrize("mode", ["batch", "scalar"])
def test_solve_batch_refuses_bad_target_arrays(targets, mode) -> None:
    with pytest.raises(IKCompareError, match="target"):
        DLS.solve_batch(targets, np.zeros(2), mode=mode)


@pytest.mark.parametrize("q0", [np.array([True, False]), np.array(["0", "1"]), np.array([1j, 0])])
def test_solve_batch_refuses_bad_q0_arrays(q0) -> None:
    with pytest.raises(IKCompareError, match="q0"):
        DLS.solve_batch(np.ones((2, 2)), q0)


def test_pose_targets_are_taken_by_rrr_only() -> None:
    make_solver(RRR, "dls").solve_batch(np.array([[1.2, 0.6, 0.5]]), np.zeros(3))
    with pytest.raises(IKCompareError, match=r"expected 2 \(x, y\)"):
        QP.solve((1.0, 0.5, 0.2), (0.0, 0.5))


@pytest.mark.parametrize(
    "call",
    [
        lambda: RR.with_lengths(["a", "b"]),
        lambda: RR.with_lengths("12"),
        lambda: RR.with_lengths([True, 1.0]),
        lambda: closed_form.solve(None, (1, 0.5)),
        lambda: closed_form.solve(RR, (1, 0.5), model="m"),
        lambda: make_solver(MODEL, "dls", "tol=1"),
        lambda: make_solver(MODEL, 5),
        lambda: run_solver("dls", MODEL, (1, 0.5), (0, 0.5), options=5),
        lambda: run_solver(["dls"], MODEL, (1, 0.5), (0, 0.5)),
        lambda: Solver(MODEL, "x"),
        lambda: Solver(None, "x"),
        lambda: make_solver(MODEL, "dls", {"tolerance": 1e-3}),
        lambda: make_solver(MODEL, "qp", {"tolerance": 1e-3}),
    ],
    ids=[
        "lengths str items",
        "lengths str",
        "lengths bool",
        "closed form None",
        "closed form model",
        "common str",
        "spec int",
        "options int",
        "spec list",
        "Solver config",
        "Solver model",
        "unknown common dls",
        "unknown common qp",
    ],
)
def test_api_misuse_raises_a_project_error_with_one_line(call) -> None:
    with pytest.raises(IKCompareError) as info:
        call()
    assert "\n" not in str(info.value) and str(info.value)


def test_good_input_still_takes_the_fast_path() -> None:
    for target, q0 in [((1.2, 0.4), (0.0, 0.5)), ([1.2, 0.4], [0.0, 0.5]),
                       (np.array([1.2, 0.4]), np.array([0.0, 0.5])), ((1, 0), (0, 1))]:  # fmt: skip
        assert DLS.solve(target, q0).status == "converged"
