"""``ikcompare report``: named peers that are missing are bad input; ``--deg`` limits."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from ikcompare.cli.main import main
from ikcompare.solvers.peers.registry import PEERS


@pytest.fixture
def no_pink(monkeypatch) -> None:
    """pink as if it were not installed."""
    monkeypatch.setitem(PEERS, "pink", dataclasses.replace(PEERS["pink"], module="no_such_mod"))


@pytest.mark.parametrize(
    "argv",
    [
        ["report", "--set", "extended"],
        ["report", "--set", "all"],
        ["report", "rr", "--solvers", "dls,peer:pink"],
        ["solve", "rr", "--target", "1,0.5", "--solvers", "dls,peer:pink"],
        ["bench", "rr", "--solvers", "peer:pink"],
    ],
    ids=["extended", "all", "report", "solve", "bench"],
)
def test_a_missing_peer_is_exit_2_with_the_install_command(
    tmp_path: Path, capsys, no_pink, argv: list[str]
) -> None:
    out_dir = ["--out", str(tmp_path / "out")] if argv[0] == "report" else []
    assert main([*argv, *out_dir]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert "pin-pink, which is not installed: pip install 'ikcompare[peers]'" in err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_deg_limits_give_the_radian_report(tmp_path: Path) -> None:
    base = ["report", "rr", "--targets", "4", "--grid", "2", "--solvers", "dls", "--workers", "1"]
    assert main([*base, "--limits=-pi:pi,0.1:5*pi/6", "--name", "rad", "--out", str(tmp_path)]) == 0
    assert main([*base, "--deg", "--limits=-180:180,5.729577951308232:150", "--name", "deg",
                 "--out", str(tmp_path)]) == 0  # fmt: skip
    rad = json.loads((tmp_path / "rad" / "run.json").read_text())["chain"]
    deg = json.loads((tmp_path / "deg" / "run.json").read_text())["chain"]
    for a, b in zip(rad["joints"], deg["joints"], strict=True):
        assert a["lower"] == pytest.approx(b["lower"], abs=1e-15)
        assert a["upper"] == pytest.approx(b["upper"], abs=1e-15)


def test_report_records_and_applies_the_success_tolerance(tmp_path: Path) -> None:
    from ikcompare.cli.main import main

    args = ["report", "rr_limited", "--targets", "6", "--grid", "3", "--solvers", "dls,qp",
            "--name", "rr_limited", "--workers", "1", "--tol", "1e-3"]  # fmt: skip
    assert main([*args, "--out", str(tmp_path / "strict")]) == 0
    assert main([*args, "--out", str(tmp_path / "loose"), "--success-tol", "1e-2"]) == 0
    strict = json.loads((tmp_path / "strict/rr_limited/summary.json").read_text())
    loose = json.loads((tmp_path / "loose/rr_limited/summary.json").read_text())
    run = json.loads((tmp_path / "loose/rr_limited/run.json").read_text())
    assert run["tolerances"]["success"] == 1e-2 and loose["tolerances"]["success"] == 1e-2
    assert run["common_options"] == {"tol": 1e-3}
    assert [s["config"]["loop"]["tol"] for s in run["solvers"]] == [1e-3, 1e-3]
    for s in ("dls", "qp"):
        assert strict["solvers"][s]["success_rate_feasible"] < 0.5
        assert loose["solvers"][s]["success_rate_feasible"] > 0.9
    assert "≤ 0.01 (m, rad)" in (tmp_path / "loose/rr_limited/report.md").read_text()
