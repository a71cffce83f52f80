"""The extended report set (QP backends suite, peer libraries), the seam rule and the summary's
failure breakdown."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ikcompare.cli.main import main
from ikcompare.compare.seam import across_seam
from ikcompare.models import load_chain, make_chain
from ikcompare.models.exceptions import PeerNotInstalledError
from ikcompare.solvers import closed_form
from ikcompare.solvers.peers.registry import PEERS, check_installed

# a backend at its own defaults through qpsolvers: DAQP (about 80 µs per QP here; OSQP
# through qpsolvers takes about 2.4 ms, and was 70 % of this module's time)
SOLVERS = "qp,qp_qpsolvers[backend=daqp,defaults=true],peer:rtb_ik_LM"


@pytest.fixture(scope="module")
def extended(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ext")
    args = ["report", "--set", "extended", "--targets", "6", "--grid", "4", "--out", str(out)]
    assert main([*args, "--solvers", SOLVERS, "--workers", "1"]) == 0
    return out


def test_extended_set_writes_the_suite_and_the_peer_reports(extended: Path) -> None:
    for part in ("rr_limited", "rrr_position"):
        assert (extended / "qp_backends" / part / "report.md").is_file()
    page = (extended / "qp_backends" / "report.md").read_text()
    assert "(rr_limited/report.md)" in page and "(rrr_position/report.md)" in page
    assert "`qp_qpsolvers[backend=daqp,defaults=true]`" in page
    assert "steps taken unclipped" in page
    suite = json.loads((extended / "qp_backends" / "summary.json").read_text())
    assert set(suite["parts"]) == {"rr_limited", "rrr_position"}
    index = (extended / "README.md").read_text()
    for name in ("qp_backends", "peers_rr", "peers_rrr"):
        assert f"[{name}]({name}/report.md)" in index


def test_peer_report_documents_each_adapter(extended: Path) -> None:
    run = json.loads((extended / "peers_rr" / "run.json").read_text())
    entry = next(e for e in run["solvers"] if e["solver"] == "peer:rtb_ik_LM")
    assert entry["config"]["method"] == "peer" and entry["mode"] == "scalar"
    adapter = entry["config"]["adapter"]
    for key in ("limits", "stop", "iteration_cap", "failure_signal", "on_failure", "differs"):
        assert adapter[key]
    text = (extended / "peers_rr" / "report.md").read_text()
    assert "## Peer libraries" in text and "verified, not claimed" in text
    summary = json.loads((extended / "peers_rr" / "summary.json").read_text())
    rtb = summary["solvers"]["peer:rtb_ik_LM"]
    assert rtb["seam_failures"] <= rtb["feasible_failures"]
    assert set(rtb["success_by_guess"]) == {"fixed", "random", "near_legal", "near_illegal", "zero"}


def test_set_with_a_chain_is_bad_input(tmp_path: Path, capsys) -> None:
    assert main(["report", "rr", "--set", "extended", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--set extended" in err[0]


def test_a_named_missing_peer_is_refused_with_the_install_command(monkeypatch) -> None:
    info = dataclasses.replace(PEERS["ikpy"], module="no_such_module_here")
    monkeypatch.setitem(PEERS, "ikpy", info)
    check_installed(("dls", "peer:rtb_ik_LM"))
    with pytest.raises(PeerNotInstalledError) as caught:
        check_installed(("dls", "peer:ikpy", "peer:rtb_ik_LM"))
    assert str(caught.value) == (
        "peer:ikpy needs ikpy, which is not installed: pip install 'ikcompare[peers]'"
    )


def test_seam_rule_on_a_full_circle_joint() -> None:
    """q1 in [-π, π] is a circle; the legal solution's q1 is just below π."""
    chain = make_chain("rr_lim", "RR", [1.0, 0.7], [(-math.pi, math.pi), (0.1, 2.6)])
    model = chain.build()
    q_star = np.array([math.pi - 0.2, 1.0])
    target = model.fk(q_star)[:2]
    sol = closed_form.solve(chain, target, model=model)
    assert len(sol.legal) == 1  # elbow_up breaks the q2 limit
    assert across_seam(chain, sol, np.array([-math.pi + 0.2, 1.0]))  # short way crosses ±π
    assert not across_seam(chain, sol, np.array([0.5, 1.0]))
    assert not across_seam(chain, sol, np.array([math.pi - 0.1, 0.3]))
    box = load_chain("rrr")  # ±2.5: no full-circle joint, nothing is across a seam
    t = box.build().fk(np.array([2.4, -0.3, 0.2]))[:2]
    assert not across_seam(box, closed_form.solve(box, t), np.array([-2.4, 0.0, 0.0]))


def test_seam_failures_are_the_box_solvers_failures(extended: Path) -> None:
    """On rr_limited a box-bound peer fails where the start is across ±π; ikcompare's wrapped
    solvers do not (counted from results.csv, checked against summary.json)."""
    import pandas as pd

    rows = pd.read_csv(extended / "peers_rr" / "results.csv.gz")
    summary = json.loads((extended / "peers_rr" / "summary.json").read_text())
    for solver, v in summary["solvers"].items():
        mine = rows[(rows.solver == solver) & (rows.target_class == "feasible")]
        mine = mine[mine.target_set.isin(["legal", "disc", "special"])]
        failed = mine[~mine.success]
        assert v["feasible_failures"] == len(failed)
        assert v["seam_failures"] == int(failed.across_seam.sum())
    assert summary["solvers"]["qp"]["seam_failures"] == 0


