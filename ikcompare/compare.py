"""Comparison runs: targets × initial guesses × solvers, verified and classified rows.

Work is split into fixed chunks (:data:`CHUNK` targets, or a slice of a basin
grid). Every chunk draws its random numbers from generators seeded by
``(seed, target id)`` and owns a fresh OSQP context, so a chunk's rows depend
on nothing but the chunk: a parallel run gives byte-identical rows to a serial
one. Wall times are measured but kept apart from the rows (they never repeat).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers import closed_form
from ikcompare.solvers.branches import Branches, FloatArray
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.qp_fast import OsqpContext
from ikcompare.solvers.registry import get_solver, run_solver
from ikcompare.target_sets import Target, initial_guesses, make_targets
from ikcompare.verify import default_q0, elbow_label, joint_distance, verify

CHUNK = 10

Row = dict[str, Any]


@dataclass(frozen=True)
class RunSpec:
    """What one comparison run does.

    Attributes:
        name: Report name (folder under ``reports/``).
        chain: The chain.
        solvers: Numerical solvers compared.
        pose: Pose targets (x, y, φ) instead of position targets (RRR only).
        n_legal: Targets reachable within limits.
        n_disc: Targets uniform over the disc of radius reach.
        grid: Grid side for the maps (0: none), fixed initial guess only.
        n_random: Random initial guesses per target.
        basin_targets: Targets of basin-of-attraction maps.
        basin_grid: Side of the initial-guess grid of a basin map.
        seed: Seed of everything random.
        options: Solver options.
        title: One line describing the run.
    """

    name: str
    chain: Chain
    solvers: tuple[str, ...]
    pose: bool = False
    n_legal: int = 200
    n_disc: int = 200
    grid: int = 25
    n_random: int = 2
    basin_targets: int = 2
    basin_grid: int = 25
    seed: int = 0
    options: IKOptions = field(default_factory=IKOptions)
    title: str = ""


@dataclass
class RunOutput:
    """Everything a run produced (rows are plain dicts, in a fixed order)."""

    rows: list[Row]
    timings: list[float]
    branches: list[Row]
    intervals: list[Row]
    family: list[Row]
    traces: list[Row]
    basins: list[Row]
    targets: list[Target]
    wall_s: float = 0.0


# -- one chunk ------------------------------------------------------------------
_MODELS: dict[tuple[object, ...], ChainModel] = {}


def _model(spec: RunSpec) -> ChainModel:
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
        for solver in spec.solvers:
            run_solver(solver, model, target if spec.pose else target[:2], q, spec.options)
        _MODELS[key] = model
    return _MODELS[key]


def _target_rng(seed: int, target_id: int) -> np.random.Generator:
    return np.random.default_rng([seed, target_id])


def _guess_branch(chain: Chain, br: Branches, q0: FloatArray) -> str:
    if br.family is not None:
        return elbow_label(chain, q0)
    best, dist = "", math.inf
    for b in br.branches:
        d = joint_distance(chain, q0, b.q)
        if d < dist:
            best, dist = b.label, d
    return best


def _result_row(
    spec: RunSpec,
    target: Target,
    br: Branches,
    guess: str,
    q0: FloatArray,
    solver: str,
    model: ChainModel,
    ctx: OsqpContext,
) -> tuple[Row, float]:
    chain = spec.chain
    res = run_solver(solver, model, target.values, q0, spec.options, context=ctx)
    v = verify(model, br, res, target.values, q0, tol=spec.options.tol)
    if br.family is not None:
        legal = ";".join(f.elbow for f in br.family if f.legal)
    else:
        legal = ";".join(b.label for b in br.branches if b.within_limits)
    row: Row = {
        "target_id": target.id,
        "target_set": target.set,
        "x": target.values[0],
        "y": target.values[1],
        "phi_target": target.values[2] if len(target.values) == 3 else None,
        "target_class": br.target_class,
        "boundary": br.boundary,
        "legal_branches": legal,
        "n_branches": len(br.branches) if br.family is None else len(br.family),
        "guess": guess,
        "guess_branch": _guess_branch(chain, br, q0),
    }
    for i in range(chain.n):
        row[f"q0_{i + 1}"] = float(q0[i])
    row.update(
        {
            "solver": solver,
            "status": v.status,
            "claimed_success": v.claimed_success,
            "converged": v.converged,
            "within_limits": v.within_limits,
            "success": v.success,
            "false_success": v.false_success,
            "error": v.error,
            "max_limit_violation": v.max_limit_violation,
            "iterations": v.iterations,
            "restarts": v.restarts,
            "branch": v.branch,
            "phi": v.phi,
            "on_legal_family": v.on_legal_family,
        }
    )
    for i in range(chain.n):
        row[f"q_{i + 1}"] = float(v.q[i])
    return row, v.time_us


def _branch_rows(chain: Chain, target: Target, br: Branches) -> tuple[list[Row], list[Row]]:
    rows, intervals = [], []
    for b in br.branches:
        row: Row = {
            "target_id": target.id,
            "label": b.label,
            "within_limits": b.within_limits,
            "fk_error": b.fk_error,
            "representatives": len(b.representatives),
        }
        for i in range(chain.n):
            row[f"q_{i + 1}"] = float(b.q[i])
        rows.append(row)
    for fam in br.family or ():
        for kind, ivs in (("exists", fam.exists), ("legal", fam.legal)):
            for lo, hi in ivs:
                intervals.append(
                    {"target_id": target.id, "elbow": fam.elbow, "kind": kind, "lo": lo, "hi": hi}
                )
    return rows, intervals


@dataclass(frozen=True)
class Chunk:
    """A unit of work: some targets with all their guesses, or a slice of a basin grid."""

    index: int
    targets: tuple[Target, ...]
    basin: tuple[tuple[int, int, float, float], ...] = ()  # (ix, iy, q1, q2) for targets[0]


def run_chunk(spec: RunSpec, chunk: Chunk) -> tuple[list[Row], list[float], list[Row], list[Row]]:
    """Rows, timings, branch rows and interval rows of one chunk."""
    model = _model(spec)
    ctx = OsqpContext()
    rows: list[Row] = []
    times: list[float] = []
    brows: list[Row] = []
    ivs: list[Row] = []
    if chunk.basin:
        target = chunk.targets[0]
        br = closed_form.solve(spec.chain, target.values, model=model)
        base = np.array(model.chain.lower + model.chain.upper) * 0.5
        for ix, iy, q1, q2 in chunk.basin:
            q0 = base.copy()
            q0[0], q0[1] = q1, q2
            if spec.chain.n == 3:
                q0[2] = 0.0 if spec.chain.lower[2] <= 0.0 <= spec.chain.upper[2] else base[2]
            for solver in spec.solvers:
                row, t = _result_row(spec, target, br, f"basin_{ix}_{iy}", q0, solver, model, ctx)
                rows.append(row)
                times.append(t)
        return rows, times, brows, ivs
    for target in chunk.targets:
        br = closed_form.solve(spec.chain, target.values, model=model)
        b_rows, i_rows = _branch_rows(spec.chain, target, br)
        brows.extend(b_rows)
        ivs.extend(i_rows)
        rng = _target_rng(spec.seed, target.id)
        if target.set == "grid":
            guesses = [("fixed", initial_guesses(spec.chain, br, 0, rng)[0][1])]
        else:
            guesses = initial_guesses(spec.chain, br, spec.n_random, rng)
        for guess, q0 in guesses:
            for solver in spec.solvers:
                row, t = _result_row(spec, target, br, guess, q0, solver, model, ctx)
                rows.append(row)
                times.append(t)
    return rows, times, brows, ivs


def _worker(
    args: tuple[RunSpec, Chunk],
) -> tuple[int, tuple[list[Row], list[float], list[Row], list[Row]]]:
    spec, chunk = args
    return chunk.index, run_chunk(spec, chunk)


# -- the whole run ----------------------------------------------------------------
def basin_targets(spec: RunSpec, targets: Sequence[Target], model: ChainModel) -> list[Target]:
    """Targets for basin maps: prefer ones with two legal branches, then one legal branch."""
    picks: list[Target] = []
    by_legal: dict[int, list[Target]] = {}
    for t in targets:
        if t.set != "legal":
            continue
        br = closed_form.solve(spec.chain, t.values, model=model)
        if br.family is not None:
            n_legal = sum(1 for f in br.family if f.legal)
        else:
            n_legal = len(br.legal)
        by_legal.setdefault(n_legal, []).append(t)
        if len(by_legal.get(2, [])) >= 1 and len(by_legal.get(1, [])) >= 1:
            break
    for k in (2, 1):
        picks.extend(by_legal.get(k, [])[:1])
    for t in by_legal.get(2, [])[1:] + by_legal.get(1, [])[1:]:
        if len(picks) >= spec.basin_targets:
            break
        picks.append(t)
    return picks[: spec.basin_targets]


def make_chunks(spec: RunSpec, targets: Sequence[Target], basins: Sequence[Target]) -> list[Chunk]:
    """The run's work units, in output order."""
    chunks: list[Chunk] = []
    for s in range(0, len(targets), CHUNK):
        chunks.append(Chunk(len(chunks), tuple(targets[s : s + CHUNK])))
    lo, hi = spec.chain.lower, spec.chain.upper
    for t in basins:
        g = spec.basin_grid
        hi0 = lo[0] + 2 * math.pi if spec.chain.full_circle[0] else hi[0]
        ax0 = np.linspace(lo[0], hi0, g, endpoint=not spec.chain.full_circle[0])
        ax1 = np.linspace(lo[1], hi[1], g)
        cells = [(ix, iy, float(ax0[ix]), float(ax1[iy])) for iy in range(g) for ix in range(g)]
        step = max(1, (CHUNK * 40) // max(1, len(spec.solvers)))
        for s in range(0, len(cells), step):
            chunks.append(Chunk(len(chunks), (t,), tuple(cells[s : s + step])))
    return chunks


def _progress(done: int, total: int, started: float, stream: Any = sys.stderr) -> None:
    if not hasattr(stream, "write"):
        return
    frac = done / total if total else 1.0
    elapsed = time.perf_counter() - started
    eta = elapsed / frac - elapsed if frac > 0 else 0.0
    bar = "#" * int(30 * frac)
    line = (
        f"\r  [{bar:<30}] {100 * frac:5.1f}%  {done}/{total} chunks  "
        f"{elapsed:5.1f}s  eta {eta:4.0f}s"
    )
    stream.write(line)
    if done == total:
        stream.write("\n")
    stream.flush()


def run(
    spec: RunSpec,
    workers: int | None = None,
    progress: bool | None = None,
) -> RunOutput:
    """Run a comparison; ``workers`` processes (default: the machine's cores)."""
    for s in spec.solvers:
        get_solver(s)
    started = time.perf_counter()
    model = spec.chain.build()
    targets = make_targets(
        spec.chain, model, spec.n_legal, spec.n_disc, spec.grid, spec.pose, spec.seed
    )
    basins = basin_targets(spec, targets, model) if spec.basin_grid else []
    chunks = make_chunks(spec, targets, basins)
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    show = sys.stderr.isatty() if progress is None else progress
    results: dict[int, tuple[list[Row], list[float], list[Row], list[Row]]] = {}
    if n_workers <= 1 or len(chunks) <= 1:
        for i, chunk in enumerate(chunks):
            results[chunk.index] = run_chunk(spec, chunk)
            if show:
                _progress(i + 1, len(chunks), started)
    else:
        ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
            for i, (index, out) in enumerate(pool.map(_worker, ((spec, c) for c in chunks))):
                results[index] = out
                if show:
                    _progress(i + 1, len(chunks), started)
    output = RunOutput([], [], [], [], [], [], [], targets)
    for index in sorted(results):
        rows, times, brows, ivs = results[index]
        if chunks[index].basin:
            output.basins.extend(rows)
        else:
            output.rows.extend(rows)
            output.timings.extend(times)
        output.branches.extend(brows)
        output.intervals.extend(ivs)
    output.traces = example_traces(spec, targets, model)
    output.family = family_samples(spec, targets, model)
    output.wall_s = time.perf_counter() - started
    return output


def example_targets(targets: Sequence[Target], k: int = 3) -> list[Target]:
    """The first ``k`` targets reachable within limits (examples for plots)."""
    return [t for t in targets if t.set == "legal"][:k]


def example_traces(spec: RunSpec, targets: Sequence[Target], model: ChainModel) -> list[Row]:
    """Convergence traces of every solver on the example targets, from the fixed guess."""
    rows: list[Row] = []
    opt = spec.options.with_(trace=True)
    ctx = OsqpContext()
    for t in example_targets(targets):
        br = closed_form.solve(spec.chain, t.values, model=model)
        q0 = initial_guesses(spec.chain, br, 0, _target_rng(spec.seed, t.id))[0][1]
        for solver in spec.solvers:
            res = run_solver(solver, model, t.values, q0, opt, context=ctx)
            for k, err in enumerate(res.trace or []):
                rows.append({"target_id": t.id, "solver": solver, "step": k, "error": err})
    return rows


def family_samples(
    spec: RunSpec, targets: Sequence[Target], model: ChainModel, n: int = 721
) -> list[Row]:
    """For RRR position targets: q(φ) of both elbows on the example targets, sampled."""
    if spec.chain.topology != "RRR" or spec.pose:
        return []
    from ikcompare.solvers.rrr_family import ELBOWS, _FamilyEval

    rows: list[Row] = []
    for t in example_targets(targets, 2):
        phis = np.linspace(-math.pi, math.pi, n)
        for elbow in ELBOWS:
            ev = _FamilyEval(spec.chain, t.values[0], t.values[1], elbow)
            qs = ev.q(phis)
            margin = ev.margin(phis)
            for phi, q, m in zip(phis, qs, margin, strict=True):
                if np.isnan(q).any():
                    continue
                rows.append(
                    {
                        "target_id": t.id,
                        "elbow": elbow,
                        "phi": float(phi),
                        "q_1": float(q[0]),
                        "q_2": float(q[1]),
                        "q_3": float(q[2]),
                        "legal": bool(m >= 0.0),
                    }
                )
    return rows
