"""One chunk of a comparison: solve, verify and classify every (target, guess, solver).

Every chunk prepares its own solvers (so warm-start state never crosses
chunks) and draws its random numbers from generators seeded by
``(seed, target id)``: a chunk's rows depend on nothing but the chunk.
"""

from __future__ import annotations

import numpy as np

from ikcompare.compare.plan import Chunk, RunSpec
from ikcompare.compare.targets import Target, initial_guesses
from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import ChainModel
from ikcompare.results.rows import BranchRow, IntervalRow, ResultRow
from ikcompare.solvers import closed_form
from ikcompare.solvers.solution_set import Branches, FloatArray, Solutions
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


def result_row(
    spec: RunSpec,
    target: Target,
    sol: Solutions,
    guess: str,
    q0: FloatArray,
    solver: Solver,
    model: ChainModel,
) -> tuple[ResultRow, float]:
    """Solve, verify and classify one (target, guess, solver); the row and its time [µs]."""
    chain = spec.chain
    res = solver.solve(target.values, q0)
    v = verify(model, sol, res, target.values, q0, spec.tolerances)
    row = ResultRow(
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
        q0=tuple(float(v) for v in q0),
        solver=solver.spec,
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
    return row, v.time_us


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
    if chunk.basin:
        target = chunk.targets[0]
        sol = closed_form.solve(model, target.values)
        base = np.array(model.chain.lower + model.chain.upper) * 0.5
        for ix, iy, q1, q2 in chunk.basin:
            q0 = base.copy()
            q0[0], q0[1] = q1, q2
            if spec.chain.n == 3:
                q0[2] = 0.0 if spec.chain.lower[2] <= 0.0 <= spec.chain.upper[2] else base[2]
            for solver in solvers:
                row, t = result_row(spec, target, sol, f"basin_{ix}_{iy}", q0, solver, model)
                rows.append(row)
                times.append(t)
        return rows, times, brows, ivs
    for target in chunk.targets:
        sol = closed_form.solve(model, target.values)
        b_rows, i_rows = solution_rows(target, sol)
        brows.extend(b_rows)
        ivs.extend(i_rows)
        rng = target_rng(spec.seed, target.id)
        if target.set == "grid":
            guesses = [("fixed", initial_guesses(spec.chain, sol, 0, rng)[0][1])]
        else:
            guesses = initial_guesses(spec.chain, sol, spec.n_random, rng)
        for guess, q0 in guesses:
            for solver in solvers:
                row, t = result_row(spec, target, sol, guess, q0, solver, model)
                rows.append(row)
                times.append(t)
    return rows, times, brows, ivs


def work(args: tuple[RunSpec, Chunk]) -> tuple[int, ChunkOutput]:
    """A pool worker's entry point: ``(chunk index, its output)``."""
    spec, chunk = args
    return chunk.index, run_chunk(spec, chunk)
