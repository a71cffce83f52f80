"""One chunk of a comparison: solve, verify and classify every (target, guess, solver).

Every chunk prepares its own solvers (so warm-start state never crosses
chunks) and draws its random numbers from generators seeded by
``(seed, target id)``: a chunk's rows depend on nothing but the chunk.
"""

from __future__ import annotations

import functools

import numpy as np

from ikcompare.compare.chunk_rows import Item, chunk_table, interleave
from ikcompare.compare.clock import charged, on_cpu
from ikcompare.compare.maps import MapPlan, MapSolve, solve_map
from ikcompare.compare.plan import Chunk, RunSpec
from ikcompare.compare.targets import Target, initial_guesses
from ikcompare.compare.verify import default_q0
from ikcompare.models import ChainModel
from ikcompare.results.rows import BranchRow, IntervalRow, ResultRow
from ikcompare.results.table import Table
from ikcompare.solvers.batch.result import BatchResult, gather
from ikcompare.solvers.closed_form.solutions import Branches, FloatArray, Solutions
from ikcompare.solvers.solver_protocol import AnySolver

ChunkOutput = tuple[Table[ResultRow], FloatArray, list[BranchRow], list[IntervalRow]]

_MODELS: dict[tuple[object, ...], ChainModel] = {}


def chunk_model(spec: RunSpec) -> ChainModel:
    """The chain's model in this process, built (and the solvers warmed up) once."""
    c = spec.chain
    # by content: every chunk a worker receives carries its own unpickled copy of the chain
    key = (
        c.name,
        c.source,
        c.topology,
        *c.lengths,
        *c.lower,
        *c.upper,
        spec.all_solvers,
        spec.pose,
    )
    if key not in _MODELS:
        _MODELS.clear()
        model = spec.chain.build()
        # warm-up: the first call of a process pays lazy imports and library set-up,
        # which would otherwise show as a timing outlier of one row; the first batched
        # call derives and checks the planar kinematics (0.4-0.7 ms: a third of an RR
        # chunk's call)
        q = default_q0(spec.chain)
        target = model.fk(q)
        t = target if spec.pose else target[:2]
        for s in spec.all_solvers:
            solver = spec.solver(model, s)
            solver.solve(t, q)
            if not (spec.scalar or solver.batch_reason):
                solver.solve_batch([t], [q], mode="batch")
        _MODELS[key] = model
    return _MODELS[key]


def target_rng(seed: int, target_id: int) -> np.random.Generator:
    """The generator of one target's random guesses."""
    return np.random.default_rng([seed, target_id])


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


def chunk_items(spec: RunSpec, chunk: Chunk) -> list[Item]:
    """The chunk's (target, solutions, guess kind, initial guess) items, in row order."""
    chunk = chunk.solved(chunk_model(spec))
    items: list[Item] = []
    for target, sol in zip(chunk.targets, chunk.exact, strict=True):
        rng = target_rng(spec.seed, target.id)
        if target.set == "grid":
            guesses = [("fixed", initial_guesses(spec.chain, sol, 0, rng)[0][1])]
        else:
            guesses = initial_guesses(spec.chain, sol, spec.n_random, rng, spec.zero_start)
        items.extend((target, sol, guess, q0) for guess, q0 in guesses)
    return items


def sample_chunk(spec: RunSpec, first: Chunk) -> Chunk:
    """The sample: the first ``spec.sample_targets`` targets of the first chunk."""
    k = spec.sample_targets
    first = first.solved(chunk_model(spec))
    return Chunk(first.index, first.targets[:k], first.exact[:k])


def run_chunk(spec: RunSpec, chunk: Chunk, sample: bool = False) -> ChunkOutput:
    """Rows, timings [µs], branch rows and interval rows of one chunk.

    ``sample``: the sample solvers' rows of the sample instead (``chunk`` is the first
    chunk; no branch or interval rows: the main rows have them).
    """
    model = chunk_model(spec)
    chunk = chunk.solved(model)  # the closed form of this chunk's targets, here
    if sample:
        chunk = sample_chunk(spec, chunk)
    solvers = [spec.solver(model, s) for s in (spec.sampled if sample else spec.solvers)]
    brows: list[BranchRow] = []
    ivs: list[IntervalRow] = []
    for target, sol in zip(chunk.targets, chunk.exact, strict=True):
        b_rows, i_rows = ([], []) if sample else solution_rows(target, sol)
        brows.extend(b_rows)
        ivs.extend(i_rows)
    items = chunk_items(spec, chunk)
    solved = [solve_items(spec, solver, items) for solver in solvers]
    table = chunk_table(model, items, [b for b, _ in solved], spec.tolerances)
    times = interleave([t for _, t in solved]) if solved and items else np.empty(0)
    return table, times, brows, ivs


def solve_items(
    spec: RunSpec, solver: AnySolver, items: list[Item]
) -> tuple[BatchResult, FloatArray]:
    """Every item's result and throughput time [µs]: one batched call, or one solve per item.

    A batched call's time is shared equally: the time per target. Each call is charged
    :func:`~ikcompare.compare.clock.charged` time.
    """
    if spec.scalar or solver.batch_reason or not items:
        results, times = [], []
        for t, _, _, q0 in items:
            r, cpu = on_cpu(functools.partial(solver.solve, t.values, q0))
            results.append(r)
            times.append(charged(r.time_s, cpu) * 1e6)
        batch = gather(solver.spec, spec.chain.n, results, sum(r.time_s for r in results))
        return batch, np.array(times, dtype=np.float64)
    targets = np.array([t.values for t, _, _, _ in items])
    q0s = np.array([q0 for _, _, _, q0 in items])
    batch, cpu = on_cpu(lambda: solver.solve_batch(targets, q0s, mode="batch"))
    per = charged(batch.time_s, cpu) * 1e6 / len(items)
    return batch, np.full(len(items), per)


#: A unit of work: ``("chunk", chunk index, "", 0)``, ``("sample", 0, "", 0)`` (the sample
#: solvers on the sample) or ``("map", map index, solver spec, block)``.
Task = tuple[str, int, str, int]


def run_task(spec: RunSpec, task: Task, part: MapPlan | Chunk) -> ChunkOutput | MapSolve:
    """The output of one task; ``part``: its map plan, its chunk, or (sample) the first chunk."""
    kind, _, solver, block = task
    if kind == "map":
        assert isinstance(part, MapPlan)
        return solve_map(spec, part, solver, chunk_model(spec), block)
    assert isinstance(part, Chunk)
    return run_chunk(spec, part, sample=kind == "sample")


#: What a pool worker receives: the spec, the task and the one plan or chunk it needs
#: (not every chunk: that would pickle the whole run once per task).
Work = tuple[RunSpec, Task, MapPlan | Chunk]


def work(args: Work) -> tuple[Task, object]:
    """A pool worker's entry point: ``(task, its output)``."""
    spec, task, part = args
    return task, run_task(spec, task, part)
