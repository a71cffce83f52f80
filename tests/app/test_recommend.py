"""The Recommendation rules, on synthetic summaries."""

from __future__ import annotations

from ikcompare.report.recommend import recommendations


def solver(rate, latency, throughput, fs=0, out=0, runs=1000):
    return {
        "success_rate_feasible": rate,
        "feasible_runs": runs,
        "time_shgeom_us": throughput,
        "latency_us": {"p50": latency, "p95": latency, "max": latency},
        "false_successes": fs,
        "violations_above_tol": out,
    }


def entry(name, restarts=0, baseline=None):
    return {"solver": name, "config": {"loop": {"restarts": restarts}}, "baseline": baseline}


SUMMARY = {
    "solvers": {
        "dls": solver(0.990, 12.0, 2.0),
        "lm": solver(0.995, 13.0, 2.5),
        "lsq": solver(0.995, 900.0, 900.0),  # tied with lm on success, far slower
        "qp": solver(0.985, 30.0, 3.0),
        "nolimits": solver(1.0, 5.0, 1.0, fs=9, out=9),  # fastest and best: breaks the limits
        "gn": solver(1.0, 4.0, 0.5),  # a baseline
        "restarts": solver(1.0, 40.0, 20.0),
    }
}
RUN = [entry("dls"), entry("lm"), entry("lsq"), entry("qp"), entry("nolimits"),
       entry("gn", baseline="undamped"), entry("restarts", restarts=50)]  # fmt: skip


def test_each_job_names_a_candidate_its_runner_up_and_the_margins() -> None:
    one, restarts, throughput = recommendations(SUMMARY, RUN)
    # equal success: the lower latency wins; lsq ties on success but is slower
    assert one.startswith("**One start:** `lm`, 99.5 % success, 13.0 µs per call (latency p50)")
    assert "runner-up `lsq`, 99.5 % (0.0 points lower) at 900.0 µs" in one
    assert restarts.startswith("**With restarts allowed:** `restarts`, 100.0 % success")
    assert "runner-up `lm`, 99.5 % (0.5 points lower)" in restarts
    # within 5 points of the best (100 %): dls is the fastest per target
    assert throughput.startswith(
        "**Throughput:** `dls`, 99.0 % success, 2.0 µs per target (throughput, shifted "
        "geometric mean)"
    )  # the statistic named, as in the Findings: the table shows p50 / p95 beside it
    assert "runner-up `lm`" in throughput and "(0.5 µs slower)" in throughput


def test_baselines_and_limit_breakers_are_never_recommended() -> None:
    text = "\n".join(recommendations(SUMMARY, RUN))
    assert "`nolimits`" not in text and "`gn`" not in text


def test_no_candidate_is_said_plainly() -> None:
    summary = {"solvers": {"gn": solver(1.0, 4.0, 0.5)}}
    lines = recommendations(summary, [entry("gn", baseline="undamped")])
    assert all("no candidate ran" in line for line in lines)
    alone = recommendations({"solvers": {"dls": solver(0.9, 1.0, 1.0)}}, [entry("dls")])
    assert "the only candidate" in alone[0]


def test_equal_latencies_within_their_intervals_are_named_together() -> None:
    """Tied on success, ``qp`` 3 % slower than ``dls`` inside both 95 % intervals: named as
    good, and the runner-up is the next one; ``lm`` (apart) stays the runner-up."""

    def timed(rate, p50, lo, hi):
        out = solver(rate, p50, 1.0)
        out["latency_us"]["p50_ci"] = [lo, hi]
        return out

    summary = {
        "solvers": {
            "dls": timed(1.0, 30.4, 29.0, 32.5),
            "qp": timed(1.0, 31.4, 30.0, 33.0),
            "lm": timed(1.0, 40.0, 38.0, 42.0),
        }
    }
    one = recommendations(summary, [entry("dls"), entry("qp"), entry("lm")])[0]
    assert one.startswith("**One start:** `dls`, 100.0 % success, 30.4 µs per call")
    equal = "as good (tied on success, latency equal within its 95 % interval): `qp` (31.4 µs)"
    assert equal in one
    assert "runner-up `lm`, 100.0 % (0.0 points lower) at 40.0 µs" in one
    summary["solvers"]["qp"]["latency_us"]["p50_ci"] = [32.6, 33.0]  # apart: qp is the runner-up
    one = recommendations(summary, [entry("dls"), entry("qp"), entry("lm")])[0]
    assert "as good" not in one and "runner-up `qp`" in one


def test_throughputs_within_the_tie_factor_are_named_together() -> None:
    """``qp`` 8 % slower than ``dls`` per target is as fast; ``lm`` at 1.25x is the runner-up."""
    summary = {
        "solvers": {
            "dls": solver(0.99, 10.0, 20.0),
            "qp": solver(1.0, 12.0, 21.6),
            "lm": solver(1.0, 11.0, 25.0),
        }
    }
    run = [entry("dls"), entry("qp"), entry("lm")]
    throughput = recommendations(summary, run)[2]
    assert throughput.startswith("**Throughput:** `dls`, 99.0 % success, 20.0 µs per target")
    assert "as fast (throughput within 10 %): `qp` (21.6 µs)" in throughput
    assert "runner-up `lm`, 100.0 % (1.0 points higher) at 25.0 µs" in throughput
    summary["solvers"]["qp"]["time_shgeom_us"] = 22.1  # 10.5 % slower: apart, the runner-up
    throughput = recommendations(summary, run)[2]
    assert "as fast" not in throughput and "runner-up `qp`" in throughput


def test_a_margin_is_the_difference_of_the_figures_as_printed() -> None:
    """8.96 and 10.04 µs print as 9.0 and 10.0: the runner-up is 1.0 µs slower, as a reader
    subtracts (``peers_rrr`` read "9.0 ... 10.0 µs ... (1.1 µs slower)"); points likewise."""
    summary = {
        "solvers": {
            "qp": solver(0.99149, 8.96, 5.0),
            "dls_clamp": solver(0.99049, 10.04, 6.0),
        }
    }
    one = recommendations(summary, [entry("qp"), entry("dls_clamp")])[0]
    assert "`qp`, 99.1 % success, 9.0 µs per call" in one
    assert "runner-up `dls_clamp`, 99.0 % (0.1 points lower) at 10.0 µs" in one
    assert "(1.0 µs slower)" in one
