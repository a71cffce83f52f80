"""The summary's column arithmetic against the rows, one by one."""

from __future__ import annotations

import random
from collections import Counter

import numpy as np
import pytest

from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import run
from ikcompare.models import load_chain
from ikcompare.report import summary as S


def _labels(rng: random.Random, n: int, words: list[str | None]) -> np.ndarray:
    out = np.empty(n, dtype=object)
    out[:] = [rng.choice(words) for _ in range(n)]
    return out


@pytest.mark.parametrize("dense", [True, False])
def test_per_value_is_the_function_of_each_row(monkeypatch, dense: bool) -> None:
    if not dense:  # the path for columns of many distinct values
        monkeypatch.setattr(S, "DENSE_COMBINATIONS", 0)
    rng = random.Random(7)
    branch = _labels(rng, 5000, [None, "elbow_up", "elbow_down", "a;b", ""])
    legal = _labels(rng, 5000, ["", "elbow_up", "elbow_down", "elbow_up;elbow_down"])
    guess = _labels(rng, 5000, ["fixed", "random", "near_elbow_up", "near_elbow_down"])
    got = S._per_value(S._is_legal, S._codes(branch), S._codes(legal), dtype=bool)
    assert got.dtype == bool
    assert got.tolist() == [S._is_legal(b, g) for b, g in zip(branch, legal, strict=True)]
    kinds = S._per_value(S.guess_kind, S._codes(guess), S._codes(legal))
    assert kinds.tolist() == [S.guess_kind(a, b) for a, b in zip(guess, legal, strict=True)]
    counts = S._per_value(S._legal_count, S._codes(legal), dtype=int)
    assert counts.tolist() == [S._legal_count(g) for g in legal]


def test_the_per_solver_metrics_are_those_of_its_rows() -> None:
    spec = RunSpec(
        "rr_limited", load_chain("rr_limited"), ("dls", "qp", "dls_nolimits"), n_legal=30,
        n_disc=30, grid=4, basin_grid=3, n_random=2, basin_targets=1, starts=2,
        start_targets=1, prob_grid=2,
    )  # fmt: skip
    out = run(spec, workers=1, progress=False)
    got = S.summarise(out.rows, out.timings, spec.solvers)
    rows = list(out.rows.rows())
    assert got["runs"] == sum(r.target_set in S.MAIN_SETS for r in rows)
    for s in spec.solvers:
        mine = [r for r in rows if r.solver == s and r.target_set in S.MAIN_SETS]
        feas = [r for r in mine if r.target_class == "feasible"]
        entry = got["solvers"][s]
        assert entry["runs"] == len(mine)
        assert entry["success_rate_feasible"] == sum(r.success for r in feas) / len(feas)
        assert entry["statuses"] == dict(sorted(Counter(r.status for r in mine).items()))
        landed = Counter(r.branch for r in feas if r.success and r.branch)
        assert entry["successes_per_branch"] == dict(sorted(landed.items()))
        one = [r for r in feas if S._legal_count(r.legal_branches) == 1]
        bad = [r for r in one if r.converged and not (r.within_limits and S._is_legal(
            r.branch, r.legal_branches))]  # fmt: skip
        assert entry["one_legal_runs"] == len(one)
        assert entry["one_legal_illegal_branch_rate"] == (len(bad) / len(one) if one else None)
        by_kind = Counter(S.guess_kind(r.guess, r.legal_branches) for r in feas)
        assert {k: v["runs"] for k, v in entry["success_by_guess"].items()} == dict(by_kind)
    assert got["solvers"]["dls_nolimits"]["limit_violation_rate"] > 0  # it can fail
