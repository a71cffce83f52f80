"""The Findings rules, on a synthetic summary, and the failure causes on synthetic rows."""

from __future__ import annotations

from ikcompare.report.findings import failure_cause, findings, tied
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


def entry(name, restarts=0, baseline=None):
    return {"solver": name, "config": {"loop": {"restarts": restarts}}, "baseline": baseline}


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
    assert text[0].startswith("Best one-start success: `best`: 99.0 % (99 of 100 runs)")
    assert "Fastest within 5 points of that success: `fast`" in joined  # 97 % is within 5
    assert "Best with restarts: `multi`: 100.0 %" in joined
    assert "worst `unaware`, 20.0 %" in joined
    assert "`boxed` succeeds on 80.0 %, 19.0 points below `best`: its dominant failure cause " \
           "is across ±π (15 of 20 failures, 75.0 %)" in joined  # fmt: skip
    assert "dominant failure cause is outside limits (40 of 40" in joined
    assert "`unaware`: 30 false successes" in joined and "40 runs outside the limits" in joined
    assert "`fast` succeeds" not in joined  # within the margin: not called out
    assert all("summary.json" in line or "run.json" in line for line in text)  # cited


def test_counts_of_one_take_the_singular() -> None:
    """One false success, one run outside the limits, one failure: not "1 false successes"
    (as ``peer:mink``'s line read in ``peers_rrr``)."""
    summary = {
        "solvers": {
            "best": solver(1.0, 10.0),
            "one": solver(0.98, 3.0, fs=1, out=1, causes={"outside limits": 1}, runs=50),
            "lone": solver(0.0, 3.0, causes={"stalled (local minimum)": 1}, runs=1),
        }
    }
    joined = "\n".join(findings(summary, [entry("best"), entry("one"), entry("lone")]))
    assert "`one`: 1 false success (claimed, not verified) and 1 run outside the limits" in joined
    assert "(1 of 1 failure, 100.0 %)" in joined and "failures" not in joined.split("`lone`")[-1]
    assert "1 false successes" not in joined and "1 runs" not in joined


def test_a_fast_solver_that_breaks_the_limits_is_never_best_or_fastest() -> None:
    """The issue's case: a limit-ignoring baseline was "fastest" in 5 of 7 reports."""
    summary = {
        "solvers": {
            "dls": solver(0.99, 10.0),
            "dls_nolimits": solver(1.0, 2.0, fs=758, out=758),  # fastest, breaks the limits
            "gn": solver(1.0, 1.0),  # fastest and best, but a baseline
        }
    }
    run = [entry("dls"), entry("dls_nolimits", baseline="ignores the joint limits"),
           entry("gn", baseline="undamped")]  # fmt: skip
    text = findings(summary, run)
    best_or_fast = [line for line in text if line.startswith(("Best", "Fastest", "Correct"))]
    assert best_or_fast and all("`dls`" in line for line in best_or_fast)
    assert not any("dls_nolimits" in line or "`gn`" in line for line in best_or_fast)
    joined = "\n".join(text)
    assert "Baselines, shown for reference and never named best or fastest: `dls_nolimits` " \
           "(ignores the joint limits; 100.0 %); `gn` (undamped; 100.0 %)" in joined  # fmt: skip
    assert "`dls_nolimits`: 758 false successes" in joined and "not a candidate" in joined
    # a violator that is no baseline is not a candidate either
    summary["solvers"]["dls"] = solver(0.99, 10.0, out=3)
    text = findings(summary, [entry("dls"), *run[1:]])
    assert not any(line.startswith(("Best", "Fastest")) for line in text)
    assert "No solver is a candidate" in "\n".join(text)


