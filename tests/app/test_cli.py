"""The command line: the solve JSON contract, tables, and bad input (exit 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from ikcompare.cli.main import main


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_solve_json_rr_with_limits(capsys) -> None:
    code, out, _ = run_cli(
        capsys, "solve", "rr", "--target", "1.2,0.4", "--limits=-3.1416:3.1416,0.1:2.6", "--json"
    )
    assert code == 0
    doc = json.loads(out)
    assert doc["target_class"] == "feasible" and doc["boundary"] is False
    assert doc["chain"]["joints"][1]["lower"] == 0.1
    labels = {b["label"]: b for b in doc["branches"]}
    assert set(labels) == {"elbow_down", "elbow_up"}
    assert labels["elbow_down"]["within_limits"] is True
    assert labels["elbow_up"]["within_limits"] is False
    assert all(b["fk_error"] <= 1e-12 for b in doc["branches"])
    # the default solvers: closed_form, dls, qp; each result carries its resolved config
    assert [r["solver"] for r in doc["results"]] == ["dls", "qp"]
    assert [r["config"]["method"] for r in doc["results"]] == ["dls", "qp"]
    assert all(r["success"] and r["branch"] == "elbow_down" for r in doc["results"])
    code, out, _ = run_cli(capsys, "solve", "rr", "--target", "1.2,0.4", "--solvers",
                           "closed_form", "--json")  # fmt: skip
    assert code == 0 and json.loads(out)["results"] == []


def test_solve_json_with_solvers(capsys) -> None:
    code, out, _ = run_cli(
        capsys,
        "solve", "rr", "--target", "1.2,0.4", "--limits=-3.1416:3.1416,0.1:2.6",
        "--q0", "0.8,-1.0", "--solvers", "closed_form,dls,dls_nolimits,qp,qp_qpsolvers", "--json",
    )  # fmt: skip
    assert code == 0
    doc = json.loads(out)
    res = {r["solver"]: r for r in doc["results"]}
    assert res["qp"]["success"] and res["qp"]["branch"] == "elbow_down"
    assert res["qp_qpsolvers"]["success"] and res["qp_qpsolvers"]["branch"] == "elbow_down"
    assert res["dls"]["success"] and res["dls"]["branch"] == "elbow_down"
    # the limit-unaware DLS converges onto the illegal branch, and claims success
    nolim = res["dls_nolimits"]
    assert nolim["status"] == "converged" and not nolim["within_limits"]
    assert nolim["claimed_success"] and not nolim["success"]
    assert nolim["branch"] == "elbow_up"
    for r in doc["results"]:
        for key in ("q0", "status", "claimed_success", "success", "q", "error", "within_limits",
                    "max_limit_violation", "iterations", "time_us", "branch"):  # fmt: skip
            assert key in r


def test_solve_table(capsys) -> None:
    code, out, _ = run_cli(capsys, "solve", "rrr", "--target", "1.2,0.6,0.5", "--solvers", "dls")
    assert code == 0
    assert "elbow_down" in out and "elbow_up" in out and "dls" in out


def test_chains_lists_presets_and_robots(capsys) -> None:
    code, out, _ = run_cli(capsys, "chains")
    assert code == 0
    for name in ("rp", "rr", "rrr", "asr_twodof", "double_pendulum_simple", "ur5"):
        assert name in out


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["solve", "rr", "--target", "nan,1"], "'nan' is not a finite number"),
        (["solve", "rr", "--target", "1,inf"], "'inf' is not a finite number"),
        (["solve", "rr", "--target", "1"], "has 1 values"),
        (["solve", "rrr", "--target", "0.5,0.5,1e300"], "expected |phi| <= 1e+06 rad"),
        (["solve", "rr", "--target", "a,b"], "'a' is not a number"),
        (["solve", "nosuch", "--target", "1,1"], "unknown chain 'nosuch'"),
        (["solve", "rr", "--target", "1,1", "--lengths", "1,-1"], "length = -1.0"),
        (["solve", "rr", "--target", "1,1", "--lengths", "1,0"], "length = 0.0"),
        (["solve", "rr", "--target", "1,1", "--limits=1:0,0:1"], "above upper limit"),
        (["solve", "rr", "--target", "1,1", "--limits=1"], "is not lo:hi"),
        (["solve", "rr", "--target", "1,1", "--solvers", "magic"], "unknown solver 'magic'"),
        (["solve", "rr", "--target", "1,1", "--solvers", "qp_qpsolvers", "--qp-solver", "zz"],
         "unknown QP backend"),
        (["solve", "rr", "--target", "1,1", "--q0", "1,2,3", "--solvers", "dls"], "has 3 values"),
        (["solve", "/no/such.toml", "--target", "1,1"], "does not exist"),
        (["solve", "/no/such.urdf", "--tip", "x", "--target", "1,1"], "does not exist"),
        (["solve", "rr", "--target", "1,1", "--damping", "odd", "--solvers", "dls"], "damping"),
        (["solve", "rr"], "required"),
        (["frobnicate"], "invalid choice"),
        (["report", "rr", "--targets", "2", "--grid", "2", "--out", "/dev/null/x"], "cannot use"),
        (["report", "rr", "--targets", "0"], "--targets = 0"),
        (["report", "nosuch"], "unknown chain 'nosuch'"),
        (["report", "rr", "--solvers", "dls,nope"], "unknown solver 'nope'"),
        (["report", "rr", "--solvers", "dls,qp,dls"], "solver 'dls' is given twice"),
        (["solve", "rr", "--target", "1,1", "--solvers", "qp,qp"], "solver 'qp' is given twice"),
        (["bench", "rr", "--targets", "-1"], "--targets = -1"),
        (["cases"], "give a FILE.toml or --builtin"),
        (["cases", "/no/cases.toml"], "does not exist"),
    ],
)  # fmt: skip
def test_bad_input_exits_2_with_one_line(capsys, argv, fragment: str) -> None:
    with pytest.raises(SystemExit) as info:
        code = main(argv)
        raise SystemExit(code)
    out, err = capsys.readouterr()
    assert info.value.code == 2
    assert out == ""
    assert fragment in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_negative_numbers_after_options(capsys) -> None:
    code, out, _ = run_cli(capsys, "solve", "rr", "--target", "-1.2,0.4", "--json")
    assert code == 0
    assert json.loads(out)["target"] == [-1.2, 0.4]
    code, out, _ = run_cli(
        capsys, "solve", "rr", "--target", "-pi/4,0.5", "--limits", "-pi:pi,0:pi", "--json"
    )
    assert code == 0
    assert json.loads(out)["chain"]["joints"][0]["lower"] == pytest.approx(-3.141592653589793)


def test_module_entry_point_and_clean_stdout() -> None:
    """``python -m ikcompare``: only JSON on stdout, even with the OSQP solvers."""
    proc = subprocess.run(
        [sys.executable, "-m", "ikcompare", "solve", "rr", "--target", "0.9,0.9",
         "--solvers", "qp,qp_osqp,qp_qpsolvers", "--json"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert len(doc["results"]) == 3


def test_deg_is_the_same_solve_in_degrees(capsys) -> None:
    """--deg converts the target's φ, revolute limits and q0 in, and q and φ out."""
    import math as m

    rad = ["solve", "rrr", "--target", f"1.2,0.4,{m.pi / 2!r}", "--json",
           "--limits=-2:2,-2:2,-2:2", "--q0", "0.1,0.2,0.3", "--solvers", "dls"]  # fmt: skip
    deg = ["solve", "rrr", "--target", "1.2,0.4,90", "--json", "--deg",
           f"--limits={m.degrees(-2)!r}:{m.degrees(2)!r},{m.degrees(-2)!r}:{m.degrees(2)!r},"
           f"{m.degrees(-2)!r}:{m.degrees(2)!r}",
           "--q0", f"{m.degrees(0.1)!r},{m.degrees(0.2)!r},{m.degrees(0.3)!r}",
           "--solvers", "dls"]  # fmt: skip
    assert main(rad) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(deg) == 0
    b = json.loads(capsys.readouterr().out)
    assert a["target"] == pytest.approx(b["target"])
    assert a["results"][0]["q"] == pytest.approx(b["results"][0]["q"], abs=1e-9)
    text = ["solve", "rrr", "--target", "1.2,0.4,90", "--deg", "--solvers", "dls"]
    assert main(text) == 0
    out = capsys.readouterr().out
    assert "phi 90 deg" in out and "(deg, m)" in out


def test_world_targets_are_mapped_into_the_plane_or_refused(capsys) -> None:
    """double_pendulum_simple turns about X: its plane is x = 0.025 (URDF)."""
    argv = ["solve", "double_pendulum_simple", "--world", "0.025,0.1,0.15", "--json"]
    assert main([*argv, "--solvers", "dls"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["target"] == pytest.approx([0.1, 0.15])  # 2-D x = world y, 2-D y = world z
    assert doc["world"]["target"] == pytest.approx([0.025, 0.1, 0.15])
    assert doc["results"][0]["success"]
    assert doc["world"]["results"][0] == pytest.approx([0.025, 0.1, 0.15], abs=1e-6)
    assert main(["solve", "double_pendulum_simple", "--world", "0.2,0.1,0.15"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "0.175 m off the plane" in err[-1]
    assert main(["solve", "rr", "--world", "1,0"]) == 2
    assert "expected X,Y,Z" in capsys.readouterr().err
