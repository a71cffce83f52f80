"""One chunk of a comparison: solve, verify and classify every (target, guess, solver).

Every chunk prepares its own solvers (so warm-start state never crosses
chunks) and draws its random numbers from generators seeded by
``(seed, target id)``: a chunk's rows depend on nothing but the chunk.
"""

from __future__ import annotations

import numpy as np

from ikcompare.compare.maps import MapPlan, MapSolve, solve_map
from ikcompare.compare.plan import Chunk, RunSpec
from ikcompare.compare.seam import across_seam
from ikcompare.compare.targets import Target, initial_guesses
from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import ChainModel
from ikcompare.results.rows import BranchRow, IntervalRow, ResultRow
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import Branches, FloatArray, Solutions
from ikcompare.solvers.core.result import IKResult
from ikcompare.solvers.solver import Solver, make_solver

ChunkOutput = tuple[list[ResultRow], list[float], list[BranchRow], list[IntervalRow]]

_MODELS: dict[tuple[object, ...], ChainModel] = {}


def chunk_model(spec: RunSpec) -> ChainModel:
    """The chain's model in this process, built (and the solvers warmed up) once."""
    c = spec.chain
    # by content: every chunk a worker receives carries its own unpickled copy of the chain
    key = (c.name, c.source, c.topology, *c.lengths, *c.lower, *c.upper, spec.solvers, spec.pose)
    if key not in _MODELS:
        _MODELS.clear()
        model = spec.chain.build()
        # warm-up: the first call of a process pays lazy imports and library set-up,
        # which would otherwise show as a timing outlier of one row
        q = default_q0(spec.chain)
        target = model.fk(q)
        for s in spec.solvers:
            make_solver(model, s, spec.common).solve(target if spec.pose else target[:2], q)
        _MODELS[key] = model
    return _MODELS[key]


def target_rng(seed: int, target_id: int) -> np.random.Generator:
    """The generator of one target's random guesses."""
    return np.random.default_rng([seed, target_id])


def make_row(
    spec: RunSpec,
    target: Target,
    sol: Solutions,
    guess: str,
    q0: FloatArray,
    res: IKResult,
    model: ChainModel,
) -> ResultRow:
    """Verify and classify one (target, guess) result of one solver."""
    chain = spec.chain
    v = verify(model, sol, res, target.values, q0, spec.tolerances)
    return ResultRow(
        target_id=target.id,
        target_set=target.set,
        x=target.values[0],
        y=target.values[1],
        phi_target=target.values[2] if len(target.values) == 3 else None,
        target_class=sol.target_class,
        boundary=sol.boundary,
        legal_branches=";".join(sol.legal_labels),
        n_branches=sol.count,
        guess=guess,
        guess_branch=sol.nearest(chain, q0)[0] or "",
        across_seam=across_seam(chain, sol, q0),
        q0=tuple(float(v) for v in q0),
        solver=res.solver,
        status=v.status,
        claimed_success=v.claimed_success,
        converged=v.converged,
        within_limits=v.within_limits,
        success=v.success,
        false_success=v.false_success,
        error=v.error,
        max_limit_violation=v.max_limit_violation,
        iterations=v.iterations,
        restarts=v.restarts,
        branch=v.branch,
        phi=v.phi,
        on_legal_family=v.on_legal_family,
        q=tuple(float(x) for x in v.q),
    )


def solution_rows(target: Target, sol: Solutions) -> tuple[list[BranchRow], list[IntervalRow]]:
    """The ``branches.csv`` rows (or ``intervals.csv`` rows of a family) of one target."""
    if isinstance(sol, Branches):
        rows = [
            BranchRow(
                target.id,
                b.label,
                b.within_limits,
                b.fk_error,
                len(b.representatives),
                tuple(float(v) for v in b.q),
            )
            for b in sol.branches
        ]
        return rows, []
    intervals = [
        IntervalRow(target.id, fam.elbow, kind, lo, hi)
        for fam in sol.family
        for kind, ivs in (("exists", fam.exists), ("legal", fam.legal))
        for lo, hi in ivs
    ]
    return [], intervals


def run_chunk(spec: RunSpec, chunk: Chunk) -> ChunkOutput:
    """Rows, timings, branch rows and interval rows of one chunk."""
    model = chunk_model(spec)
    solvers = [make_solver(model, s, spec.common) for s in spec.solvers]
    rows: list[ResultRow] = []
    times: list[float] = []
    brows: list[BranchRow] = []
    ivs: list[IntervalRow] = []
    items: list[tuple[Target, Solutions, str, FloatArray]] = []
    for target in chunk.targets:
        sol = closed_form.solve(model, target.values)
        b_rows, i_rows = solution_rows(target, sol)
        brows.extend(b_rows)
        ivs.extend(i_rows)
        rng = target_rng(spec.seed, target.id)
        if target.set == "grid":
            guesses = [("fixed", initial_guesses(spec.chain, sol, 0, rng)[0][1])]
        else:
            guesses = initial_guesses(spec.chain, sol, spec.n_random, rng, spec.zero_start)
        items.extend((target, sol, guess, q0) for guess, q0 in guesses)
    per_solver = [solve_items(spec, solver, items) for solver in solvers]
    for k, (target, sol, guess, q0) in enumerate(items):
        for results, times_us in per_solver:
            row = make_row(spec, target, sol, guess, q0, results[k], model)
            rows.append(row)
            times.append(times_us[k])
    return rows, times, brows, ivs


def solve_items(
    spec: RunSpec, solver: Solver, items: list[tuple[Target, Solutions, str, FloatArray]]
) -> tuple[list[IKResult], list[float]]:
    """Every item's result and time [µs]: one batched call, or one solve per item.

    A batched call's time is shared equally: the time per target.
    """
    if not items:
        return [], []
    if spec.scalar or solver.batch_reason:
        results = [solver.solve(t.values, q0) for t, _, _, q0 in items]
        return results, [r.time_s * 1e6 for r in results]
    targets = np.array([t.values for t, _, _, _ in items])
    q0s = np.array([q0 for _, _, _, q0 in items])
    batch = solver.solve_batch(targets, q0s, mode="batch")
    per = batch.time_s * 1e6 / len(items)
    return [batch.result(i) for i in range(len(items))], [per] * len(items)


#: A unit of work: ``("chunk", chunk index, "", 0)`` or ``("map", map index, solver spec, block)``.
Task = tuple[str, int, str, int]


def run_task(
    spec: RunSpec, task: Task, plans: list[MapPlan], chunks: list[Chunk]
) -> ChunkOutput | MapSolve:
    """The output of one task."""
    kind, index, solver, block = task
    if kind == "map":
        return solve_map(spec, plans[index], solver, chunk_model(spec), block)
    return run_chunk(spec, chunks[index])


def work(args: tuple[RunSpec, Task, list[MapPlan], list[Chunk]]) -> tuple[Task, object]:
    """A pool worker's entry point: ``(task, its output)``."""
    spec, task, plans, chunks = args
    return task, run_task(spec, task, plans, chunks)