def test_chain_reports_are_named_by_what_they_ran_and_kept_out_of_reports(
    tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)
    small = ["--targets", "4", "--grid", "3", "--workers", "1"]
    assert main(["report", "rr", *small]) == 0
    assert main(["report", "rr", *small, "--limits=-pi:pi,0:2"]) == 0
    assert main(["report", "rr", *small, "--limits=-pi:pi,0:2", "--solvers", "dls"]) == 0
    assert main(["report", "rrr", *small, "--pose", "--solvers", "closed_form"]) == 0
    assert main(["report", "rr", *small, "--name", "mine"]) == 0
    names = sorted(p.name for p in (tmp_path / "ikcompare-reports").iterdir() if p.is_dir())
    assert not (tmp_path / "reports").exists()  # the committed set is written by the default run
    assert "rr" in names and "mine" in names
    hashed = [n for n in names if n.startswith("rr-")]
    assert len(hashed) == 2 and len(set(hashed)) == 2  # other limits, other solvers: other names
    (pose,) = [n for n in names if n.startswith("rrr_pose-")]  # pose, and other solvers
    run = json.loads((tmp_path / "ikcompare-reports" / pose / "run.json").read_text())
    assert run["solvers"] == []  # --solvers closed_form: the closed form only


@pytest.mark.parametrize("name", ["", ".hidden", "a/b", "x" * 65, "sp ace"])
def test_bad_report_names_are_refused(tmp_path: Path, capsys, name: str) -> None:
    assert main(["report", "rr", "--name", name, "--out", str(tmp_path)]) == 2
    assert "--name" in capsys.readouterr().err


STUDY = """[study]
name = "my_arm"
title = "my arm"
chain = "arm.toml"
limits = [[-1.5708, 1.5708], [0.0, 2.618]]
solvers = ["dls", "lm"]
legal_targets = 5
disc_targets = 5
grid = 4
basin_grid = 4
starts = 2
start_targets = 3
zero_start = true
seed = 3
"""


def test_a_study_file_describes_a_report(tmp_path: Path, monkeypatch) -> None:
    (tmp_path / "arm.toml").write_text("[[joint]]\nlength = 0.5\n[[joint]]\nlength = 0.3\n")
    (tmp_path / "study.toml").write_text(STUDY)
    monkeypatch.chdir(tmp_path)
    assert main(["report", "study.toml", "--workers", "1"]) == 0
    run = json.loads((tmp_path / "ikcompare-reports" / "my_arm" / "run.json").read_text())
    assert run["title"] == "my arm" and run["seed"] == 3
    assert [s["solver"] for s in run["solvers"]] == ["dls", "lm"]
    assert run["chain"]["joints"][1]["upper"] == 2.618
    assert run["targets"]["zero_guess"] == [0.0, 0.0]


@pytest.mark.parametrize(
    ("line", "fragment"),
    [
        ("legal_targets = 0", "legal_targets = 0"),
        ("grid = 100000", "grid = 100000"),
        ("solvers = 'dls'", "solvers = 'dls'"),
        ("pose = 'yes'", "pose = 'yes'"),
        ("colour = 1", "unknown key 'colour'"),
        ("solvers = ['magic']", "unknown solver 'magic'"),
        (f"title = '{'x' * 201}'", "title 'xxxxxxxx"),  # a paragraph, not a title
        ('title = "two\\nlines"', "expected one line of at most 200"),  # breaks the heading
    ],
)
def test_bad_study_files_are_bad_input(tmp_path: Path, capsys, line: str, fragment: str) -> None:
    f = tmp_path / "s.toml"
    f.write_text(f'[study]\nname = "x"\nchain = "rr"\n{line}\n')
    assert main(["report", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_a_study_may_name_the_closed_form_as_the_command_line_does(tmp_path: Path) -> None:
    """``closed_form`` in a study's solvers is the ground truth every report has: dropped, as
    ``--solvers`` drops it (alone, or ``[]``: the closed form only); it was refused."""
    for solvers, ran in (('["closed_form", "dls"]', ["dls"]), ('["closed_form"]', []),
                         ("[]", [])):  # fmt: skip
        f = tmp_path / "s.toml"
        body = STUDY.replace('chain = "arm.toml"', 'chain = "rr"').replace("limits", "# limits")
        f.write_text(body.replace('solvers = ["dls", "lm"]', f"solvers = {solvers}"))
        assert main(["report", str(f), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
        run = json.loads((tmp_path / "o" / "my_arm" / "run.json").read_text())
        assert [s["solver"] for s in run["solvers"]] == ran, solvers


def test_the_default_set_is_the_package_study_files() -> None:
    from ikcompare.compare.default_set import default_specs

    names = [s.name for s in default_specs()]
    assert names == [
        "rp", "rr", "rr_limited", "double_pendulum_simple", "rrr_pose", "rrr_position", "ur5",
    ]  # fmt: skip
    committed = Path(__file__).parents[2] / "reports" / "README.md"
    assert all(f"[{n}]({n}/report.md)" in committed.read_text() for n in names)
