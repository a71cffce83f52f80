"""The "Findings" of a report: what to take away, by stated rules, from the summary alone.

**Failure causes** (:func:`failure_causes`), for each run on a feasible target that is
not a success, the first that applies (each names a mechanism):

1. ``outside limits``: it converged, onto a pose outside the limits (an illegal
   branch, or past a box limit);
2. ``across ±π``: every legal solution is across ±π from the start on a
   full-circle joint (``across_seam``);
3. ``singular start``: it started from a singular fixed or zero guess
   (``run.json``: ``targets.fixed_guess_singular``, ``zero_guess_singular``);
4. ``non-finite``: the error or the step overflowed (status ``non_finite``);
5. ``QP failure``: a QP backend failed (status ``qp_failed``);
6. ``time limit``: the time limit ran out (status ``time_limit``);
7. ``iteration cap``: the iteration cap or the budget was reached (``max_iterations``,
   ``budget``);
8. ``stalled near the tolerance``: it stopped within :data:`NEAR` × the success
   tolerance (close, not converged: e.g. a null-space pull fighting the task);
9. ``stalled at a limit``: its final q lies on a box limit (within 1e-9);
10. ``stalled (local minimum)``: it stalled away from every limit;
11. ``other``: anything else (a claim the verdict does not confirm, say).

**Candidates.** A *baseline* (``run.json`` ``solvers[].baseline``: a preset that ignores
the limits, keeps full-circle joints in a box or is undamped, or a QP backend at its own
defaults), a *sample solver* (run on the sample only, ``solvers[].sample_targets``: its
share is over other targets) and a solver with any false success or any run outside the
limits are never named "best" or "fastest"; they have findings of their own.

**Ties.** Solvers whose success differs by less than one run (at the larger of their
run counts), or by less than the report's resolution (0.1 points), are named together,
with their counts. Latencies are equal when the 95 % intervals of their p50s overlap
(``latency_us.p50_ci``, :func:`~ikcompare.report.summary.median_interval`): "fastest" then
names every candidate as fast as the fastest, and a latency difference inside the
sample's own spread decides nothing (it would flip from one run to the next).

**Rules** (:func:`findings`), margin :data:`MARGIN` (5 percentage points):

* the best one-start candidate by success on feasible targets, with its ties; the
  fastest candidate within the margin of it (latency p50; the throughput's shifted
  geometric mean in a report without ``latency.csv``), with the candidates as fast (Ties);
  the best multi-start candidate (restarts in its config, or a peer's own), with
  its ties; the best correct rejection among the candidates, with its ties, and the worst
  of every solver;
* every one-start non-baseline more than the margin below the best, with its dominant
  failure cause and that cause's share of its failures;
* whether each other QP IK solver agrees with the exact box QP ``qp``
  (:mod:`ikcompare.report.agreement`): success, branch reached, largest joint difference;
* the baselines, with why each is one;
* every solver with false successes or runs outside the limits.

Each finding cites the summary fields and the ``results.csv.gz`` rows it comes from.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ikcompare.models.joint import FULL_CIRCLE
from ikcompare.models.tolerances import LIMIT_TOL, Tolerances
from ikcompare.report.document import counted, pct, printed_gap
from ikcompare.results.rows import ResultRow
from ikcompare.results.table import Table

#: How far below the best one-start success a solver is called out [fraction].
MARGIN = 0.05
#: The report's resolution [fraction]: shares are printed to 0.1 percentage points.
RESOLUTION = 0.001
#: A stalled run within this factor of the success tolerance stalled *near* it.
NEAR = 10.0
#: The failure causes, in the order they are tested.
CAUSES = (
    "outside limits",
    "across ±π",
    "singular start",
    "non-finite",
    "QP failure",
    "time limit",
    "iteration cap",
    "stalled near the tolerance",
    "stalled at a limit",
    "stalled (local minimum)",
    "other",
)
_BY_STATUS = {
    "non_finite": "non-finite",
    "qp_failed": "QP failure",
    "time_limit": "time limit",
    "max_iterations": "iteration cap",
    "budget": "iteration cap",
}


def failure_cause(
    row: ResultRow,
    lower: Sequence[float],
    upper: Sequence[float],
    box: Sequence[bool],
    singular: Sequence[str],
    tolerance: float = Tolerances().success,
) -> str:
    """The cause of one failed run on a feasible target (see the module).

    ``singular``: the guess kinds that are singular starts (``fixed``, ``zero``);
    ``tolerance``: the verdict's success tolerance [m, rad]. The rule is
    :func:`failure_cause_columns`'s, on a table of this one row.
    """
    table = Table.from_rows(ResultRow, [row], len(row.q))
    cause = failure_cause_columns(table, np.arange(1), lower, upper, box, singular, tolerance)
    return str(cause[0])


def failure_causes(
    rows: Table[ResultRow], run: dict[str, Any], main_sets: Sequence[str]
) -> dict[str, dict[str, int]]:
    """Per solver, the count of each failure cause over its failed feasible runs."""
    joints = run["chain"]["joints"]
    lower = [float(j["lower"]) for j in joints]
    upper = [float(j["upper"]) for j in joints]
    box = [
        j["type"] != "revolute" or (float(j["upper"]) - float(j["lower"])) < FULL_CIRCLE
        for j in joints
    ]
    t = run["targets"]
    singular = [k for k in ("fixed", "zero") if t.get(f"{k}_guess_singular")]
    tolerance = Tolerances.from_dict(run.get("tolerances")).success
    failed = (
        np.isin(rows["target_set"], list(main_sets))
        & (rows["target_class"] == "feasible")
        & ~rows["success"]
    )
    at = np.flatnonzero(failed)
    causes = failure_cause_columns(rows, at, lower, upper, box, singular, tolerance)
    out: dict[str, dict[str, int]] = {}
    for solver, cause in zip(rows["solver"][at].tolist(), causes.tolist(), strict=True):
        per = out.setdefault(str(solver), {})
        per[cause] = per.get(cause, 0) + 1
    return out


def failure_cause_columns(
    rows: Table[ResultRow],
    at: np.ndarray,
    lower: Sequence[float],
    upper: Sequence[float],
    box: Sequence[bool],
    singular: Sequence[str],
    tolerance: float = Tolerances().success,
) -> np.ndarray:
    """The failure cause of each row ``at`` (indices) of ``rows``, as an object array.

    The causes are tested in this order, each where no earlier one applies:
    converged outside the limits; a start across ±π; a singular start; the status
    (non-finite, QP failure, time limit, iteration cap or budget); any other status but
    ``stalled``; stalled within :data:`NEAR` × ``tolerance``; stalled with a box joint
    within ``LIMIT_TOL`` of a limit; else stalled in a local minimum.
    """
    converged, status = rows["converged"][at], rows["status"][at]
    q = rows["q"][at]
    at_limit = np.zeros(at.size, dtype=bool)
    for j, (lo, hi, is_box) in enumerate(zip(lower, upper, box, strict=True)):
        if is_box:
            at_limit |= (np.abs(q[:, j] - lo) <= LIMIT_TOL) | (np.abs(q[:, j] - hi) <= LIMIT_TOL)
    stalled = status == "stalled"
    tests = [
        (converged & ~rows["within_limits"][at], "outside limits"),
        (rows["across_seam"][at], "across ±π"),
        (np.isin(rows["guess"][at], list(singular)), "singular start"),
        *((status == st, cause) for st, cause in _BY_STATUS.items()),
        (~stalled, "other"),
        (rows["error"][at] <= NEAR * tolerance, "stalled near the tolerance"),
        (at_limit, "stalled at a limit"),
    ]
    out = np.full(at.size, "stalled (local minimum)", dtype=object)
    undecided = np.ones(at.size, dtype=bool)
    for where, cause in tests:
        hit = undecided & where
        out[hit] = cause
        undecided &= ~hit
    return out


def _multi_start(entry: dict[str, Any]) -> bool:
    loop = entry["config"].get("loop", {})
    return bool(loop.get("restarts", 0)) or "restarts" in str(entry["solver"])


def _cite(s: str, field: str) -> str:
    return f"(`summary.json` solvers.{s}.{field}; `results.csv.gz` rows of `{s}`)"


class Candidates:
    """The summary's solver entries and the rules' measures (Findings and Recommendation)."""

    def __init__(self, summary: dict[str, Any], run_solvers: list[dict[str, Any]]) -> None:
        self.per: dict[str, Any] = summary["solvers"]
        self.entries = [e for e in run_solvers if e["solver"] in self.per]

    def rate(self, s: str) -> float:
        """Success on feasible targets [fraction]."""
        return float(self.per[s]["success_rate_feasible"])

    def runs(self, s: str) -> int:
        """Runs on feasible targets."""
        return int(self.per[s]["feasible_runs"])

    def speed(self, s: str) -> float:
        """Latency p50 [µs] (one call), or the throughput's shifted geometric mean without it."""
        lat = self.per[s].get("latency_us") or {}
        t = lat.get("p50") if lat.get("p50") is not None else self.per[s]["time_shgeom_us"]
        return float(t) if t is not None else float("inf")

    def speed_interval(self, s: str) -> tuple[float, float] | None:
        """The 95 % interval of the latency p50 [µs] (``latency_us.p50_ci``), or None."""
        ci = (self.per[s].get("latency_us") or {}).get("p50_ci")
        return (float(ci[0]), float(ci[1])) if ci else None

    def same_speed(self, a: str, b: str) -> bool:
        """Whether the latency p50s of ``a`` and ``b`` are equal within their 95 % intervals.

        The intervals overlap (see the module, Ties); False where either has none (a
        report without ``latency.csv``, or made before the intervals).
        """
        ia, ib = self.speed_interval(a), self.speed_interval(b)
        return ia is not None and ib is not None and ia[0] <= ib[1] and ib[0] <= ia[1]

    def speed_text(self, s: str) -> tuple[str, str]:
        """The figure :meth:`speed` uses, with its name and its summary field."""
        lat = self.per[s].get("latency_us") or {}
        if lat.get("p50") is not None:
            return f"{lat['p50']:.1f} µs per call (latency p50)", "latency_us"
        return f"{self.speed(s):.1f} µs per target (throughput, shifted geometric mean)", (
            "time_shgeom_us"
        )

    def violates(self, s: str) -> bool:
        """Any false success or any run outside the limits."""
        v = self.per[s]
        return bool(v["false_successes"] or v.get("violations_above_tol", 0))

    def baseline(self, e: dict[str, Any]) -> str:
        """Why the solver of ``e`` (a ``run.json`` entry) is a baseline, or ""."""
        return str(e.get("baseline") or "")

    def sampled(self, e: dict[str, Any]) -> bool:
        """Run on the sample only (``run.json`` ``solvers[].sample_targets``)."""
        return bool(e.get("sample_targets"))

    def candidate(self, e: dict[str, Any]) -> bool:
        """Not a baseline, not a sample solver, no false success, no run outside the limits."""
        return not self.baseline(e) and not self.sampled(e) and not self.violates(e["solver"])

    def multi_start(self, e: dict[str, Any]) -> bool:
        """Restarts in its config (or a peer's own, named so)."""
        return _multi_start(e)

    def throughput(self, s: str) -> float:
        """Throughput: the shifted geometric mean of the time per target [µs]."""
        t = self.per[s]["time_shgeom_us"]
        return float(t) if t is not None else float("inf")

    def has_latency(self) -> bool:
        """Whether the summary has latency figures (reports made with ``latency.csv``)."""
        return any((v.get("latency_us") or {}).get("p50") is not None for v in self.per.values())


