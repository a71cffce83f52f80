"""The ``results.csv.gz`` rows of one chunk, built as columns.

A chunk's items are its (target, initial guess) pairs; every solver solves every
item. The row of item ``k`` and solver ``s`` is row ``k · S + s`` (S solvers).
What depends on the item alone (the target, its exact solutions, the guess's
nearest branch, whether the guess is across ±π) is computed once per item, not
once per solver; what depends on the result is the verdict of
:func:`ikcompare.compare.verify.verify`, computed on arrays where that gives the
same bits, and with the same scalar arithmetic where it would not (Pinocchio's FK
and the task error are per row: a vectorised dot or ``hypot`` rounds differently).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ikcompare.compare.seam import seam_test
from ikcompare.compare.targets import Target
from ikcompare.compare.verify import Seen, normalise, verdict_columns
from ikcompare.models import Chain, ChainModel
from ikcompare.models.tolerances import Tolerances
from ikcompare.results.rows import ResultRow
from ikcompare.results.table import Table, column_array, fields
from ikcompare.solvers.batch.result import BatchResult
from ikcompare.solvers.closed_form.solutions import FloatArray, Solutions
from ikcompare.solvers.core.task_space import task_space_of

#: One (target, its exact solutions, guess kind, initial guess) of a chunk.
Item = tuple[Target, Solutions, str, FloatArray]


def item_columns(model: ChainModel, items: Sequence[Item]) -> dict[str, np.ndarray]:
    """The columns that depend on the item only (target, classes, guess), one entry per item."""
    chain = model.chain
    values = [t.values for t, _, _, _ in items]
    sols = [s for _, s, _, _ in items]
    return {
        "target_id": column_array("int", [t.id for t, _, _, _ in items]),
        "target_set": column_array("str", [t.set for t, _, _, _ in items]),
        "x": column_array("float", [float(v[0]) for v in values]),
        "y": column_array("float", [float(v[1]) for v in values]),
        "phi_target": column_array("float | None", [task_space_of(v).angle(v) for v in values]),
        "target_class": column_array("str", [s.target_class for s in sols]),
        "boundary": column_array("bool", [bool(s.boundary) for s in sols]),
        "legal_branches": column_array("str", [";".join(s.legal_labels) for s in sols]),
        "n_branches": column_array("int", [s.count for s in sols]),
        "guess": column_array("str", [g for _, _, g, _ in items]),
        "guess_branch": column_array(
            "str", [s.nearest(chain, q0)[0] or "" for _, s, _, q0 in items]
        ),
        "across_seam": _seams(chain, items),
        "q0": np.array([q0 for _, _, _, q0 in items], dtype=np.float64).reshape(
            len(items), chain.n
        ),
    }


def _seams(chain: Chain, items: Sequence[Item]) -> np.ndarray:
    """Per item, whether its guess is across ±π from every legal solution (one test per target)."""
    starts = normalise(chain, np.array([q0 for _, _, _, q0 in items], dtype=np.float64))
    rows: dict[int, list[int]] = {}
    sols: dict[int, Solutions] = {}
    for k, (target, sol, _, _) in enumerate(items):
        rows.setdefault(target.id, []).append(k)
        sols.setdefault(target.id, sol)
    out = np.zeros(len(items), dtype=bool)
    for tid, at in rows.items():
        out[at] = seam_test(chain, sols[tid])(starts[at])
    return out


def interleave(per_solver: Sequence[np.ndarray]) -> np.ndarray:
    """Row ``k · S + s`` = entry ``k`` of solver ``s``'s column (S = ``len(per_solver)``)."""
    stacked = np.stack(per_solver, axis=1)
    return stacked.reshape(-1, *stacked.shape[2:])


def chunk_table(
    model: ChainModel,
    items: Sequence[Item],
    batches: Sequence[BatchResult],
    tolerances: Tolerances,
) -> Table[ResultRow]:
    """The ``results.csv.gz`` rows of a chunk: every item × every solver, item-major."""
    n = model.chain.n
    if not items or not batches:
        return Table.empty(ResultRow, n)
    per_item = item_columns(model, items)
    targets = [t.values for t, _, _, _ in items]
    sols = [s for _, s, _, _ in items]
    seen: Seen = {}  # a configuration two solvers reached for one item is verified once
    per_solver = [verdict_columns(model, targets, sols, b, tolerances, seen) for b in batches]
    cols = {name: np.repeat(col, len(batches), axis=0) for name, col in per_item.items()}
    for name in per_solver[0]:
        cols[name] = interleave([v[name] for v in per_solver])
    return Table(ResultRow, n, {name: cols[name] for name, _ in fields(ResultRow)})