def test_ties_are_named_together_with_their_counts() -> None:
    """100.0 % of 2334 for three, and two that fail once (99.96 %, printed 100.0 %) tie too."""
    n = 2334
    summary = {
        "solvers": {
            "dls_fixed": solver(1.0, 5.0, runs=n),
            "lm": solver(1.0, 6.0, runs=n),
            "lsq": solver(1.0, 900.0, runs=n),
            "dls": solver((n - 1) / n, 4.0, runs=n),
            "qp": solver((n - 1) / n, 8.0, runs=n),
            "slow": solver(0.9, 1.0, runs=n),
        }
    }
    run = [entry(s) for s in summary["solvers"]]
    first = findings(summary, run)[0]
    assert first.startswith("Best one-start success (tied): `dls_fixed`, `lm`, `lsq`, `dls`, `qp`")
    assert "`dls_fixed` 2334 of 2334" in first and "`qp` 2333 of 2334" in first
    assert "slow" not in first
    assert tied("a", ["a", "b"], {"a": 0.5, "b": 0.5004}.get, lambda s: 1000) == ["a", "b"]
    assert tied("a", ["a", "b"], {"a": 0.5, "b": 0.502}.get, lambda s: 1000) == ["a"]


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
    """Each cause on a constructed run, and the first that applies wins."""
    lo, hi, box = [-3.14159, 0.1], [3.14159, 2.6], [False, True]
    sing = ["zero"]

    def cause(**kw):
        return failure_cause(row(**kw), lo, hi, box, sing, 1e-6)

    assert cause(converged=True, within_limits=False) == "outside limits"
    assert cause(across_seam=True, guess="zero") == "across ±π"
    assert cause(guess="zero", status="max_iterations") == "singular start"
    assert cause(status="non_finite") == "non-finite"
    assert cause(status="qp_failed") == "QP failure"
    assert cause(status="time_limit") == "time limit"
    assert cause(status="max_iterations") == cause(status="budget") == "iteration cap"
    assert cause(error=2e-6, q=(0.3, 2.6)) == "stalled near the tolerance"  # 2× the tolerance
    assert cause(q=(0.3, 2.6)) == "stalled at a limit"
    assert cause(guess="fixed") == "stalled (local minimum)"
    assert cause(q=(3.14159, 0.7)) == "stalled (local minimum)"  # a circle has no limit
    assert cause(status="converged", converged=False) == "other"  # claimed, not verified


def test_failure_causes_from_the_columns_equal_the_rule_row_by_row() -> None:
    """Many rows at once (what reports use) give each row's cause alone, on every combination."""
    import itertools

    import numpy as np

    from ikcompare.report.findings import CAUSES, failure_cause_columns
    from ikcompare.results.table import Table

    lo, hi, box = [-3.14159, 0.1], [3.14159, 2.6], [False, True]
    sing = ["zero"]
    rows = [
        row(converged=c, within_limits=w, across_seam=a, guess=g, status=st, error=e, q=q)
        for c, w, a, g, st, e, q in itertools.product(
            (False, True), (False, True), (False, True), ("zero", "random"),
            ("stalled", "non_finite", "qp_failed", "time_limit", "max_iterations", "budget",
             "converged"),
            (2e-6, 0.1), ((0.3, 2.6), (3.14159, 0.7), (0.3, 0.1 + 5e-10)),
        )
    ]  # fmt: skip
    table = Table.from_rows(ResultRow, rows, 2)
    at = np.arange(len(rows))
    got = failure_cause_columns(table, at, lo, hi, box, sing, 1e-6).tolist()
    want = [failure_cause(r, lo, hi, box, sing, 1e-6) for r in rows]
    assert got == want
    assert set(want) == set(CAUSES)  # every cause is met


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


def test_the_median_interval_has_its_ranks_and_its_coverage() -> None:
    """Ranks 40 and 61 of 100 (the normal approximation); about 95 % coverage of the true
    median on 2000 samples of 300 skewed times; no values, no interval."""
    import numpy as np

    from ikcompare.report.summary import median_interval

    assert median_interval(np.arange(1.0, 101.0)) == [40.0, 61.0]
    assert median_interval([7.0]) == [7.0, 7.0]
    assert median_interval([]) is None
    rng = np.random.default_rng(3)
    true = 50.0  # the lognormal's median: e^μ
    hits = 0
    for _ in range(2000):
        lo, hi = median_interval(np.exp(rng.normal(np.log(50.0), 0.6, 300)))  # type: ignore[misc]
        hits += lo <= true <= hi
    assert 0.93 <= hits / 2000 <= 0.97, hits


def timed(rate, p50, lo, hi, runs=1000):
    """A solver entry with a latency p50 and its 95 % interval [µs]."""
    out = solver(rate, p50, runs=runs)
    out["latency_us"] = {"p50": p50, "p50_ci": [lo, hi], "p95": hi, "max": hi}
    return out


def test_fastest_names_every_candidate_as_fast_within_the_latency_intervals() -> None:
    """``b`` is 4 % slower than ``a`` inside both intervals: tied; ``c`` is apart: not named;
    without intervals (an older report) nothing is tied on speed."""
    summary = {
        "solvers": {
            "a": timed(1.0, 50.0, 47.0, 53.0),
            "b": timed(1.0, 52.0, 49.5, 55.0),
            "c": timed(1.0, 60.0, 56.0, 64.0),
        }
    }
    run = [entry(s) for s in summary["solvers"]]
    fast = next(line for line in findings(summary, run) if line.startswith("Fastest"))
    assert fast.startswith("Fastest within 5 points of that success (tied): `a`, 50.0 µs")
    assert "as fast within the 95 % intervals of the latency p50: `b` (52.0 µs" in fast
    assert "`c`" not in fast
    for s in summary["solvers"].values():
        del s["latency_us"]["p50_ci"]
    fast = next(line for line in findings(summary, run) if line.startswith("Fastest"))
    assert fast.startswith("Fastest within 5 points of that success: `a`") and "`b`" not in fast