def tied(
    best: str, others: Sequence[str], value: Callable[[str], float], runs: Callable[[str], int]
) -> list[str]:
    """``best`` and every solver of ``others`` tied with it (see the module).

    Tied: the shares differ by less than one run at the larger run count, or by less than
    the report's resolution (:data:`RESOLUTION`: 0.1 points, the precision it prints).
    """
    out = [best]
    for s in others:
        if s == best:
            continue
        gap = abs(value(best) - value(s))
        if gap < max(1.0 / max(runs(best), runs(s), 1), RESOLUTION) - 1e-12:
            out.append(s)
    return out


def _names(t: Candidates, solvers: Sequence[str], value: Callable[[str], float], runs: str) -> str:
    """``a``, ``b``: 100.0 % of 2334 (or each its own count when they differ)."""
    counts = {s: (round(value(s) * int(t.per[s][runs])), int(t.per[s][runs])) for s in solvers}
    names = ", ".join(f"`{s}`" for s in solvers)
    if len(set(counts.values())) == 1:
        k, n = counts[solvers[0]]
        return f"{names}: {pct(value(solvers[0]))} ({k} of {counted(n, 'run', 'runs')})"
    each = "; ".join(f"`{s}` {k} of {n}" for s, (k, n) in counts.items())
    return f"{names}: {pct(value(solvers[0]))} ({each})"


