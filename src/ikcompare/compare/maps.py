r"""Dense maps: success over a grid of targets, and basins of attraction over a grid of starts.

* **Success map**: a :math:`G \times G` grid of targets over :math:`[-R, R]^2`
  (pose targets at φ = 0), each solved from the fixed initial guess. Per cell:
  the target's class and legal branches (closed form), and per solver one of
  ``success``, ``failed (feasible)``, ``outside limits`` or ``infeasible``.
* **Random starts**: for each of the first targets reachable within limits, a
  number of uniform random legal starts (seeded per target): success from a
  random start, target by target. A solver that runs only per target is given
  the first :data:`SCALAR_STARTS` starts of the first :data:`SCALAR_START_TARGETS`
  targets (the same starts).
* **Success probability**: a :math:`G \times G` grid of targets (as the success
  map, coarser), each solved from :math:`K` uniform random legal starts seeded per
  cell: per cell and solver, the fraction of starts that succeed (a solver that runs
  per target, or with restarts, runs on a sub-grid of cells with every start).
* **Basin map**: one target, a :math:`G \times G` grid of initial guesses over
  the ranges of joints 1 and 2 (joint 3 at 0 when legal, else mid-range). Per
  cell and solver: the branch reached on success, else ``outside limits`` or
  ``failed``.

Every result is verified by Pinocchio's FK and the limits, like every other
row (:mod:`verify`). Solvers with a batched step run on every cell; a solver
that runs only per target is mapped on a sub-grid of at most
:data:`SCALAR_CELLS` cells (every k-th row and column), drawn at that
resolution, and its other cells are left empty; so is a solver with random
restarts on the success map (on an infeasible target it runs every restart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ikcompare.compare.plan import RunSpec
from ikcompare.compare.verify import default_q0, verify_many
from ikcompare.models import ChainModel
from ikcompare.results.map_data import MapData
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import FEASIBLE, FloatArray, Solutions
from ikcompare.solvers.config.resolve import SolverConfig
from ikcompare.solvers.peers.config import PeerConfig

#: Largest number of cells a per-target-only solver is mapped on.
SCALAR_CELLS = 121
#: Starts per target of the random-starts study for a per-target-only solver.
SCALAR_STARTS = 4
#: Targets of the random-starts study for a per-target-only solver (the first ones).
SCALAR_START_TARGETS = 50
#: Largest number of solves (cells × starts) of a per-target-only or multi-start solver on
#: the success-probability map (a sub-grid of cells, every start of each).
SCALAR_PROBABILITY_SOLVES = 256
#: Cells per task (tasks of one map run in parallel).
MAP_BLOCK = 10_000


@dataclass(frozen=True)
class MapPlan:
    """One dense map to compute: its kind, side, (basin) target or (starts) targets.

    ``starts``: ``side`` random legal starts for each of ``targets`` (id, values),
    seeded by ``(seed, target id, 1)``; cell ``(ix, iy)`` is start ``ix`` of target ``iy``.
    ``solutions``: the exact solutions of the basin target, or of each of ``targets``
    (solved once per run, by the plan).
    """

    kind: str
    side: int
    target_id: int = -1
    target: tuple[float, ...] = ()
    targets: tuple[tuple[int, tuple[float, ...]], ...] = ()
    solutions: tuple[Solutions, ...] = ()
    starts: int = 0

    def shape(self) -> tuple[int, int]:
        """``(columns, rows)`` of the cell grid (``probability``: starts, target cells)."""
        if self.kind == "probability":
            return (self.starts, self.side * self.side)
        return (self.side, len(self.targets)) if self.kind == "starts" else (self.side, self.side)

    def cells(self, spec: RunSpec) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(targets (N, r), initial guesses (N, n), u (N,), v (N,))`` of the cells."""
        chain, side = spec.chain, self.side
        if self.kind == "starts":
            lo, hi = chain.lower, chain.upper
            hi = np.where(np.array(chain.full_circle), lo + 2 * math.pi, hi)
            tgt = np.repeat(np.array([t for _, t in self.targets]), side, axis=0)
            q0 = np.concatenate(
                [
                    lo
                    + np.random.default_rng([spec.seed, tid, 1]).random((side, chain.n)) * (hi - lo)
                    for tid, _ in self.targets
                ]
            )
            ids = np.repeat(np.array([float(tid) for tid, _ in self.targets]), side)
            return tgt, q0, ids, np.tile(np.arange(side, dtype=float), len(self.targets))
        n = side * side
        ix, iy = np.meshgrid(np.arange(side), np.arange(side), indexing="xy")
        if self.kind == "probability":
            return probability_cells(self, spec)
        if self.kind == "success":
            axis = np.linspace(-chain.reach, chain.reach, side)
            cols = [axis[ix.ravel()], axis[iy.ravel()]] + ([np.zeros(n)] if spec.pose else [])
            targets = np.stack(cols, axis=1)
            q0 = np.tile(default_q0(chain), (n, 1))
            return targets, q0, targets[:, 0], targets[:, 1]
        lo, hi = chain.lower, chain.upper
        hi0 = lo[0] + 2 * math.pi if chain.full_circle[0] else hi[0]
        ax0 = np.linspace(lo[0], hi0, side, endpoint=not chain.full_circle[0])
        ax1 = np.linspace(lo[1], hi[1], side)
        base = 0.5 * (lo + hi)
        q0 = np.tile(base, (n, 1))
        q0[:, 0] = ax0[ix.ravel()]
        q0[:, 1] = ax1[iy.ravel()]
        if chain.n == 3:
            q0[:, 2] = 0.0 if lo[2] <= 0.0 <= hi[2] else base[2]
        targets = np.tile(np.array(self.target), (n, 1))
        return targets, q0, q0[:, 0], q0[:, 1]


