"""The Findings rules, on a synthetic summary, and the failure causes on synthetic rows."""

from __future__ import annotations

from ikcompare.report.findings import failure_cause, findings
from ikcompare.results.rows import ResultRow


def solver(rate, time, rejection=1.0, fs=0, out=0, causes=None, runs=100):
    return {
        "success_rate_feasible": rate,
        "feasible_runs": runs,
        "time_shgeom_us": time,
        "correct_rejection_rate": rejection,
        "infeasible_runs": 20,
        "false_successes": fs,
        "violations_above_tol": out,
        "max_limit_violation": 0.5 if out else 0.0,
        "failure_causes": causes or {},
    }


def entry(name, restarts=0):
    return {"solver": name, "config": {"loop": {"restarts": restarts}}}


SUMMARY = {
    "solvers": {
        "fast": solver(0.97, 2.0),
        "best": solver(0.99, 10.0),
        "boxed": solver(0.80, 3.0, causes={"across ±π": 15, "other": 5}),
        "unaware": solver(0.60, 1.0, rejection=0.2, fs=30, out=40, causes={"outside limits": 40}),
        "multi": solver(1.0, 90.0),
    }
}
RUN = [entry("fast"), entry("best"), entry("boxed"), entry("unaware"), entry("multi", 50)]


def test_the_rules_name_the_best_and_explain_the_rest() -> None:
    text = findings(SUMMARY, RUN)
    joined = "\n".join(text)
    assert text[0].startswith("Best one-start success: `best`, 99.0 %")  # multi-start excluded
    assert "Fastest within 5 points of that success: `fast`" in joined  # 97 % is within 5
    assert "Best with restarts: `multi`, 100.0 %" in joined
    assert "worst `unaware`, 20.0 %" in joined
    assert "`boxed` succeeds on 80.0 %, 19.0 points below `best`: its dominant failure cause " \
           "is across ±π (15 of 20 failures, 75.0 %)" in joined  # fmt: skip
    assert "dominant failure cause is outside limits (40 of 40" in joined
    assert "`unaware`: 30 false successes" in joined and "40 runs outside the limits" in joined
    assert "`fast` succeeds" not in joined  # within the margin: not called out
    assert all("summary.json" in line for line in text)  # every finding cites its source


def test_a_clean_run_says_so() -> None:
    clean = {"solvers": {"a": solver(1.0, 1.0), "b": solver(1.0, 2.0)}}
    text = findings(clean, [entry("a"), entry("b")])
    assert any(line.startswith("No solver claimed a success") for line in text)
    assert not any("points below" in line for line in text)


def row(**kw) -> ResultRow:
    base = dict(
        target_id=0, target_set="legal", x=1.0, y=0.0, phi_target=None, target_class="feasible",
        boundary=False, legal_branches="elbow_down", n_branches=2, guess="random",
        guess_branch="elbow_down", across_seam=False, q0=(0.0, 0.5), solver="s",
        status="stalled", claimed_success=False, converged=False, within_limits=True,
        success=False, false_success=False, error=0.1, max_limit_violation=0.0, iterations=9,
        restarts=0, branch=None, phi=0.0, on_legal_family=None, q=(0.3, 0.7),
    )  # fmt: skip
    base.update(kw)
    return ResultRow(**base)


def test_failure_causes_in_their_order() -> None:
    lo, hi, box = [-3.14159, 0.1], [3.14159, 2.6], [False, True]
    sing = ["zero"]
    assert failure_cause(row(converged=True, within_limits=False), lo, hi, box, sing) == (
        "outside limits"
    )
    assert failure_cause(row(across_seam=True, guess="zero"), lo, hi, box, sing) == "across ±π"
    assert failure_cause(row(guess="zero"), lo, hi, box, sing) == "singular start"
    assert failure_cause(row(guess="fixed"), lo, hi, box, sing) == "other"
    assert failure_cause(row(q=(0.3, 2.6)), lo, hi, box, []) == "stalled at a limit"
    assert failure_cause(row(q=(3.14159, 0.7)), lo, hi, box, []) == "other"  # a circle


def test_random_starts_statistics_count_only_the_targets_a_solver_ran() -> None:
    from types import SimpleNamespace

    import numpy as np

    from ikcompare.report.summary import random_starts

    # 3 targets × 4 starts; "b" runs per target only: the first 2 starts of the first target
    ix = np.tile(np.arange(4), 3)
    iy = np.repeat(np.arange(3), 4)
    a = ["elbow_down"] * 8 + ["failed"] * 4
    b = ["elbow_down", "failed"] + [""] * 10
    data = SimpleNamespace(ix=ix, iy=iy, outcomes={"a": a, "b": b})
    rs = random_starts(data, ["a", "b"])
    assert rs["solvers"]["a"]["mean_success"] == 2 / 3 and rs["solvers"]["a"]["targets"] == 3
    assert rs["solvers"]["b"] == {
        "starts": 2, "targets": 1, "mean_success": 0.5, "p10_success": 0.5,
        "all_starts": 0.0, "no_start": 0.0,
    }  # fmt: skip
