"""``ikcompare solve``: it echoes the chain and q0 it used, warns on an illegal q0, and skips
a peer that cannot take the target."""

from __future__ import annotations

import json

from ikcompare.cli.main import main


def test_solve_echoes_the_effective_chain_and_q0(capsys) -> None:
    assert main(["solve", "rr", "--target", "1.2,0.4", "--limits=-pi:pi,0.1:2.6",
                 "--lengths", "1,0.7", "--q0", "0.8,1.0", "--solvers", "dls"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "used   lengths [1, 0.7] m; limits [-3.14159:3.14159, 0.1:2.6] (rad" in out
    assert "q0     [ 0.800000,  1.000000]" in out
    assert main(["solve", "rr", "--target", "1.2,0.4", "--solvers", "dls", "--deg",
                 "--limits=-180:180,10:150"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "limits [-180:180, 10:150] (deg" in out and "(the fixed start" in out


def test_solve_warns_on_one_line_when_q0_is_outside_the_limits(capsys) -> None:
    argv = ["solve", "rr", "--target", "1.2,0.4", "--limits=-pi:pi,0.1:2.6", "--q0", "0,-1",
            "--solvers", "dls", "--json"]  # fmt: skip
    assert main(argv) == 0
    out, err = capsys.readouterr()
    warnings = [ln for ln in err.splitlines() if "warning" in ln]
    assert len(warnings) == 1 and "q0 = [0.0, -1.0] is 1.1 outside the limits" in warnings[0]
    doc = json.loads(out)
    assert doc["q0"] == [0.0, -1.0] and doc["q0_given"] is True


def test_a_pose_target_skips_a_position_only_peer_and_solves_the_rest(capsys) -> None:
    argv = ["solve", "rrr", "--target", "1.2,0.6,0.5", "--solvers", "dls,peer:ikpy,qp",
            "--json"]  # fmt: skip
    assert main(argv) == 0
    out, err = capsys.readouterr()
    doc = json.loads(out)
    assert [r["solver"] for r in doc["results"]] == ["dls", "qp"]
    assert doc["skipped"][0]["solver"] == "peer:ikpy"
    lines = [ln for ln in err.splitlines() if "skipped" in ln]
    assert len(lines) == 1 and "takes position targets (x, y) only" in lines[0]


def test_a_position_target_skips_a_pose_only_peer_and_pose_peers_solve_poses(capsys) -> None:
    argv = ["solve", "rrr", "--target", "1.2,0.6", "--solvers", "dls,peer:trac_ik", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["skipped"] == [{"solver": "peer:trac_ik", "why": "takes pose targets (x, y, phi) "
                               "only, and the target is a position (x, y)"}]  # fmt: skip
    argv = ["solve", "rrr", "--target", "1.2,0.6,0.5", "--solvers",
            "peer:rtb_ik_LM,peer:pink,peer:mink,peer:trac_ik", "--json"]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [r["success"] for r in doc["results"]] == [True] * 4 and "skipped" not in doc


def test_each_result_says_which_loop_ran_it(capsys) -> None:
    """``path``: the written-out kernel where it covers the options, else the general loop
    (Pinocchio's kinematics in the loop, the bounded least squares; ``initial``'s pull on a
    position), null for a peer library; the text table shows it too."""
    expected = {
        "dls": "kernel",
        "dls_sigma": "kernel",
        "dls[kinematics=pinocchio]": "general",
        "lsq": "general",
        "qp[backend=daqp]": "kernel",
        "peer:rtb_ik_LM": None,
    }
    argv = ["solve", "rrr", "--target", "1.2,0.5,0.3", "--solvers", ",".join(expected)]
    assert main([*argv, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    paths = {r["solver"]: r["path"] for r in doc["results"]}
    assert paths == expected
    position = ["solve", "rrr", "--target", "1.2,0.5", "--json", "--solvers"]
    assert main([*position, "dls_sigma,dls[secondary=initial]"]) == 0
    got = {r["solver"]: r["path"] for r in json.loads(capsys.readouterr().out)["results"]}
    assert got == {"dls_sigma": "kernel", "dls[secondary=initial]": "general"}
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    header = next(ln for ln in lines if ln.startswith("solver "))
    assert header.split()[-2:] == ["path", "branch"]
    row = {ln.split()[0]: ln.split() for ln in lines if ln.split() and ln.split()[0] in paths}
    assert row["dls"][8] == "kernel" and row["dls[kinematics=pinocchio]"][8] == "general"
    assert row["peer:rtb_ik_LM"][8] == "-"
