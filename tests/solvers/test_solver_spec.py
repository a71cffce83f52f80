"""Solver specs: the one bound on a solver list holds from every source."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ikcompare.cli.main import main
from ikcompare.compare.plan import RunSpec
from ikcompare.models import load_chain
from ikcompare.models.exceptions import IKCompareError
from tests.app.test_cases import GOOD

MANY = ["dls"] * 101


@pytest.mark.parametrize("source", ["--solvers", "study", "case file", "RunSpec"])
def test_the_solver_list_bound_holds_from_every_source(tmp_path: Path, capsys, source) -> None:
    expected = "101 entries: expected at most 100"
    if source == "RunSpec":
        with pytest.raises(IKCompareError, match=expected):
            RunSpec("x", load_chain("rr"), tuple(MANY))
        return
    if source == "--solvers":
        argv = ["report", "rr", "--solvers", ",".join(MANY), "--out", str(tmp_path)]
    elif source == "study":
        file = tmp_path / "s.toml"
        file.write_text(f'[study]\nname = "s"\nchain = "rr"\nsolvers = {json.dumps(MANY)}\n')
        argv = ["report", str(file), "--out", str(tmp_path)]
    else:
        file = tmp_path / "c.toml"
        file.write_text(GOOD + f"solvers = {json.dumps(MANY)}\nrequire_success = []\n")
        argv = ["cases", str(file)]
    assert main(argv) == 2
    assert expected in capsys.readouterr().err
