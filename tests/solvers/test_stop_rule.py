"""One stop rule: the per-target loop, the batched engine, the two-joint kernel and the peer loop
end every start with the same status after the same iterations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.models import load_chain
from ikcompare.solvers.batch import loop as batch_loop
from ikcompare.solvers.core.problem import IKProblem
from ikcompare.solvers.peers.info import PeerSettings
from ikcompare.solvers.peers.loop import step_loop
from ikcompare.solvers.solver import make_solver

#: No projection and no restarts: the peer loop takes the step as given (as pink and mink do).
SPEC = "dls[limits=ignore,max_iterations=60]"


def _work(seed: int, n: int = 80):
    chain = load_chain("rr")
    model = chain.build()
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-math.pi, math.pi, n)
    radius = rng.uniform(0.05, 1.4, n) * chain.reach  # reachable, near the base, out of reach
    targets = np.c_[radius * np.cos(angle), radius * np.sin(angle)]
    q0 = rng.uniform(-math.pi, math.pi, (n, 2))
    return model, targets, q0


@pytest.mark.parametrize("seed", [1, 2])
def test_the_four_paths_stop_alike(seed, monkeypatch) -> None:
    model, targets, q0 = _work(seed)
    kernel = make_solver(model, SPEC)
    general = make_solver(model, SPEC)
    assert kernel._kernel is not None  # the two-joint kernel runs this spec on RR
    traced = make_solver(model, "dls[limits=ignore,max_iterations=60,trace=true]")
    assert traced._kernel is None  # a trace runs the general per-target loop
    monkeypatch.setattr(batch_loop, "TAIL", -1)
    monkeypatch.setattr(batch_loop, "LAST", -1)
    batch = general.solve_batch(targets, q0, mode="batch")
    method, config = traced.method, traced.config
    for i, (t, q) in enumerate(zip(targets, q0, strict=True)):
        k = kernel.solve(t.tolist(), q.tolist())
        g = traced.solve(t, q)
        problem = IKProblem(model, traced._limits, t, q, traced._kin)

        def error(x, problem=problem):
            return problem.residual(x.tolist())[2]

        def step(x, problem=problem):
            e, jac, err = problem.residual(x.tolist())
            dq = method.step(problem, x.tolist(), e, jac, err)
            norm = math.sqrt(sum(v * v for v in dq))
            scale = min(1.0, config.loop.step_max / norm)
            return x + scale * np.array(dq)

        p = step_loop(PeerSettings(config.loop.tol, config.loop.max_iterations), q, error, step)
        statuses = {k.status, g.status, str(batch.status[i]), p.status}
        assert len(statuses) == 1, (i, k.status, g.status, batch.status[i], p.status)
        assert k.iterations == g.iterations == batch.iterations[i] == p.iterations
    assert {"converged", "stalled"} <= set(batch.status.tolist())
