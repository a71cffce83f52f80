"""IK along Cartesian paths: sampling, the exact track, flips (avoidable or forced), the CLI."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from ikcompare.cli.main import main
from ikcompare.models import load_chain
from ikcompare.models.tolerances import Tolerances
from ikcompare.paths.compare import compare_path
from ikcompare.paths.exact_track import exact_track, joint_jump, solutions_along
from ikcompare.paths.geometry import PathError, PathSpec, sample
from ikcompare.paths.summary import classify_flips, solver_summary
from ikcompare.paths.tracking import track
from ikcompare.solvers import closed_form
from ikcompare.solvers.core.result import IKResult

SEAM_LINE = PathSpec("line", ((-1.2, -1.2), (-1.2, 0.0)), steps=60)
#: rr with q1 in [−π/2, π/2]: along this arc elbow_up leaves its limits, elbow_down stays
LIMITED = ["rr", "--limits=-pi/2:pi/2,-2.6:2.6"]
ARC = PathSpec("arc", ((0.0, 0.0),), 1.2, (0.0, 2.2), steps=80)


def test_sampling_is_by_arc_length() -> None:
    line = sample(PathSpec("line", ((0.0, 0.0), (3.0, 4.0)), steps=11), 2.0, False)
    assert line.length == pytest.approx(5.0) and np.allclose(np.diff(line.s), 0.5)
    assert np.allclose(line.targets[[0, -1]], [[0, 0], [3, 4]])
    arc = sample(PathSpec("arc", ((1.0, 0.0),), 0.5, (0.0, -math.pi), steps=5), 2.0, False)
    assert arc.length == pytest.approx(0.5 * math.pi)  # either way round
    assert np.allclose(np.hypot(arc.targets[:, 0] - 1.0, arc.targets[:, 1]), 0.5)
    circle = sample(PathSpec("circle", ((0.0, 0.0),), 1.0, (), steps=9), 2.0, False)
    assert np.allclose(circle.targets[0], circle.targets[-1])  # one full turn back to the start
    poly = sample(PathSpec("polyline", ((0, 0), (1, 0), (1, 2)), steps=7), 3.0, False)
    assert np.allclose(np.hypot(*np.diff(poly.targets, axis=0).T), 0.5)  # equal spacing
    pose = sample(PathSpec("line", ((0.5, 0), (1, 0)), steps=3, phi=(0.0, 1.0)), 2.0, True)
    assert np.allclose(pose.targets[:, 2], [0.0, 0.5, 1.0])  # linear in s


@pytest.mark.parametrize(
    ("spec", "pose", "words"),
    [
        (PathSpec("line", ((1.0, 0.0), (1.0, 0.0))), False, "zero length"),
        (PathSpec("line", ((1.0, math.nan), (1.0, 0.0))), False, "finite"),
        (PathSpec("line", ((1.0, 0.0), (1.0, 1.0)), steps=1), False, "steps 1"),
        (PathSpec("line", ((1.0, 0.0), (1.0, 1.0)), steps=10**6), False, "steps 1000000"),
        (PathSpec("line", ((100.0, 0.0), (1.0, 1.0))), False, "from the base"),
        (PathSpec("arc", ((0.0, 0.0),), 0.0, (0.0, 1.0)), False, "radius"),
        (PathSpec("arc", ((0.0, 0.0),), 1.0, (1.0, 1.0)), False, "two different angles"),
        (PathSpec("line", ((1.0, 0.0), (1.0, 1.0))), True, "give phi"),
        (PathSpec("line", ((1.0, 0.0), (1.0, 1.0)), phi=(0.1,)), False, "pose targets only"),
        (PathSpec("spiral", ((1.0, 0.0),)), False, "expected one of"),
    ],
)
def test_bad_paths_are_refused(spec, pose, words) -> None:
    with pytest.raises(PathError, match=words):
        sample(spec, 1.7, pose)


class _Flipper:
    """A solver that lands on elbow_up and elbow_down in turn (from the closed form)."""

    spec = "flipper"

    def __init__(self, model) -> None:
        self.model, self.k = model, 0

    def solve(self, target, q0) -> IKResult:
        sol = closed_form.solve(self.model, target)
        label = ("elbow_up", "elbow_down")[self.k % 2]
        self.k += 1
        q = next(b.q for b in sol.branches if b.label == label)
        return IKResult("flipper", np.array(q), "converged", True, 0.0, 1, 0.0, 0.0, 0)


def test_a_flip_where_the_exact_track_needs_none_is_avoidable() -> None:
    chain = load_chain("rr")  # no limits: both branches legal all along
    model = chain.build()
    path = sample(PathSpec("line", ((1.2, -0.5), (1.2, 0.5)), steps=20), chain.reach, False)
    sols = solutions_along(model, path.targets)
    exact = exact_track(chain, sols)
    assert exact.switches == 0 and not exact.windows
    assert set(exact.track) == {exact.track[0]}  # the best track stays on one branch
    steps = track(model, _Flipper(model), path, sols, np.zeros(2), Tolerances())
    assert all(st.success for st in steps) and sum(st.flip for st in steps) == 19
    assert classify_flips(steps, exact) == (19, 0)
    summary = solver_summary(steps, exact)
    assert summary["flips_avoidable"] == 19 and summary["flips_forced"] == 0
    assert summary["max_jump"] > 1.0 > exact.max_jump  # every flip is an elbow jump


def test_a_forced_switch_is_counted_forced_and_its_window_reported() -> None:
    chain = load_chain("rr", limits=[(-math.pi / 2, math.pi / 2), (-2.6, 2.6)])
    doc = compare_path(chain, ARC, ["dls", "qp", "dls_restarts"], start="elbow_up")
    e = doc["exact"]
    assert e["switches"] == 1 and len(e["windows_s"]) == 1
    a, b = e["windows_s"][0]
    assert a == 0.0 and 0.5 < b < 2.0  # while both branches are legal
    assert e["max_jump"] > 2.0  # the switch is an elbow jump: no track avoids it
    per = {r["solver"]: r for r in doc["solvers"]}
    # every solver either switches inside the window (forced) or fails there
    for r in per.values():
        assert r["flips_avoidable"] == 0
        assert r["flips_forced"] == 1 or (
            r["first_failure_s"] is not None and r["first_failure_s"] <= b + 1e-9
        )
    assert per["dls"]["flips"] == 0 and per["dls"]["first_failure_s"] == pytest.approx(b)
    assert per["qp"]["flips_forced"] == 1


def test_a_line_across_the_seam_dls_wraps_and_dls_box_fails() -> None:
    chain = load_chain("rr_limited")
    doc = compare_path(chain, SEAM_LINE, ["dls", "dls_box", "lm"], start="elbow_down")
    model = chain.build()
    sols = solutions_along(model, sample(SEAM_LINE, chain.reach, False).targets)
    q1 = [next(b.q for b in s.branches if b.label == "elbow_down")[0] for s in sols]
    assert min(q1) < -3.0 and max(q1) > 3.0  # the exact q1 really crosses ±π
    crossings = sum(abs(b - a) > math.pi for a, b in itertools.pairwise(q1))
    assert crossings == 1
    per = {r["solver"]: r for r in doc["solvers"]}
    for s in ("dls", "lm"):
        assert per[s]["completion"] == 1.0 and per[s]["flips"] == 0 and per[s]["jumps"] == 0
        assert per[s]["max_jump"] == pytest.approx(doc["exact"]["max_jump"], abs=1e-5)  # tol 1e-6
        assert per[s]["travel_ratio"] == pytest.approx(1.0, abs=1e-6)
    assert per["dls_box"]["completion"] < 1.0  # a box on q1 cannot cross ±π
    steps = [st for st in doc["steps"] if st["solver"] == "dls"]
    assert all(st["success"] for st in steps)
    for prev, st in itertools.pairwise(steps):  # each jump as recorded
        assert st["jump"] == pytest.approx(joint_jump(chain, prev["q"], st["q"]))


def test_cli_table_and_json(capsys) -> None:
    argv = ["path", *LIMITED, "--arc", "0,0,1.2,0:2.2", "--steps", "40", "--start", "elbow_up",
            "--solvers", "dls,qp"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "1 switch(es) needed" in out and "forced" in out
    assert main([*argv, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [r["solver"] for r in doc["solvers"]] == ["dls", "qp"]
    assert len(doc["steps"]) == 2 * 40 and doc["path"]["steps"] == 40
    keys = "step s solver status success error violation branch flip jump q time_us".split()
    assert set(doc["steps"][0]) == set(keys)


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--line", "1,0:1,0"], "zero length"),
        (["--line", "1,nan:1,0.5"], "nan"),
        (["--line", "1,0:1,0.5", "--steps", "1"], "steps 1"),
        (["--line", "1,0:1,0.5", "--steps", "100000"], "steps 100000"),
        (["--line", "50,0:1,0.5"], "from the base"),
        (["--line", "1,0:1,0.5", "--phi", "0.2"], "pose targets"),
        (["--line", "1,0:1,0.5", "--start", "elbow_up"], "not a legal branch"),
        (["--line", "1,0:1,0.5", "--start", "0.1,0.2,0.3"], "expected 2 finite values"),
        (["--arc", "0,0,1,0"], "CX,CY,R,A0:A1"),
        (["--line", "1,0:1,0.5", "--solvers", "nope"], "nope"),
        (["--line", "1,0:1,0.5", "--jump-threshold", "0"], "jump-threshold"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(extra, words, capsys) -> None:
    assert main(["path", "rr_limited", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "Traceback" not in err[0]
