"""The benchmark: its rows, its JSON and its verdict tolerance."""

from __future__ import annotations

from ikcompare.bench import bench_json, format_bench, run_bench
from ikcompare.models import load_chain
from ikcompare.models.tolerances import Tolerances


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
