"""``load_chain``: a tip frame applies to a URDF chain only, from every source."""

from __future__ import annotations

from pathlib import Path

import pytest

from ikcompare.cli.main import main
from ikcompare.models import load_chain
from ikcompare.models.exceptions import ChainError


@pytest.mark.parametrize("chain", ["rr", "rrr", "ur5", "double_pendulum_simple"])
def test_a_tip_on_a_preset_or_robot_is_refused(chain: str) -> None:
    with pytest.raises(ChainError, match=r"a tip frame applies to a \.urdf chain only"):
        load_chain(chain, tip="tool0")


@pytest.mark.parametrize("source", ["solve", "report", "study", "case"])
def test_a_tip_on_a_preset_is_exit_2_from_every_source(tmp_path: Path, capsys, source) -> None:
    if source == "solve":
        argv = ["solve", "rr", "--target", "1,0.5", "--tip", "ee"]
    elif source == "report":
        argv = ["report", "rr", "--tip", "ee", "--out", str(tmp_path)]
    elif source == "study":
        (tmp_path / "s.toml").write_text('[study]\nname = "s"\nchain = "rr"\ntip = "ee"\n')
        argv = ["report", str(tmp_path / "s.toml"), "--out", str(tmp_path)]
    else:
        (tmp_path / "c.toml").write_text(
            '[[case]]\nname = "c"\nchain = "rr"\ntip = "ee"\ntarget = [1.2, 0.4]\n'
            'expect_class = "feasible"\nexpect_branches = ["elbow_down", "elbow_up"]\n'
        )
        argv = ["cases", str(tmp_path / "c.toml")]
    assert main(argv) == 2
    assert "tip frame applies to a .urdf chain only" in capsys.readouterr().err