def _best_lines(t: Candidates, one: list[str], multi: list[str]) -> list[str]:
    """The best one-start candidates, the fastest close to them, the best with restarts."""
    out: list[str] = []
    if one:
        best = max(one, key=lambda s: (t.rate(s), -t.speed(s)))
        ties = tied(best, one, t.rate, t.runs)
        label = "Best one-start success" + (" (tied)" if len(ties) > 1 else "")
        out.append(
            f"{label}: {_names(t, ties, t.rate, 'feasible_runs')} on feasible targets "
            f"{_cite(best, 'success_rate_feasible')}."
        )
        close = [s for s in one if t.rate(s) >= t.rate(best) - MARGIN]
        fast = min(close, key=t.speed)
        text, field = t.speed_text(fast)
        same = [s for s in sorted(close, key=t.speed) if s != fast and t.same_speed(fast, s)]
        line = (
            f"Fastest within {100 * MARGIN:.0f} points of that success"
            f"{' (tied)' if same else ''}: `{fast}`, {text}, "
            f"{pct(t.rate(fast))} success {_cite(fast, field)}"
        )
        if same:
            line += "; as fast within the 95 % intervals of the latency p50: " + ", ".join(
                f"`{s}` ({t.speed(s):.1f} µs, {pct(t.rate(s))} success)" for s in same
            )
        out.append(line + ".")
    if multi:
        bm = max(multi, key=lambda s: (t.rate(s), -t.speed(s)))
        ties = tied(bm, multi, t.rate, t.runs)
        out.append(
            f"Best with restarts{' (tied)' if len(ties) > 1 else ''}: "
            f"{_names(t, ties, t.rate, 'feasible_runs')}, the first at "
            f"{t.speed_text(bm)[0]} {_cite(bm, 'success_rate_feasible')}."
        )
    return out


