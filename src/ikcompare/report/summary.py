r"""Metrics of a comparison run, computed from the results rows alone.

Per solver, over the runs on the ``legal``, ``disc`` and ``special`` targets
(grid and basin runs feed the maps only):

* success rate on ``feasible`` targets;
* correct-rejection rate on ``limit_blocked`` and ``unreachable`` targets: the
  solver did not claim success;
* limit-violation rate, the largest violation and the runs above the limit
  tolerance; false successes (claimed, not verified) and unclaimed successes
  (verified, not claimed);
* success on feasible targets by initial-guess kind (``fixed``, ``random``,
  ``near``: a guess near a branch);
* failures on feasible targets, and among them those whose every legal solution
  is across ±π from the start on a full-circle joint (``seam``);
* verified error, iterations, time per solve: p50, p95, max; time also as the
  shifted geometric mean :math:`\exp(\overline{\log(t + s)}) - s`,
  :math:`s` = :data:`SHIFT_US`, normalised to the fastest solver;
* branch behaviour on feasible targets: with two legal branches, the share of
  successes landing on the branch nearest the initial guess; with one legal
  branch, the shares that succeed, converge onto the illegal branch, or fail.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.results.rows import ResultRow

SHIFT_US = 10.0
MAIN_SETS = ("legal", "disc", "special")


def _pct(values: Sequence[float]) -> dict[str, float | None]:
    if not values:
        return {"p50": None, "p95": None, "max": None}
    arr = np.asarray(values, dtype=np.float64)
    return {
        "p50": float(np.percentile(arr, 50)),
        "p95": float(np.percentile(arr, 95)),
        "max": float(np.max(arr)),
    }


def _rate(num: int, den: int) -> float | None:
    return num / den if den else None


def shifted_geomean(values: Sequence[float], shift: float = SHIFT_US) -> float:
    """Shifted geometric mean of positive ``values``."""
    arr = np.asarray(values, dtype=np.float64)
    return float(np.exp(np.mean(np.log(arr + shift))) - shift)


def summarise(
    rows: Sequence[ResultRow], timings: Sequence[float], solvers: Sequence[str]
) -> dict[str, Any]:
    """The summary dictionary (written as ``summary.json``)."""
    main = [(r, t) for r, t in zip(rows, timings, strict=True) if r.target_set in MAIN_SETS]
    targets: dict[int, ResultRow] = {}
    for r, _ in main:
        targets.setdefault(int(r.target_id), r)
    classes: dict[str, int] = {}
    for r in targets.values():
        c = str(r.target_class)
        classes[c] = classes.get(c, 0) + 1
    per_solver: dict[str, dict[str, Any]] = {}
    for s in solvers:
        runs = [(r, t) for r, t in main if r.solver == s]
        feas = [r for r, _ in runs if r.target_class == "feasible"]
        infeasible = [r for r, _ in runs if r.target_class in ("limit_blocked", "unreachable")]
        one_legal = [r for r in feas if len(r.legal) == 1]
        two_legal = [r for r in feas if len(r.legal) == 2]
        two_success = [r for r in two_legal if r.success]
        illegal_landing = [
            r for r in one_legal if r.converged and (not r.within_limits or r.branch not in r.legal)
        ]
        per_branch: dict[str, int] = {}
        for r in feas:
            if r.success and r.branch:
                per_branch[str(r.branch)] = per_branch.get(str(r.branch), 0) + 1
        failed = [r for r in feas if not r.success]
        by_guess: dict[str, list[bool]] = {}
        for r in feas:
            by_guess.setdefault(guess_kind(str(r.guess)), []).append(bool(r.success))
        per_solver[s] = {
            "runs": len(runs),
            "feasible_runs": len(feas),
            "success_rate_feasible": _rate(sum(bool(r.success) for r in feas), len(feas)),
            "infeasible_runs": len(infeasible),
            "correct_rejection_rate": _rate(
                sum(not r.claimed_success for r in infeasible), len(infeasible)
            ),
            "limit_violation_rate": _rate(sum(not r.within_limits for r, _ in runs), len(runs)),
            "false_successes": sum(bool(r.false_success) for r, _ in runs),
            "unclaimed_successes": sum(bool(r.success and not r.claimed_success) for r, _ in runs),
            "max_limit_violation": max(
                (float(r.max_limit_violation) for r, _ in runs), default=0.0
            ),
            "violations_above_tol": sum(float(r.max_limit_violation) > LIMIT_TOL for r, _ in runs),
            "success_by_guess": {
                k: {"runs": len(v), "success_rate": _rate(sum(v), len(v))}
                for k, v in sorted(by_guess.items())
            },
            "feasible_failures": len(failed),
            "seam_failures": sum(bool(r.across_seam) for r in failed),
            "error_feasible": _pct([float(r.error) for r in feas]),
            "iterations": _pct([float(r.iterations) for r, _ in runs]),
            "time_us": _pct([t for _, t in runs]),
            "time_shgeom_us": shifted_geomean([t for _, t in runs]) if runs else None,
            "two_legal_runs": len(two_legal),
            "nearest_branch_rate": _rate(
                sum(r.branch == r.guess_branch for r in two_success), len(two_success)
            ),
            "one_legal_runs": len(one_legal),
            "one_legal_success_rate": _rate(
                sum(bool(r.success) for r in one_legal), len(one_legal)
            ),
            "one_legal_illegal_branch_rate": _rate(len(illegal_landing), len(one_legal)),
            "one_legal_fail_rate": _rate(sum(not r.converged for r in one_legal), len(one_legal)),
            "successes_per_branch": dict(sorted(per_branch.items())),
            "statuses": _counts(str(r.status) for r, _ in runs),
        }
    fastest = min(
        (
            float(v["time_shgeom_us"])
            for v in per_solver.values()
            if v["time_shgeom_us"] is not None
        ),
        default=math.nan,
    )
    for v in per_solver.values():
        sg = v["time_shgeom_us"]
        v["time_shgeom_normalised"] = (
            float(sg) / fastest if sg is not None and fastest > 0 else None
        )
    return {
        "targets": len(targets),
        "target_classes": dict(sorted(classes.items())),
        "runs": len(main),
        "solvers": per_solver,
    }


def guess_kind(guess: str) -> str:
    """The kind of an initial guess: ``fixed``, ``random``, ``near`` (``near_<label>``)."""
    return "near" if guess.startswith("near_") else guess


def _counts(values: Iterable[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        out[v] = out.get(v, 0) + 1
    return dict(sorted(out.items()))


def random_starts(data: Any, solvers: Sequence[str]) -> dict[str, Any]:
    """Success from random legal starts, target by target (the random-starts map).

    Per solver: the mean over targets of the share of its starts that succeed, its
    10th percentile, the shares of targets solved from every start and from none, and
    its starts per target (a per-target-only solver runs the first few of them).
    """
    n_targets = int(data.iy.max()) + 1 if data.iy.size else 0
    n_starts = int(data.ix.max()) + 1 if data.ix.size else 0
    out: dict[str, Any] = {"targets": n_targets, "starts": n_starts, "solvers": {}}
    fails = ("failed", "outside limits", "")
    for s in solvers:
        outs = data.outcomes.get(s)
        if outs is None:
            continue
        ok = np.array([o not in fails for o in outs], dtype=float)
        ran = np.array([o != "" for o in outs], dtype=float)
        per = np.zeros(n_targets)
        runs = np.zeros(n_targets)
        np.add.at(per, data.iy, ok)
        np.add.at(runs, data.iy, ran)
        ran = runs > 0  # a per-target-only solver runs on the first targets only
        per = per[ran] / runs[ran]
        some = bool(per.size)
        out["solvers"][s] = {
            "starts": int(runs.max()) if n_targets else 0,
            "targets": int(per.size),
            "mean_success": float(per.mean()) if some else None,
            "p10_success": float(np.percentile(per, 10)) if some else None,
            "all_starts": float(np.mean(per == 1.0)) if some else None,
            "no_start": float(np.mean(per == 0.0)) if some else None,
        }
    return out