@dataclass
class MapSolve:
    """One solver on one map: the cells it ran on, verified."""

    solver: str
    cells: np.ndarray
    converged: np.ndarray
    within: np.ndarray
    labels: np.ndarray


def _grid_targets(spec: RunSpec, side: int) -> FloatArray:
    """The (side², r) targets of a map's target grid over [-R, R]² (φ = 0 for poses)."""
    chain = spec.chain
    n = side * side
    ix, iy = np.meshgrid(np.arange(side), np.arange(side), indexing="xy")
    axis = np.linspace(-chain.reach, chain.reach, side)
    cols = [axis[ix.ravel()], axis[iy.ravel()]] + ([np.zeros(n)] if spec.pose else [])
    return np.stack(cols, axis=1)


def probability_cells(
    plan: MapPlan, spec: RunSpec
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The cells of a success-probability map: every grid target × its ``starts`` starts.

    Row ``cell · K + start``; the starts of a cell are uniform legal (a full-circle
    joint over one turn), seeded by ``(seed, cell, 2)``.
    """
    chain, k = spec.chain, plan.starts
    grid = _grid_targets(spec, plan.side)
    lo, hi = chain.lower, chain.upper
    hi = np.where(np.array(chain.full_circle), lo + 2 * math.pi, hi)
    q0 = np.concatenate(
        [
            lo + np.random.default_rng([spec.seed, c, 2]).random((k, chain.n)) * (hi - lo)
            for c in range(grid.shape[0])
        ]
    ) if grid.shape[0] else np.empty((0, chain.n))  # fmt: skip
    targets = np.repeat(grid, k, axis=0)
    return targets, q0, targets[:, 0], targets[:, 1]


def _stride(cells_side: int) -> int:
    return max(1, math.ceil(cells_side / math.isqrt(SCALAR_CELLS)))


def map_cells(spec: RunSpec, plan: MapPlan, config: SolverConfig | PeerConfig) -> np.ndarray:
    """The cells a solver runs on: all, or a sub-grid if it runs per target only."""
    side = plan.side
    cols, rows = plan.shape()
    # a multi-start solver pays up to restarts + 1 starts on every infeasible success-map cell
    coarse = plan.kind in ("success", "probability") and config.loop.restarts > 0
    if not spec.scalar and not config.batch_reason and not coarse:
        return np.arange(cols * rows)
    if plan.kind == "starts":
        ix = np.tile(np.arange(cols), rows)
        iy = np.repeat(np.arange(rows), cols)
        return np.nonzero((ix < SCALAR_STARTS) & (iy < SCALAR_START_TARGETS))[0]
    if plan.kind == "probability":  # a sub-grid of target cells, every start of each
        per_side = max(2, math.isqrt(max(1, SCALAR_PROBABILITY_SOLVES // max(1, cols))))
        k = max(1, math.ceil(side / per_side))
        keep = [iy * side + ix for iy in range(0, side, k) for ix in range(0, side, k)]
        return np.array([c * cols + j for c in keep for j in range(cols)], dtype=np.int64)
    k = _stride(side)
    return np.array([iy * side + ix for iy in range(0, side, k) for ix in range(0, side, k)])


def map_blocks(spec: RunSpec, plan: MapPlan, solver_spec: str) -> int:
    """Number of blocks of :data:`MAP_BLOCK` cells a solver's map task is cut into."""
    n = map_cells(spec, plan, spec.configs[solver_spec]).size
    return max(1, math.ceil(n / MAP_BLOCK))


def solve_map(
    spec: RunSpec, plan: MapPlan, solver_spec: str, model: ChainModel, block: int = 0
) -> MapSolve:
    """Run one solver on block ``block`` of its cells of ``plan`` (see :func:`map_cells`)."""
    targets, q0, _, _ = plan.cells(spec)
    solver = spec.solver(model, solver_spec)
    idx = map_cells(spec, plan, spec.configs[solver_spec])[
        block * MAP_BLOCK : (block + 1) * MAP_BLOCK
    ]
    mode = "scalar" if spec.scalar or solver.batch_reason else "batch"
    res = solver.solve_batch(targets[idx], q0[idx], mode=mode)
    conv, within = verify_many(model, res.q, targets[idx], spec.tolerances)
    labels = np.full(idx.size, "", dtype=object)
    if plan.kind == "basin":
        labels = plan.solutions[0].nearest_labels(spec.chain, res.q)
    if plan.kind == "starts":
        for k, sol in enumerate(plan.solutions):
            mine = (idx // plan.side) == k
            if mine.any():
                labels[mine] = sol.nearest_labels(spec.chain, res.q[mine])
    return MapSolve(solver_spec, idx, conv, within, labels)


def merge(parts: list[MapSolve]) -> MapSolve:
    """One solver's blocks of one map, as one."""
    return MapSolve(
        parts[0].solver,
        np.concatenate([p.cells for p in parts]),
        np.concatenate([p.converged for p in parts]),
        np.concatenate([p.within for p in parts]),
        np.concatenate([p.labels for p in parts]),
    )


def assemble(spec: RunSpec, model: ChainModel, plan: MapPlan, solves: list[MapSolve]) -> MapData:
    """The map's data from its solvers' runs (and the closed form of its cells)."""
    targets, _, u, v = plan.cells(spec)
    n = targets.shape[0]
    cols, rows = plan.shape()
    ix = np.tile(np.arange(cols), rows)
    iy = np.repeat(np.arange(rows), cols)
    outcomes: dict[str, list[str]] = {}
    if plan.kind in ("success", "probability"):
        classes, legal = closed_form.classify(model, targets)
        feasible = [c == FEASIBLE for c in classes]
        for ms in solves:
            out = [""] * n
            for cell, conv, within in zip(
                ms.cells.tolist(), ms.converged.tolist(), ms.within.tolist(), strict=True
            ):
                if not feasible[cell]:
                    out[cell] = "infeasible" if within else "outside limits"
                elif conv and within:
                    out[cell] = "success"
                else:
                    out[cell] = "failed (feasible)" if within else "outside limits"
            outcomes[ms.solver] = out
        if plan.kind == "probability":
            return MapData("probability", ix, iy, u, v, {"target_class": classes}, outcomes)
        fixed = {"target_class": classes, "legal_branches": legal}
        return MapData("success", ix, iy, u, v, fixed, outcomes)
    legal_text = ""
    if plan.kind == "basin":
        legal_text = ";".join(plan.solutions[0].legal_labels)
    for ms in solves:
        out = [""] * n
        for cell, conv, within, label in zip(
            ms.cells.tolist(),
            ms.converged.tolist(),
            ms.within.tolist(),
            ms.labels.tolist(),
            strict=True,
        ):
            if conv and within:
                out[cell] = str(label)
            else:
                out[cell] = "outside limits" if conv else "failed"
        outcomes[ms.solver] = out
    if plan.kind == "starts":
        return MapData("starts", ix, iy, u, v, {}, outcomes)
    return MapData("basin", ix, iy, u, v, {}, outcomes, (plan.target_id, plan.target), legal_text)
