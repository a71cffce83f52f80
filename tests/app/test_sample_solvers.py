"""Sample solvers (run on the first targets only) and the QP agreement finding."""

from __future__ import annotations

import dataclasses
import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from ikcompare.cli.main import main
from ikcompare.compare.plan import CHUNK, RunSpec
from ikcompare.compare.run import run
from ikcompare.compare.study import StudyFileError, parse_study
from ikcompare.models import load_chain
from ikcompare.models.exceptions import SolverError
from ikcompare.publish import publish
from ikcompare.report.agreement import qp_agreement
from ikcompare.report.findings import findings
from ikcompare.results.csv_io import read_table
from ikcompare.results.map_io import read_map
from ikcompare.results.rows import ResultRow, TimingRow

MAIN = ("dls", "qp", "qp[backend=osqp]")
SAMPLED = ("qp_qpsolvers[backend=osqp]",)


def spec(**kw) -> RunSpec:
    base = dict(n_legal=8, n_disc=8, grid=4, basin_grid=3, n_random=1, basin_targets=1,
                starts=3, start_targets=2, sample_targets=3)  # fmt: skip
    base.update(kw)
    return RunSpec("rr_limited", load_chain("rr_limited"), MAIN, **base)


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> tuple[Path, Path]:
    """The same run without and with a sample solver, published."""
    out = tmp_path_factory.mktemp("sample")
    plain = spec()
    with_sample = spec(sampled=SAMPLED)
    a = publish(plain, run(plain, workers=1, progress=False), out / "a" / "rr_limited", ["t"])
    b = publish(with_sample, run(with_sample, workers=2, progress=False), out / "b" / "rr", ["t"])
    return a, b


def test_sample_rows_follow_the_main_rows_which_do_not_change(folders) -> None:
    a, b = folders
    plain = read_table(a / "results.csv.gz", ResultRow, index="row")
    both = read_table(b / "results.csv.gz", ResultRow, index="row")
    n = len(plain)
    main_part = gzip.decompress((a / "results.csv.gz").read_bytes()).splitlines()
    lines = gzip.decompress((b / "results.csv.gz").read_bytes()).splitlines()
    assert lines[: n + 1] == main_part  # byte-identical
    tail = both["solver"][n:]
    assert set(tail.tolist()) == set(SAMPLED) and SAMPLED[0] not in both["solver"][:n]
    # the sample: every initial guess of the first 3 targets, in the main rows' item order
    first = np.unique(plain["target_id"])[:3]
    dls = plain["solver"] == "dls"
    items = [(t, g) for t, g in zip(plain["target_id"][dls], plain["guess"][dls], strict=True)
             if t in first]  # fmt: skip
    assert list(zip(both["target_id"][n:].tolist(), both["guess"][n:].tolist(), strict=True)) == [
        (int(t), str(g)) for t, g in items
    ]
    assert both["success"][n:].all()  # the sample targets are legal: OSQP solves them


def test_sample_solvers_are_timed_with_the_others_and_absent_from_the_maps(folders) -> None:
    _, b = folders
    rows = read_table(b / "results.csv.gz", ResultRow, index="row")
    lat = read_table(b / "latency.csv", TimingRow)
    timed = set(rows["solver"][lat["row"]].tolist())
    assert timed == {*MAIN, *SAMPLED}
    run_json = json.loads((b / "run.json").read_text())
    entries = {e["solver"]: e for e in run_json["solvers"]}
    assert entries[SAMPLED[0]]["sample_targets"] == 3
    assert all(entries[s]["sample_targets"] is None for s in MAIN)
    for m in run_json["maps"]:
        assert SAMPLED[0] not in read_map(b / m["file"], m["kind"]).outcomes
    md = (b / "report.md").read_text()
    assert "on the sample (the first 3 targets)" in md


def test_the_agreement_finding_counts_the_shared_runs(folders) -> None:
    _, b = folders
    summary = json.loads((b / "summary.json").read_text())
    agree = summary["qp_agreement"]
    assert set(agree) == {"qp[backend=osqp]", SAMPLED[0]}
    rows = read_table(b / "results.csv.gz", ResultRow, index="row")
    n_qp = int((rows["solver"] == "qp").sum())
    assert agree["qp[backend=osqp]"]["runs"] == n_qp  # every run of qp
    assert agree[SAMPLED[0]]["runs"] == int((rows["solver"] == SAMPLED[0]).sum())
    for a in agree.values():  # the same QP, solved two ways: the same answers
        assert a["success_reference_only"] == a["success_other_only"] == 0
        assert a["same_branch"] == 1.0 and a["max_dq"] < 1e-6
    md = (b / "report.md").read_text()
    assert f"`{SAMPLED[0]}` agrees with `qp` (the exact box QP) on the sample" in md
    # a sample solver is never best, fastest or recommended, even at 100 %
    best = [line for line in md.splitlines() if "Best one-start" in line or "One start" in line]
    assert best and all(SAMPLED[0] not in line for line in best)


