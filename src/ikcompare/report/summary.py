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
  ``near_legal`` and ``near_illegal``: a guess near a legal branch, or near one that
  breaks a limit, clipped into the box);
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
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from ikcompare.models.arrays import FloatArray
from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.results.rows import ResultRow, TimingRow
from ikcompare.results.table import Table

SHIFT_US = 10.0
MAIN_SETS = ("legal", "disc", "special")
INFEASIBLE_CLASSES = ("limit_blocked", "unreachable")


def _percentiles(values: Sequence[float] | FloatArray) -> dict[str, float | None]:
    if len(values) == 0:
        return {"p50": None, "p95": None, "max": None}
    arr = np.asarray(values, dtype=np.float64)
    return {
        "p50": float(np.percentile(arr, 50)),
        "p95": float(np.percentile(arr, 95)),
        "max": float(np.max(arr)),
    }


def _rate(num: int, den: int) -> float | None:
    return num / den if den else None


def shifted_geomean(values: Sequence[float] | FloatArray, shift: float = SHIFT_US) -> float:
    """Shifted geometric mean of positive ``values``."""
    arr = np.asarray(values, dtype=np.float64)
    return float(np.exp(np.mean(np.log(arr + shift))) - shift)


#: Most combinations of coded values marked in an array (:func:`_per_value`); more: tuples.
DENSE_COMBINATIONS = 1 << 24
#: Coded values: (N,) each row's index among the distinct values, and those values.
Coded = tuple[np.ndarray, list[Any]]


def _codes(column: np.ndarray) -> Coded:
    """``column`` coded by its distinct values (one dictionary look-up per row)."""
    values = column.tolist()
    index = {v: i for i, v in enumerate(dict.fromkeys(values))}
    codes = np.fromiter(map(index.__getitem__, values), dtype=np.int64, count=len(values))
    return codes, list(index)


def _per_value(fn: Callable[..., Any], *coded: Coded, dtype: Any = object) -> np.ndarray:
    """``fn`` of each row's values of coded columns, computed once per combination present.

    A report's text columns hold a few labels over a million rows, so the Python function
    runs a few times. The combinations are the codes' in mixed radix, at most the product
    of the distinct counts; that product is small (labels), so the present ones are marked
    in an array of that size instead of sorted.
    """
    sizes = [len(distinct) for _, distinct in coded]
    size = math.prod(sizes)
    if size > DENSE_COMBINATIONS:  # many distinct values: the combinations as tuples
        keys = list(zip(*(np.asarray(d, dtype=object)[c].tolist() for c, d in coded), strict=True))
        value = {key: fn(*key) for key in dict.fromkeys(keys)}
        return np.array(list(map(value.__getitem__, keys)), dtype=dtype)
    combined = np.zeros(len(coded[0][0]), dtype=np.int64)
    for (codes, _), n in zip(coded, sizes, strict=True):
        combined = combined * n + codes
    present = np.zeros(size, dtype=bool)
    present[combined] = True
    keys_at = np.flatnonzero(present)
    values = []
    for key in keys_at.tolist():
        args = []
        for (_, distinct), n in zip(reversed(coded), reversed(sizes), strict=True):
            key, k = divmod(key, n)
            args.append(distinct[k])
        values.append(fn(*reversed(args)))
    table = np.empty(size, dtype=dtype)
    table[keys_at] = values
    out: np.ndarray = table[combined]
    return out


def _legal_count(legal_branches: str) -> int:
    return legal_branches.count(";") + 1 if legal_branches else 0


def _is_legal(branch: str | None, legal_branches: str) -> bool:
    return branch is not None and bool(legal_branches) and branch in legal_branches.split(";")