def _rejection_lines(t: Candidates, candidates: list[str]) -> list[str]:
    """The best correct rejection among the candidates (with ties), and the worst of all."""

    def rej(s: str) -> float:
        return float(t.per[s]["correct_rejection_rate"])

    def runs(s: str) -> int:
        return int(t.per[s]["infeasible_runs"])

    rated = [
        e["solver"] for e in t.entries if t.per[e["solver"]]["correct_rejection_rate"] is not None
    ]
    good = [s for s in candidates if s in rated]
    if not good:
        return []
    best = max(good, key=lambda s: (rej(s), -t.speed(s)))
    ties = tied(best, good, rej, runs)
    text = (
        "Correct rejection of limit-blocked and unreachable targets: best "
        f"{_names(t, ties, rej, 'infeasible_runs')}"
    )
    worst = min(rated, key=rej)
    if rej(worst) < rej(best) and worst not in ties:
        text += f"; worst `{worst}`, {pct(rej(worst))}"
    return [text + f" {_cite(best, 'correct_rejection_rate')}."]


def _below_best_lines(t: Candidates, one: list[str], best: str | None) -> list[str]:
    """Every one-start non-baseline more than :data:`MARGIN` below the best, with its cause."""
    if best is None:
        return []
    out = []
    for s in one:
        if t.rate(s) >= t.rate(best) - MARGIN:
            continue
        causes = t.per[s].get("failure_causes", {})
        total = sum(causes.values())
        if total:
            cause, n = max(causes.items(), key=lambda kv: (kv[1], -CAUSES.index(kv[0])))
            share = pct(n / total)
            of = counted(total, "failure", "failures")
            why = f"its dominant failure cause is {cause} ({n} of {of}, {share})"
        else:
            why = "no failure cause recorded"
        out.append(
            f"`{s}` succeeds on {pct(t.rate(s))}, "
            f"{printed_gap(100 * t.rate(best), 100 * t.rate(s)):.1f} points below `{best}`: "
            f"{why} {_cite(s, 'failure_causes')}."
        )
    return out


