"""A locked joint (lower = upper) is allowed (DEFINITIONS.md): every command works with one."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ikcompare.cli.main import main
from ikcompare.compare.nearest_legal import nearest_legal
from ikcompare.models import load_chain
from ikcompare.solvers import closed_form

LOCKED = {"rr": "1:1,0:1", "rp": "0.3:0.3,-0.2:0.2", "rrr": "-2.5:2.5,0.7:0.7,-1:1"}
#: Targets: feasible within the locked limits, limit-blocked, unreachable.
TARGETS = {"rr": ["0.5,0.5", "1.5,0.2", "3,3"], "rp": ["1.5,0.46", "0.2,0.9", "9,0"],
           "rrr": ["1.2,0.6", "-0.2,0.1", "4,0"]}  # fmt: skip


@pytest.mark.parametrize("chain", sorted(LOCKED))
@pytest.mark.parametrize("k", range(3))
def test_solve_with_a_locked_joint(chain: str, k: int, capsys) -> None:
    target = TARGETS[chain][k]
    argv = ["solve", chain, f"--target={target}", f"--limits={LOCKED[chain]}", "--json",
            "--solvers", "closed_form,dls,qp,lm,lsq,gn"]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    doc = json.loads(capsys.readouterr().out)
    assert {r["solver"] for r in doc["results"]} == {"dls", "qp", "lm", "lsq", "gn"}
    if doc["target_class"] != "feasible":
        near = doc["nearest_legal"]
        assert near["closest_legal_distance"] >= 0.0
        limits = [tuple(map(float, p.split(":"))) for p in LOCKED[chain].split(",")]
        for v, (lo, hi) in zip(near["closest_legal_q"], limits, strict=True):
            assert lo - 1e-12 <= v <= hi + 1e-12


def test_the_nearest_legal_pose_holds_the_locked_joint() -> None:
    chain = load_chain("rr").with_limits([(1.0, 1.0), (0.0, 1.0)])
    model = chain.build()
    br = closed_form.solve(model, (0.5, 0.5))
    assert br.target_class == "limit_blocked"
    near = nearest_legal(chain, model, br.target)
    assert near["closest_legal_q"][0] == 1.0


def test_report_cases_and_bench_with_a_locked_joint(tmp_path: Path, capsys) -> None:
    argv = ["report", "rr", "--limits=1:1,0:1", "--targets", "4", "--grid", "2",
            "--solvers", "dls,qp,lsq", "--workers", "1", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    (folder,) = list(tmp_path.iterdir())
    assert (folder / "results.csv.gz").is_file()
    case = tmp_path / "c.toml"
    case.write_text(
        '[[case]]\nname = "locked q1"\nchain = "rr"\nlimits = [[1.0, 1.0], [0.0, 1.0]]\n'
        'target = [0.5, 0.5]\nexpect_class = "limit_blocked"\nexpect_branches = []\n'
    )
    assert main(["cases", str(case)]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out
    argv = ["bench", "rr", "--limits=1:1,0:1", "--targets", "50", "--scalar-targets", "3",
            "--solvers", "dls,qp", "--json"]  # fmt: skip
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)
