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
        (PathSpec("line", ((1.0, 0.0), (1.0, 1.0)), phi=(0.0, 1e300)), True, r"1e\+06 rad"),
        (PathSpec("arc", ((0.0, 0.0),), 1.0, (0.0, -1e7)), False, "path angle -1e"),
        (PathSpec("points", ((1.0, 0.0, 0.0), (1.0, 1.0, 2e6))), True, "path angle 2e"),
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
    doc = compare_path(
        chain, ARC, ["dls", "dls[crossings=0]", "qp", "dls_restarts"], start="elbow_up"
    )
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
    # without limit crossings DLS stays on elbow_up and fails where it stops being legal;
    # with them (a start from a pinned joint's other bound) it reaches elbow_down: forced
    plain = per["dls[crossings=0]"]
    assert plain["flips"] == 0 and plain["first_failure_s"] == pytest.approx(b)
    assert per["dls"]["flips_forced"] == 1 and per["qp"]["flips_forced"] == 1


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
    assert "1 switch needed" in out and "forced" in out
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


STUDY = b"""
[study]
name = "paths_test"
title = "test paths"
chain = "rr_limited"
solvers = ["dls", "dls_box", "gn"]
random_lines = 2

[[path]]
name = "seam"
about = "a correct solver wraps q1"
kind = "line"
points = [[-1.2, -1.2], [-1.2, 0.0]]
steps = 30
start = "elbow_down"

[[path]]
name = "arc"
kind = "arc"
centre = [0.0, 0.0]
radius = 1.3
angles = [-1.0, 1.0]
steps = 20
"""


def test_a_path_report_is_reproducible_and_says_what_happened(tmp_path) -> None:
    import gzip
    from pathlib import Path

    from ikcompare.paths.report import publish_paths, run_study
    from ikcompare.paths.study import parse_path_study

    study = parse_path_study(STUDY, "t.toml", Path("."))
    assert [c.spec.name for c in study.paths] == ["seam", "arc", "random_1", "random_2"]
    a = publish_paths(study, run_study(study), tmp_path / "a" / "paths_test", ["t"])
    b = publish_paths(study, run_study(study), tmp_path / "b" / "paths_test", ["t"])
    assert (a / "path_steps.csv.gz").read_bytes() == (b / "path_steps.csv.gz").read_bytes()
    text = gzip.decompress((a / "path_steps.csv.gz").read_bytes()).decode().splitlines()
    assert len(text) == 1 + 3 * (30 + 20 + 50 + 50)  # a row per path × step × solver
    assert len((a / "path_timings.csv").read_text().splitlines()) == len(text)
    md = (a / "report.md").read_text()
    assert "`dls_box` solves" in md and "Complete the path: `dls`, `gn`" in md
    assert "**Tracking paths on this chain:** `dls`" in md  # gn is a baseline: never named
    summary = json.loads((a / "summary.json").read_text())
    assert summary["paths"]["seam"]["exact"]["switches"] == 0
    for name in ("path_1_seam.png", "joints_1_seam.png", "run.json", "report.html"):
        assert (a / name).is_file()


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (b'kind = "arc"\n', b'kind = "spiral"\n'),
        (b"steps = 20", b"steps = 0"),
        (b"radius = 1.3", b'radius = "big"'),
        (b'name = "arc"', b'name = "seam"'),
        (b"random_lines = 2", b"random_lines = 500"),
    ],
)
def test_bad_path_studies_are_refused(edit, words) -> None:
    from pathlib import Path

    from ikcompare.compare.study import StudyFileError
    from ikcompare.paths.study import parse_path_study

    with pytest.raises(StudyFileError):
        parse_path_study(STUDY.replace(edit, words), "t.toml", Path("."))


def test_the_family_track_is_legal_on_the_family_and_its_jumps_add_up() -> None:
    """RRR position targets: the exact track on the φ grid reaches every target within the
    limits; its largest jump and least travel agree with its own steps; a circle around the
    base forces one elbow switch, a short line none."""
    chain = load_chain("rrr")
    model = chain.build()
    for spec, switches in (
        (PathSpec("circle", ((0.0, 0.0),), 1.2, (), steps=60), 1),
        (PathSpec("line", ((1.2, -0.5), (1.2, 0.5)), steps=30), 0),
    ):
        path = sample(spec, chain.reach, False)
        exact = exact_track(chain, solutions_along(model, path.targets))
        assert exact.family and exact.switches == switches and len(exact.windows) == switches
        qs = [q for q in exact.q if q is not None]
        assert len(qs) == len(path.targets)  # every step of these paths has a legal family
        for q, t in zip(qs, path.targets, strict=True):
            assert np.allclose(model.fk(q)[:2], t, atol=1e-9)
            assert np.all(q >= chain.lower - 1e-12) and np.all(q <= chain.upper + 1e-12)
        jumps = [joint_jump(chain, a, b) for a, b in itertools.pairwise(qs)]
        assert max(jumps) == pytest.approx(exact.max_jump)
        assert sum(jumps) == pytest.approx(exact.travel)
        assert exact.least_travel <= exact.travel + 1e-12
        labels = [lab for lab in exact.track if lab]
        assert sum(a != b for a, b in itertools.pairwise(labels)) == switches


@pytest.mark.parametrize("circle", [(False, False, False), (True, False, True), (True,) * 3])
def test_the_family_tracks_jumps_are_the_joint_jump_of_every_pair(circle) -> None:
    from ikcompare.paths.exact_track import _jumps

    rng = np.random.default_rng(7)
    a, b = rng.uniform(-7.0, 7.0, (9, 3)), rng.uniform(-7.0, 7.0, (11, 3))
    got = _jumps(np.array(circle), a, b)
    want = [  # joint_jump's rule, pair by pair
        [
            max(abs(math.remainder(y - x, 2 * math.pi) if c else y - x)
                for x, y, c in zip(qa, qb, circle, strict=True))
            for qb in b
        ]
        for qa in a
    ]  # fmt: skip
    assert got.shape == (9, 11)
    assert np.allclose(got, want, rtol=0.0, atol=1e-12)