def _baseline_lines(t: Candidates) -> list[str]:
    """The baselines and why each is one (reference lines, not recommendations)."""
    named = [(e["solver"], t.baseline(e)) for e in t.entries if t.baseline(e)]
    if not named:
        return []
    parts = "; ".join(
        f"`{s}` ({why}; {pct(t.rate(s)) if t.per[s]['success_rate_feasible'] is not None else '–'})"
        for s, why in named
    )
    return [
        f"Baselines, shown for reference and never named best or fastest: {parts} "
        "(`run.json` solvers[].baseline)."
    ]


def _violation_lines(t: Candidates) -> list[str]:
    """Every false success or run outside the limits; or that there was none."""
    out = []
    for e in t.entries:
        s = e["solver"]
        fs, out_lim = t.per[s]["false_successes"], t.per[s].get("violations_above_tol", 0)
        if fs or out_lim:
            out.append(
                f"`{s}`: {counted(fs, 'false success', 'false successes')} (claimed, not "
                f"verified) and {counted(out_lim, 'run', 'runs')} outside "
                f"the limits, largest violation {t.per[s].get('max_limit_violation', 0.0):.1e}; "
                f"not a candidate {_cite(s, 'false_successes')}."
            )
    if not out:
        out.append(
            "No solver claimed a success that Pinocchio's FK and the limits do not confirm, "
            "and none left the limits (`summary.json` false_successes, violations_above_tol)."
        )
    return out


def findings(summary: dict[str, Any], run_solvers: list[dict[str, Any]]) -> list[str]:
    """The findings, each one sentence citing its sources (see the module for the rules)."""
    t = Candidates(summary, run_solvers)
    rated = [e for e in t.entries if t.per[e["solver"]]["success_rate_feasible"] is not None]
    if not rated:
        return ["No solver ran on a feasible target: nothing to compare."]
    candidates = [e["solver"] for e in rated if t.candidate(e)]
    one = [e["solver"] for e in rated if t.candidate(e) and not _multi_start(e)]
    multi = [e["solver"] for e in rated if t.candidate(e) and _multi_start(e)]
    best = max(one, key=lambda s: (t.rate(s), -t.speed(s))) if one else None
    below = [
        e["solver"] for e in rated if not t.baseline(e) and not t.sampled(e) and not _multi_start(e)
    ]
    out = [*_best_lines(t, one, multi)]
    if not one and not multi:
        out.append("No solver is a candidate: every one is a baseline or breaks the limits.")
    return [
        *out,
        *_rejection_lines(t, candidates),
        *_below_best_lines(t, below, best),
        *_agreement_lines(summary.get("qp_agreement", {}), t),
        *_baseline_lines(t),
        *_violation_lines(t),
    ]


def _agreement_lines(agree: dict[str, Any], t: Candidates) -> list[str]:
    """Whether each other QP IK reaches what the exact box QP reaches (``qp_agreement``)."""
    out = []
    for s, a in agree.items():
        entry = next((e for e in t.entries if e["solver"] == s), {})
        where = (
            f"on the sample (the first {entry['sample_targets']} targets), "
            if entry.get("sample_targets")
            else ""
        )
        split = a["success_reference_only"] + a["success_other_only"]
        verdict = "agrees with" if not split else "disagrees with"
        text = (
            f"`{s}` {verdict} `qp` (the exact box QP) {where}over "
            f"{counted(a['runs'], 'run', 'runs')}: "
            f"{a['success_both']} solved by both, {a['success_reference_only']} by `qp` only, "
            f"{a['success_other_only']} by `{s}` only"
        )
        if a["same_branch"] is not None:
            text += (
                f"; of those both solved, {pct(a['same_branch'])} reach the same branch, "
                f"largest joint difference {a['max_dq']:.1e}"
            )
        out.append(text + f" (`summary.json` qp_agreement.{s}; `results.csv.gz` rows of both).")
    return out