def test_a_disagreement_is_counted_and_said(folders) -> None:
    _, b = folders
    rows = read_table(b / "results.csv.gz", ResultRow, index="row")
    run_json = json.loads((b / "run.json").read_text())
    k = int(np.flatnonzero((rows["solver"] == "qp[backend=osqp]") & rows["success"])[0])
    rows["success"][k] = False
    q = rows["q"]
    j = int(np.flatnonzero((rows["solver"] == "qp[backend=osqp]") & rows["success"])[0])
    q[j, 1] += 0.25
    agree = qp_agreement(rows, run_json)["qp[backend=osqp]"]
    assert agree["success_reference_only"] == 1 and agree["success_other_only"] == 0
    assert agree["max_dq"] == pytest.approx(0.25, abs=1e-6)
    summary = {"solvers": {s: {"success_rate_feasible": None} for s in MAIN}}
    summary["qp_agreement"] = {"qp[backend=osqp]": agree}
    lines = findings(summary | {"solvers": _solvers()}, run_json["solvers"])
    assert any("`qp[backend=osqp]` disagrees with `qp`" in line for line in lines)


def _solvers() -> dict:
    one = {
        "success_rate_feasible": 1.0, "feasible_runs": 10, "time_shgeom_us": 1.0,
        "correct_rejection_rate": 1.0, "infeasible_runs": 1, "false_successes": 0,
        "violations_above_tol": 0, "failure_causes": {},
    }  # fmt: skip
    return {s: dict(one) for s in (*MAIN, *SAMPLED)}


def test_a_baseline_qp_is_not_compared(folders) -> None:
    _, b = folders
    rows = read_table(b / "results.csv.gz", ResultRow, index="row")
    run_json = json.loads((b / "run.json").read_text())
    for e in run_json["solvers"]:
        if e["solver"] == "qp[backend=osqp]":
            e["baseline"] = "for the test"
    assert set(qp_agreement(rows, run_json)) == {SAMPLED[0]}
    without_qp = dict(run_json, solvers=[e for e in run_json["solvers"] if e["solver"] != "qp"])
    assert qp_agreement(rows, without_qp) == {}


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"sampled": ("qp",)}, "both a solver and a sample solver"),
        ({"sample_targets": 0}, "sample targets 0 out of range"),
        ({"sample_targets": CHUNK + 1}, f"expected 1 to {CHUNK}"),
        ({"sampled": ("no_such_solver",)}, "no_such_solver"),
    ],
)
def test_bad_sample_settings_are_refused(change, words) -> None:
    with pytest.raises(SolverError, match=words):
        _ = dataclasses.replace(spec(), **change).configs


def test_study_keys_and_their_defaults() -> None:
    def study(body: str) -> RunSpec:
        text = f'[study]\nname = "s"\nchain = "rr_limited"\n{body}'
        return parse_study(text.encode(), "s.toml", Path("."))

    assert study("").sampled == ("qp_qpsolvers[backend=osqp]",)  # beside the default solvers
    assert study('solvers = ["dls"]').sampled == ()  # the solvers named, and no others
    s = study('solvers = ["dls"]\nsample_solvers = ["lsq"]\nsample_targets = 7')
    assert (s.sampled, s.sample_targets) == (("lsq",), 7)
    with pytest.raises(StudyFileError, match="sample_targets"):
        study("sample_targets = 0")
    with pytest.raises(StudyFileError, match="sample_solvers"):
        study('sample_solvers = "lsq"')


def test_cli_sample_solvers(tmp_path: Path, capsys) -> None:
    args = ["report", "rp", "--targets", "3", "--grid", "2", "--workers", "1", "--out"]
    assert main([*args, str(tmp_path / "a"), "--solvers", "dls", "--sample-solvers", "lsq"]) == 0
    folder = next((tmp_path / "a").glob("*/run.json")).parent
    run_json = json.loads((folder / "run.json").read_text())
    rows = read_table(folder / "results.csv.gz", ResultRow, index="row")
    n_targets = len(set(rows["target_id"][rows["solver"] == "lsq"].tolist()))
    assert 0 < n_targets <= 20  # the targets there are, up to the default 20
    assert [(e["solver"], e["sample_targets"]) for e in run_json["solvers"]] == [
        ("dls", None),
        ("lsq", n_targets),
    ]
    assert main([*args, str(tmp_path / "b"), "--sample-solvers", ""]) == 0
    run_json = json.loads(next((tmp_path / "b").glob("*/run.json")).read_text())
    assert all(e["sample_targets"] is None for e in run_json["solvers"])
    capsys.readouterr()
    assert main([*args, str(tmp_path / "c"), "--solvers", "dls", "--sample-solvers", "dls"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "both a solver and a sample solver" in err[0]
