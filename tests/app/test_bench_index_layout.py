"""The benchmark's rows and JSON, the report index, the verdict tolerance everywhere, layout."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ikcompare.bench import bench_json, format_bench, run_bench
from ikcompare.cases import builtin_cases, run_case
from ikcompare.models import load_chain
from ikcompare.models.tolerances import Tolerances
from ikcompare.report.index import index

ROOT = Path(__file__).resolve().parents[2]


def test_bench_rows_json_and_success_tolerance() -> None:
    chain = load_chain("rr_limited")
    results = run_bench([chain], 300, 0, ["dls", "qp[tol=1e-3]", "qp[backend=osqp]"],
                        scalar_targets=30)  # fmt: skip
    doc = bench_json(results)
    rows = {(r["solver"], r["mode"]): r for r in doc["rr_limited"]}
    assert {("closed_form", "scalar"), ("closed_form", "batch"), ("dls", "batch"),
            ("dls", "scalar"), ("qp[backend=osqp]", "scalar")} <= set(rows)  # fmt: skip
    assert ("qp[backend=osqp]", "batch") not in rows  # OSQP runs per target only
    assert rows[("dls", "scalar")]["targets"] == 30 and rows[("dls", "batch")]["targets"] == 300
    for r in doc["rr_limited"]:
        assert set(r) == {"solver", "mode", "targets", "us_per_target_p50", "success"}
        assert r["us_per_target_p50"] > 0
    assert rows[("dls", "scalar")]["success"] >= 0.9
    assert abs(rows[("dls", "batch")]["success"] - rows[("dls", "scalar")]["success"]) < 0.1
    # a solver stopped at 1e-3 is not a success at the default 1e-6 verdict ...
    assert rows[("qp[tol=1e-3]", "batch")]["success"] < 0.5
    # ... and is at a 1e-3 verdict
    loose = run_bench([chain], 30, 0, ["qp[tol=1e-3]"], tolerances=Tolerances(success=1e-3),
                      scalar_targets=30)  # fmt: skip
    assert {(r["solver"], r["mode"]): r for r in bench_json(loose)["rr_limited"]}[
        ("qp[tol=1e-3]", "scalar")
    ]["success"] >= 0.9
    rrr = bench_json(run_bench(["rrr"], 200, 0, ["dls"], scalar_targets=20, grid_targets=5))
    names = {(r["solver"], r["mode"]) for r in rrr["rrr"]}
    assert {("closed_form (family)", "batch"), ("closed_form (family)", "scalar"),
            ("closed_form (family, grid reference)", "scalar")} <= names  # fmt: skip
    text = format_bench(results, 300, 0, Tolerances(), [], 30)
    assert "qp[tol=1e-3]" in text and "<= 1e-06" in text


def test_cases_success_tolerance_changes_the_verdict() -> None:
    case = next(c for c in builtin_cases() if c.expect_class == "feasible")
    strict = run_case(case, {"tol": 1e-3})
    assert not strict.passed  # dls_restarts stops at 1e-3: no verified success at 1e-6
    assert any("required success missing" in f for f in strict.failures)
    assert run_case(case, {"tol": 1e-3}, Tolerances(success=1e-2)).passed


def test_report_index_lists_every_report_with_its_headline() -> None:
    per = {"dls": {"success_rate_feasible": 0.5}, "qp": {"success_rate_feasible": None}}
    summaries = {"a": {"solvers": per}, "b": {"solvers": {}}}
    text = index([("a", "first", summaries["a"]), ("b", "second", summaries["b"])])
    lines = text.splitlines()
    assert "| [a](a/report.md) | first | dls 50.0 %, qp – |" in lines
    assert "| [b](b/report.md) | second |  |" in lines
    assert lines[0] == "# Reports"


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


@pytest.mark.skipif(not (ROOT / "pyproject.toml").is_file(), reason="needs the source tree")
def test_non_editable_install_imports_from_the_repository_root(tmp_path: Path) -> None:
    """After ``pip install .``, ``import ikcompare.solvers`` works from the repo root."""
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
         "--disable-pip-version-check", "--target", str(target), str(ROOT)],
        check=True, capture_output=True,
    )  # fmt: skip
    code = (
        "import ikcompare.solvers, ikcompare.models, ikcompare.cli.main as m, ikcompare; "
        "print(ikcompare.__file__)"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().startswith(str(target))
