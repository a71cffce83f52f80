"""The suite page's findings, on a synthetic part."""

from __future__ import annotations

from ikcompare.report.suite_page import suite_findings


def _entry(spec: str, defaults: bool = False) -> dict:
    return {"solver": spec, "config": {"options": {"defaults": defaults}}}


def _solver(rate: float, out: int = 0, time: float = 10.0, causes=None) -> dict:
    return {
        "success_rate_feasible": rate,
        "feasible_runs": 1000,
        "violations_above_tol": out,
        "time_us": {"p50": time},
        "failure_causes": causes or {},
    }


def test_a_part_says_which_backend_leaves_the_limits_which_stalls_and_which_is_fastest() -> None:
    run = {"solvers": [_entry("qp"), _entry("osqp"), _entry("osqp_d", True),
                       _entry("highs_d", True), _entry("slow")]}  # fmt: skip
    summ = {
        "solvers": {
            "qp": _solver(1.0, time=50.0),
            "osqp": _solver(1.0, time=40.0),
            "slow": _solver(0.97, time=5.0),
            "osqp_d": _solver(0.997, out=78),
            "highs_d": _solver(0.354, causes={"stalled (local minimum)": 600, "other": 2}),
        }
    }
    text = suite_findings(run, summ)
    assert text[0] == (
        "At ikcompare's settings success ranges from 97.0 % (`slow`) to 100.0 % (`qp`, `osqp`)."
    )
    assert text[1].startswith("Fastest at the best success: `osqp`, 40 µs")  # not `slow`
    assert "leave the limits: `osqp_d` (78 runs)" in text[2]
    assert text[3].startswith("`highs_d` at its own defaults reaches 35.4 %")
    assert "stalled (local minimum)" in text[3]
    same = {"solvers": {k: _solver(1.0) for k in ("qp", "osqp")}}
    assert suite_findings({"solvers": run["solvers"][:2]}, same)[0] == (
        "At ikcompare's settings every backend reaches 100.0 %."
    )


def test_backends_within_the_throughput_tie_are_named_as_fast() -> None:
    run = {"solvers": [_entry("qp"), _entry("osqp"), _entry("daqp")]}
    summ = {
        "solvers": {
            "qp": _solver(1.0, time=23.0),
            "osqp": _solver(1.0, time=8.4),
            "daqp": _solver(1.0, time=8.0),
        }
    }
    text = suite_findings(run, summ)
    assert text[1] == (
        "Fastest at the best success: `daqp`, 8 µs per target (median throughput); "
        "as fast (within 10 %): `osqp` (8 µs)."
    )
