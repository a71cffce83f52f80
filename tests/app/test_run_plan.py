"""A run resolves each solver spec once and solves each target's closed form once (the
first chunk's at most twice: in its worker and in the plan)."""

from __future__ import annotations

import collections

import pytest

from ikcompare.compare import plan as plan_module
from ikcompare.compare.plan import CHUNK, RunSpec
from ikcompare.compare.run import run
from ikcompare.models import load_chain
from ikcompare.solvers import closed_form
from ikcompare.solvers import solver as solver_module

SOLVERS = ("dls", "dls_restarts", "qp", "lsq", "qp[backend=daqp]")


@pytest.mark.parametrize(("chain", "pose"), [("rr_limited", False), ("rrr", False), ("rrr", True)])
def test_one_resolve_per_solver_and_one_closed_form_per_target(monkeypatch, chain, pose) -> None:
    """Counted through every door: the plan's resolve, ``make_solver`` and ``closed_form.solve``.

    Chunks, success, basin and random-starts maps, traces and basin picks all run.
    """
    resolves: collections.Counter[str] = collections.Counter()
    solves: collections.Counter[tuple[float, ...]] = collections.Counter()
    real_resolve, real_solve = plan_module.resolve, closed_form.solve

    def counted_resolve(spec, common=None):
        resolves[spec] += 1
        return real_resolve(spec, common)

    def counted_solve(model, target, *args, **kwargs):
        solves[tuple(float(v) for v in target)] += 1
        return real_solve(model, target, *args, **kwargs)

    monkeypatch.setattr(plan_module, "resolve", counted_resolve)
    monkeypatch.setattr(solver_module, "resolve", counted_resolve)
    monkeypatch.setattr(closed_form, "solve", counted_solve)
    spec = RunSpec(
        "plan", load_chain(chain), SOLVERS, pose=pose, n_legal=10, n_disc=10, grid=4,
        basin_grid=4, basin_targets=2, starts=3, start_targets=5, prob_grid=4, seed=3,
    )  # fmt: skip
    out = run(spec, workers=1, progress=False)
    assert dict(resolves) == dict.fromkeys(SOLVERS, 1)
    assert len(out.maps) == 5 and out.traces  # success, 2 basins, probability, random starts
    # each target's once in its chunk; again only for the first chunk's targets, which the
    # plan looks at (basin and random-starts picks, traces, the latency sample)
    values = [tuple(float(v) for v in t.values) for t in out.targets]
    assert set(solves) == set(values)
    first = set(values[:CHUNK])
    assert all(solves[v] <= (2 if v in first else 1) * values.count(v) for v in set(values))
    assert sum(solves.values()) <= len(values) + CHUNK
