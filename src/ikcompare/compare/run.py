"""A whole comparison run: plan, run the chunks (serially or in processes), gather.

Wall times are measured but kept apart from the rows (they never repeat); the
rows of a run are byte-identical for a seed, whatever the number of workers.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ikcompare.compare.latency import latency_sample, sample_chunks
from ikcompare.compare.maps import MapPlan, MapSolve, assemble, map_blocks, merge
from ikcompare.compare.plan import ExactSolutions, RunSpec, basin_targets, make_chunks
from ikcompare.compare.targets import Target, initial_guesses, make_targets
from ikcompare.compare.verify import SINGULAR_FRACTION, default_q0, sigma_min, zero_q0
from ikcompare.compare.worker import Task, Work, target_rng, work
from ikcompare.interrupt import checkpoint
from ikcompare.memory import release_freed_memory
from ikcompare.models import Chain, ChainModel
from ikcompare.pool import pool
from ikcompare.results.map_data import MapData
from ikcompare.results.rows import BranchRow, FamilyRow, IntervalRow, ResultRow, TraceRow
from ikcompare.results.table import Table
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import FloatArray, Solutions
from ikcompare.solvers.core.option_fields import to_json_value


@dataclass
class RunOutput:
    """Everything a run produced, in a fixed order."""

    rows: Table[ResultRow]
    timings: FloatArray
    branches: list[BranchRow]
    intervals: list[IntervalRow]
    family: list[FamilyRow]
    traces: list[TraceRow]
    maps: list[MapData]
    targets: list[Target]
    solvers: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0
    #: The latency sample: ``results.csv.gz`` rows and their latency [µs] (:mod:`latency`).
    latency: tuple[np.ndarray, FloatArray] = field(
        default_factory=lambda: (np.empty(0, dtype=np.int64), np.empty(0))
    )


def _progress(done: int, total: int, started: float, stream: Any = sys.stderr) -> None:
    frac = done / total if total else 1.0
    elapsed = time.perf_counter() - started
    eta = elapsed / frac - elapsed if frac > 0 else 0.0
    bar = "#" * int(30 * frac)
    stream.write(
        f"\r  [{bar:<30}] {100 * frac:5.1f}%  {done}/{total} chunks  "
        f"{elapsed:5.1f}s  eta {eta:4.0f}s"
    )
    if done == total:
        stream.write("\n")
    stream.flush()


def run(spec: RunSpec, workers: int | None = None, progress: bool | None = None) -> RunOutput:
    """Run a comparison; ``workers`` processes (default: the machine's cores)."""
    configs = spec.configs  # every spec resolved before any work (once per spec)
    started = time.perf_counter()
    model = spec.chain.build()
    targets = make_targets(spec.chain, model, spec.n_legal, spec.n_disc, 0, spec.pose, spec.seed)
    exact = ExactSolutions(model, targets)  # the few the plan needs; chunks solve their own
    plans = map_plans(spec, targets, exact)
    chunks = make_chunks(spec, targets)
    # the long map tasks first, so that workers finish together
    blocks = {
        (i, s): map_blocks(spec, plan, s) for i, plan in enumerate(plans) for s in spec.solvers
    }
    tasks: list[Task] = [("map", i, s, b) for (i, s), nb in blocks.items() for b in range(nb)]
    if spec.sampled and chunks:
        tasks.append(("sample", 0, "", 0))  # slow solvers: before the short chunks
    tasks += [("chunk", c.index, "", 0) for c in chunks]
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    n_workers = max(1, min(n_workers, len(tasks)))
    show = sys.stderr.isatty() if progress is None else progress
    results: dict[Task, Any] = {}
    args: list[Work] = [(spec, t, plans[t[1]] if t[0] == "map" else chunks[t[1]]) for t in tasks]
    if n_workers <= 1:
        for i, a in enumerate(args):
            checkpoint()  # a Ctrl-C that something swallowed ends the run here
            key, out = work(a)
            results[key] = out
            if show:
                _progress(i + 1, len(tasks), started)
    else:
        with pool(n_workers) as executor:
            for i, (key, out) in enumerate(executor.map(work, args)):
                checkpoint()
                results[key] = out
                if show:
                    _progress(i + 1, len(tasks), started)
    n = spec.chain.n
    outs = [results.pop(("chunk", c.index, "", 0)) for c in chunks]
    n_main = sum(len(o[0]) for o in outs)
    if ("sample", 0, "", 0) in results:
        outs.append(results.pop(("sample", 0, "", 0)))  # the sample solvers' rows follow
    output = RunOutput(
        Table.drain(ResultRow, [o[0] for o in outs], n, release_freed_memory),
        np.concatenate([o[1] for o in outs]) if outs else np.empty(0),
        [b for o in outs for b in o[2]],
        [i for o in outs for i in o[3]],
        [],
        [],
        [],
        targets,
    )
    del outs  # the chunks' tables, now gathered
    release_freed_memory()
    for i, plan in enumerate(plans):
        solves: list[MapSolve] = [
            merge([results[("map", i, s, b)] for b in range(blocks[(i, s)])]) for s in spec.solvers
        ]
        output.maps.append(assemble(spec, model, plan, solves))
    output.traces = example_traces(spec, targets, model, exact)
    sampled = sample_chunks(chunks, exact)  # solved here already where the plan looked
    output.latency = latency_sample(spec, sampled, n_main)  # alone, after every other task
    output.family = family_samples(spec, targets, model)
    modes = {s: "scalar" if spec.scalar or c.batch_reason else "batch" for s, c in configs.items()}
    sample = min(spec.sample_targets, len(chunks[0].targets)) if chunks else 0
    output.solvers = [
        {
            "solver": s,
            "summary": c.summary,
            "mode": modes[s],
            "baseline": c.baseline or None,
            "sample_targets": sample if s in spec.sampled else None,
            "config": c.to_dict(),
        }
        for s, c in configs.items()
    ]
    output.wall_s = time.perf_counter() - started
    return output


def map_plans(
    spec: RunSpec, targets: Sequence[Target], exact: Mapping[int, Solutions]
) -> list[MapPlan]:
    """The run's dense maps: the success map (``grid`` side), then the basin maps."""
    plans = [MapPlan("success", spec.grid)] if spec.grid else []
    if spec.basin_grid:
        for t in basin_targets(spec, targets, exact):
            plans.append(MapPlan("basin", spec.basin_grid, t.id, t.values, (), (exact[t.id],)))
    side = min(spec.prob_grid, spec.grid)  # never finer than the success map's grid
    if side and spec.prob_starts:
        plans.append(MapPlan("probability", side, starts=spec.prob_starts))
    if spec.starts and spec.start_targets:
        legal = [t for t in targets if t.set == "legal"][: spec.start_targets]
        if legal:
            plans.append(
                MapPlan(
                    "starts",
                    spec.starts,
                    targets=tuple((t.id, t.values) for t in legal),
                    solutions=tuple(exact[t.id] for t in legal),
                )
            )
    return plans


def example_targets(targets: Sequence[Target], k: int = 3) -> list[Target]:
    """The first ``k`` targets reachable within limits (examples for plots)."""
    return [t for t in targets if t.set == "legal"][:k]


def example_traces(
    spec: RunSpec, targets: Sequence[Target], model: ChainModel, exact: Mapping[int, Solutions]
) -> list[TraceRow]:
    """Convergence traces of every solver on the example targets, from the fixed guess."""
    rows: list[TraceRow] = []
    solvers = [spec.solver(model, s, trace=True) for s in spec.solvers]
    for t in example_targets(targets):
        sol = exact[t.id]
        q0 = initial_guesses(spec.chain, sol, 0, target_rng(spec.seed, t.id))[0][1]
        for solver in solvers:
            res = solver.solve(t.values, q0)
            for k, err in enumerate(res.trace or []):
                rows.append(TraceRow(t.id, solver.spec, k, err))
    return rows


def family_samples(
    spec: RunSpec, targets: Sequence[Target], model: ChainModel, n: int = 721
) -> list[FamilyRow]:
    """For family targets (RRR, position): q(φ) of both elbows on example targets, sampled."""
    if closed_form.CLOSED_FORMS[spec.chain.topology].position is not None or spec.pose:
        return []
    from ikcompare.solvers.closed_form.family import ELBOWS, FamilyEval

    rows: list[FamilyRow] = []
    for t in example_targets(targets, 2):
        phis = np.linspace(-math.pi, math.pi, n)
        for elbow in ELBOWS:
            ev = FamilyEval(spec.chain, t.values[0], t.values[1], elbow)
            qs = ev.q(phis)
            margin = ev.margin(phis)
            for phi, q, m in zip(phis, qs, margin, strict=True):
                if np.isnan(q).any():
                    continue
                rows.append(
                    FamilyRow(t.id, elbow, float(phi), tuple(float(v) for v in q), bool(m >= 0.0))
                )
    return rows


def map_file(data: MapData) -> str:
    """The file name of a map."""
    if data.kind == "success":
        return "success_map.csv.gz"
    if data.kind == "starts":
        return "random_starts.csv.gz"
    if data.kind == "probability":
        return "success_probability.csv.gz"
    assert data.target is not None
    return f"basin_{data.target[0]}.csv.gz"


def map_entry(data: MapData) -> dict[str, Any]:
    """The ``maps`` entry of ``run.json`` for one map."""
    side = int(data.ix.max()) + 1 if data.ix.size else 0
    entry: dict[str, Any] = {"file": map_file(data), "kind": data.kind, "side": side}
    if data.kind in ("starts", "probability"):
        entry["targets"] = int(data.iy.max()) + 1 if data.iy.size else 0
    if data.kind == "probability":
        entry["side"] = math.isqrt(entry["targets"])
        entry["starts"] = int(data.ix.max()) + 1 if data.ix.size else 0
    if data.target is not None:
        entry["target_id"] = data.target[0]
        entry["target"] = list(data.target[1])
        entry["legal_branches"] = data.legal
    entry["cells_per_solver"] = {s: sum(1 for o in v if o) for s, v in data.outcomes.items()}
    return entry


def singular(chain: Chain, q: FloatArray) -> bool:
    """Whether the position Jacobian at ``q`` is singular (σ_min below 5 % of the reach)."""
    return sigma_min(chain.build(), q) < SINGULAR_FRACTION * chain.reach


def run_identity(spec: RunSpec) -> dict[str, Any]:
    """What a run does, as ``run.json`` states it (not when, where or how fast).

    Two runs with the same identity write the same ``results.csv.gz``; a report that
    replaces an earlier one of another identity says so (:func:`~ikcompare.publish.replaced_run`).
    """
    return {
        "chain": spec.chain.to_dict(),
        "pose_targets": spec.pose,
        "common_options": {k: to_json_value(v) for k, v in sorted(spec.common.items())},
        "tolerances": spec.tolerances.to_dict(),
        "seed": spec.seed,
        "scalar": spec.scalar,
    }


def run_description(spec: RunSpec, output: RunOutput) -> dict[str, Any]:
    """The ``run.json`` document, but for provenance (added by the writer)."""
    chain = spec.chain
    examples = example_targets(output.targets, 1)
    who = run_identity(spec)
    return {
        "name": spec.name,
        "title": spec.title or f"{chain.name}: closed form vs numerical IK",
        "chain": who["chain"],
        "plane": {
            "signs": list(chain.plane.signs),
            "offsets": list(chain.plane.offsets),
            "description": chain.plane.description,
        },
        "chain_notes": list(chain.notes),
        "reach": chain.reach,
        "pose_targets": who["pose_targets"],
        "solvers": output.solvers,
        "common_options": who["common_options"],
        "tolerances": who["tolerances"],
        "targets": {
            "legal": spec.n_legal,
            "disc": spec.n_disc,
            "grid": spec.grid**2,
            "random_guesses": spec.n_random,
            "basin_grid": spec.basin_grid,
            "fixed_guess": default_q0(chain).tolist(),
            "fixed_guess_singular": singular(chain, default_q0(chain)),
            "zero_guess": zero_q0(chain).tolist() if spec.zero_start else None,
            "zero_guess_singular": singular(chain, zero_q0(chain)) if spec.zero_start else None,
        },
        "maps": [map_entry(m) for m in output.maps],
        "scalar": who["scalar"],
        "seed": who["seed"],
        "example_target": examples[0].id if examples else None,
        "wall_s": round(output.wall_s, 2),
    }