class _Selected:
    """The rows of ``table`` selected by a mask, each column taken when it is first read.

    A summary reads about half of a results table's columns: taking only those spares a
    copy of the rest for every solver of a million-row run.
    """

    def __init__(self, table: Table[ResultRow] | _Selected, mask: np.ndarray) -> None:
        """Rows ``mask`` of ``table``."""
        self._table, self._mask = table, mask
        self._taken: dict[str, np.ndarray] = {}
        self._len = int(np.count_nonzero(mask))

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` of the selected rows."""
        if name not in self._taken:
            self._taken[name] = self._table[name][self._mask]
        return self._taken[name]

    def __len__(self) -> int:
        """The number of selected rows."""
        return self._len


def _solver_summary(
    rows: Table[ResultRow] | _Selected, times: FloatArray, cols: dict[str, Any]
) -> dict:
    """The summary entry of one solver's main-set rows (``rows``, ``times`` [µs])."""
    n = len(rows)
    feas = rows["target_class"] == "feasible"
    infeasible = np.isin(rows["target_class"], INFEASIBLE_CLASSES)
    success, converged, within = rows["success"], rows["converged"], rows["within_limits"]
    claimed = rows["claimed_success"]
    one_legal = feas & (cols["legal"] == 1)
    two_legal = feas & (cols["legal"] == 2)
    two_success = two_legal & success
    illegal_landing = one_legal & converged & (~within | ~cols["branch_legal"])
    branch = rows["branch"]
    landed = Counter(branch[feas & success].tolist())
    per_branch = dict(sorted((str(b), c) for b, c in landed.items() if b))
    failed = feas & ~success
    kinds, ok = cols["kind"][feas], success[feas]
    by_guess = {str(k): ok[kinds == k] for k in set(kinds.tolist())}
    viol = rows["max_limit_violation"]
    same_branch = (branch == rows["guess_branch"]) & two_success
    return {
        "runs": n,
        "feasible_runs": int(feas.sum()),
        "success_rate_feasible": _rate(int((success & feas).sum()), int(feas.sum())),
        "infeasible_runs": int(infeasible.sum()),
        "correct_rejection_rate": _rate(int((~claimed & infeasible).sum()), int(infeasible.sum())),
        "limit_violation_rate": _rate(int((~within).sum()), n),
        "false_successes": int(rows["false_success"].sum()),
        "unclaimed_successes": int((success & ~claimed).sum()),
        "max_limit_violation": float(viol.max()) if n else 0.0,
        "violations_above_tol": int((viol > LIMIT_TOL).sum()),
        "success_by_guess": {
            k: {"runs": int(v.size), "success_rate": _rate(int(v.sum()), int(v.size))}
            for k, v in sorted(by_guess.items())
        },
        "feasible_failures": int(failed.sum()),
        "seam_failures": int((rows["across_seam"] & failed).sum()),
        "error_feasible": _percentiles(rows["error"][feas]),
        "iterations": _percentiles(rows["iterations"].astype(np.float64)),
        "time_us": _percentiles(times),
        "time_shgeom_us": shifted_geomean(times) if n else None,
        "two_legal_runs": int(two_legal.sum()),
        "nearest_branch_rate": _rate(int(same_branch.sum()), int(two_success.sum())),
        "one_legal_runs": int(one_legal.sum()),
        "one_legal_success_rate": _rate(int((success & one_legal).sum()), int(one_legal.sum())),
        "one_legal_illegal_branch_rate": _rate(int(illegal_landing.sum()), int(one_legal.sum())),
        "one_legal_fail_rate": _rate(int((~converged & one_legal).sum()), int(one_legal.sum())),
        "successes_per_branch": per_branch,
        "statuses": _counts(rows["status"].tolist()),
    }


def summarise(
    rows: Table[ResultRow], timings: Sequence[float] | FloatArray, solvers: Sequence[str]
) -> dict[str, Any]:
    """The summary dictionary (written as ``summary.json``), from the rows' columns."""
    main_mask = np.isin(rows["target_set"], MAIN_SETS)
    main = rows if main_mask.all() else rows.take(main_mask)  # a copy only when needed
    times = np.asarray(timings, dtype=np.float64)[main_mask]
    ids, first = np.unique(main["target_id"], return_index=True)
    classes = _counts(main["target_class"][first].tolist())
    legal = _codes(main["legal_branches"])  # ``;``-separated labels ("" for none)
    cols = {
        "legal": _per_value(_legal_count, legal, dtype=int),
        "branch_legal": _per_value(_is_legal, _codes(main["branch"]), legal, dtype=bool),
        "kind": _per_value(guess_kind, _codes(main["guess"]), legal),
    }
    per_solver: dict[str, dict[str, Any]] = {}
    for s in solvers:
        mine = main["solver"] == s
        sub = {k: v[mine] for k, v in cols.items()}
        per_solver[s] = _solver_summary(_Selected(main, mine), times[mine], sub)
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
        "targets": int(ids.size),
        "target_classes": classes,
        "runs": len(main),
        "solvers": per_solver,
    }


def latency_summary(
    rows: Table[ResultRow], latency: Table[TimingRow] | None, solvers: Sequence[str]
) -> dict[str, dict[str, Any]]:
    """Per solver: ``latency_us`` (p50, p50_ci, p95, max [µs]) and ``latency_samples``.

    ``p50_ci``: the 95 % interval of the p50 (:func:`median_interval`). Over its rows of
    the latency sample; empty when the report has no ``latency.csv``.
    """
    if latency is None or not len(latency):
        return {}
    solver = rows["solver"][latency["row"]]
    times = latency["time_us"]
    out = {}
    for s in solvers:
        mine = times[solver == s]
        stats: dict[str, Any] = _percentiles(mine)
        stats["p50_ci"] = median_interval(mine)
        out[s] = {"latency_us": stats, "latency_samples": int(mine.size)}
    return out


#: The normal quantile of the median's 95 % interval.
Z95 = 1.959963984540054


def median_interval(values: Sequence[float] | FloatArray) -> list[float] | None:
    r"""A distribution-free 95 % confidence interval of the median: two order statistics.

    With the n values sorted, :math:`[x_{(j)}, x_{(k)}]`, ranks (from 1)
    :math:`j = \lfloor n/2 - z\sqrt{n}/2 \rfloor` and
    :math:`k = \lceil 1 + n/2 + z\sqrt{n}/2 \rceil` (:math:`z = 1.96`; the normal
    approximation of the binomial count below the median), clipped to [1, n]. It assumes
    only that the values are independent draws of one distribution. None without values.
    """
    arr = np.sort(np.asarray(values, dtype=np.float64))
    n = arr.size
    if n == 0:
        return None
    half = Z95 * math.sqrt(n) / 2
    j = min(max(math.floor(n / 2 - half), 1), n)
    k = min(max(math.ceil(1 + n / 2 + half), 1), n)
    return [float(arr[j - 1]), float(arr[k - 1])]


def guess_kind(guess: str, legal_branches: str = "") -> str:
    """The kind of an initial guess: fixed, random, zero, near_legal or near_illegal.

    ``near_<label>`` is ``near_legal`` when ``<label>`` is one of the target's legal
    branches (``legal_branches``, ``;``-separated), else ``near_illegal``: a start near a
    branch that breaks a limit, clipped into the box (DEFINITIONS.md, Start kinds).
    """
    if not guess.startswith("near_"):
        return guess
    legal = legal_branches.split(";") if legal_branches else []
    return "near_legal" if guess[len("near_") :] in legal else "near_illegal"


def _counts(values: Iterable[str]) -> dict[str, int]:
    return dict(sorted(Counter(values).items()))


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


def probability_cells(data: Any, solver: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(cell index, runs, successes)`` of one solver on a success-probability map.

    Feasible target cells only (``target_class``), and only those it ran on.
    """
    outs = data.outcomes.get(solver, [])
    n_cells = int(data.iy.max()) + 1 if data.iy.size else 0
    ok = np.array([o == "success" for o in outs], dtype=float)
    ran = np.array([o != "" for o in outs], dtype=float)
    feasible = np.array([c == "feasible" for c in data.fixed["target_class"]], dtype=float)
    runs = np.zeros(n_cells)
    hits = np.zeros(n_cells)
    np.add.at(runs, data.iy, ran * feasible)
    np.add.at(hits, data.iy, ok * feasible)
    cells = np.flatnonzero(runs > 0)
    return cells, runs[cells], hits[cells]


def success_probability(data: Any, solvers: Sequence[str]) -> dict[str, Any]:
    """Per solver, over the feasible cells of the success-probability map it ran on.

    ``mean``: the mean over cells of the fraction of starts that succeed; ``p10``: its
    10th percentile; ``always`` and ``never``: the shares of cells solved from every start
    and from none.
    """
    out: dict[str, Any] = {"starts": int(data.ix.max()) + 1 if data.ix.size else 0}
    per: dict[str, Any] = {}
    for s in solvers:
        _, runs, hits = probability_cells(data, s)
        p = hits / runs if runs.size else np.empty(0)
        some = bool(p.size)
        per[s] = {
            "cells": int(p.size),
            "mean": float(p.mean()) if some else None,
            "p10": float(np.percentile(p, 10)) if some else None,
            "always": float(np.mean(p == 1.0)) if some else None,
            "never": float(np.mean(p == 0.0)) if some else None,
        }
    out["solvers"] = per
    return out
