"""The "Findings" of a report: what to take away, by stated rules, from the summary alone.

Failure causes (:func:`failure_causes`), for each run on a feasible target that is
not a success, the first that applies:

1. ``outside limits``: it converged, onto a pose outside the limits (an illegal
   branch, or past a box limit);
2. ``across ±π``: every legal solution is across ±π from the start on a
   full-circle joint (``across_seam``);
3. ``singular start``: it started from a singular fixed or zero guess
   (``run.json``: ``targets.fixed_guess_singular``, ``zero_guess_singular``);
4. ``stalled at a limit``: its final q lies on a box limit (within 1e-9);
5. ``other``: a local minimum or the iteration cap away from every limit.

Rules (:func:`findings`), with margin :data:`MARGIN` (5 percentage points):

* the best one-start solver by success on feasible targets (ties: the faster), the
  best multi-start solver (restarts in its config, or a peer's own), the fastest
  solver within the margin of the best one-start success (shifted geometric mean
  of the time per target), and the best correct rejection;
* every one-start solver more than the margin below the best, with its dominant
  failure cause and that cause's share of its failures;
* every solver with false successes or runs outside the limits.

Each finding cites the summary fields and the ``results.csv`` rows it comes from.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ikcompare.models.joint import FULL_CIRCLE
from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.report.document import pct
from ikcompare.results.rows import ResultRow
from ikcompare.results.table import Table

#: How far below the best one-start success a solver is called out [fraction].
MARGIN = 0.05
#: The failure causes, in the order they are tested.
CAUSES = ("outside limits", "across ±π", "singular start", "stalled at a limit", "other")


def failure_cause(
    row: ResultRow,
    lower: Sequence[float],
    upper: Sequence[float],
    box: Sequence[bool],
    singular: Sequence[str],
) -> str:
    """The cause of one failed run on a feasible target (see the module).

    ``singular``: the guess kinds that are singular starts (``fixed``, ``zero``).
    """
    if row.converged and not row.within_limits:
        return "outside limits"
    if row.across_seam:
        return "across ±π"
    if row.guess in singular:
        return "singular start"
    for q, lo, hi, is_box in zip(row.q, lower, upper, box, strict=True):
        if is_box and (abs(q - lo) <= LIMIT_TOL or abs(q - hi) <= LIMIT_TOL):
            return "stalled at a limit"
    return "other"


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
    failed = (
        np.isin(rows["target_set"], list(main_sets))
        & (rows["target_class"] == "feasible")
        & ~rows["success"]
    )
    out: dict[str, dict[str, int]] = {}
    for k in np.flatnonzero(failed).tolist():
        cause = failure_cause(rows.row(k), lower, upper, box, singular)
        per = out.setdefault(str(rows["solver"][k]), {})
        per[cause] = per.get(cause, 0) + 1
    return out


def _multi_start(entry: dict[str, Any]) -> bool:
    loop = entry["config"].get("loop", {})
    return bool(loop.get("restarts", 0)) or "restarts" in str(entry["solver"])


def _rate(per: dict[str, Any], e: dict[str, Any]) -> float:
    return float(per[e["solver"]]["success_rate_feasible"])


def _speed(per: dict[str, Any], e: dict[str, Any]) -> float:
    t = per[e["solver"]]["time_shgeom_us"]
    return float(t) if t is not None else float("inf")


def _cite(s: str, field: str) -> str:
    return f"(`summary.json` solvers.{s}.{field}; `results.csv` rows of `{s}`)"


def _best_lines(per: dict[str, Any], one: list[dict], multi: list[dict]) -> list[str]:
    """The best one-start solver, the fastest close to it, and the best with restarts."""
    out: list[str] = []
    if one:
        best = max(one, key=lambda e: (_rate(per, e), -_speed(per, e)))
        s = best["solver"]
        out.append(
            f"Best one-start success: `{s}`, {pct(_rate(per, best))} of "
            f"{per[s]['feasible_runs']} runs on feasible targets "
            f"{_cite(s, 'success_rate_feasible')}."
        )
        close = [e for e in one if _rate(per, e) >= _rate(per, best) - MARGIN]
        fast = min(close, key=lambda e: _speed(per, e))
        f = fast["solver"]
        out.append(
            f"Fastest within {100 * MARGIN:.0f} points of that success: `{f}`, "
            f"{per[f]['time_shgeom_us']:.1f} µs per target (shifted geometric mean), "
            f"{pct(_rate(per, fast))} success {_cite(f, 'time_shgeom_us')}."
        )
    if multi:
        bm = max(multi, key=lambda e: (_rate(per, e), -_speed(per, e)))
        m = bm["solver"]
        out.append(
            f"Best with restarts: `{m}`, {pct(_rate(per, bm))}, at "
            f"{per[m]['time_shgeom_us']:.1f} µs per target {_cite(m, 'success_rate_feasible')}."
        )
    return out


def _rejection_lines(per: dict[str, Any], entries: list[dict]) -> list[str]:
    """The best (and a worse worst) correct rejection of infeasible targets."""
    rej = [e for e in entries if per[e["solver"]]["correct_rejection_rate"] is not None]
    if not rej:
        return []
    br = max(rej, key=lambda e: (per[e["solver"]]["correct_rejection_rate"], -_speed(per, e)))
    r = br["solver"]
    worst = min(rej, key=lambda e: per[e["solver"]]["correct_rejection_rate"])
    w = worst["solver"]
    text = (
        f"Correct rejection of limit-blocked and unreachable targets: best `{r}`, "
        f"{pct(per[r]['correct_rejection_rate'])} of {per[r]['infeasible_runs']} runs"
    )
    if per[w]["correct_rejection_rate"] < per[r]["correct_rejection_rate"]:
        text += f"; worst `{w}`, {pct(per[w]['correct_rejection_rate'])}"
    return [text + f" {_cite(r, 'correct_rejection_rate')}."]


def _below_best_lines(per: dict[str, Any], one: list[dict]) -> list[str]:
    """Every one-start solver more than :data:`MARGIN` below the best, with its main cause."""
    if not one:
        return []
    best = max(one, key=lambda e: (_rate(per, e), -_speed(per, e)))
    out = []
    for e in one:
        s = e["solver"]
        if _rate(per, e) >= _rate(per, best) - MARGIN:
            continue
        causes = per[s].get("failure_causes", {})
        total = sum(causes.values())
        if total:
            cause, n = max(causes.items(), key=lambda kv: (kv[1], -CAUSES.index(kv[0])))
            why = (
                f"its dominant failure cause is {cause} ({n} of {total} failures, {pct(n / total)})"
            )
        else:
            why = "no failure cause recorded"
        out.append(
            f"`{s}` succeeds on {pct(_rate(per, e))}, "
            f"{100 * (_rate(per, best) - _rate(per, e)):.1f} points below `{best['solver']}`: "
            f"{why} {_cite(s, 'failure_causes')}."
        )
    return out


def _violation_lines(per: dict[str, Any], entries: list[dict]) -> list[str]:
    """Every false success or run outside the limits; or that there was none."""
    out = []
    for e in entries:
        s = e["solver"]
        fs, out_lim = per[s]["false_successes"], per[s].get("violations_above_tol", 0)
        if fs or out_lim:
            out.append(
                f"`{s}`: {fs} false successes (claimed, not verified) and {out_lim} runs outside "
                f"the limits, largest violation {per[s].get('max_limit_violation', 0.0):.1e} "
                f"{_cite(s, 'false_successes')}."
            )
    if not out:
        out.append(
            "No solver claimed a success that Pinocchio's FK and the limits do not confirm, "
            "and none left the limits (`summary.json` false_successes, violations_above_tol)."
        )
    return out


def findings(summary: dict[str, Any], run_solvers: list[dict[str, Any]]) -> list[str]:
    """The findings, each one sentence citing its sources (see the module for the rules)."""
    per = summary["solvers"]
    entries = [e for e in run_solvers if e["solver"] in per]
    rated = [e for e in entries if per[e["solver"]]["success_rate_feasible"] is not None]
    if not rated:
        return ["No solver ran on a feasible target: nothing to compare."]
    one = [e for e in rated if not _multi_start(e)]
    multi = [e for e in rated if _multi_start(e)]
    return [
        *_best_lines(per, one, multi),
        *_rejection_lines(per, entries),
        *_below_best_lines(per, one),
        *_violation_lines(per, entries),
    ]
