"""The ``results.csv`` rows of one chunk, built as columns.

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

from collections.abc import Callable, Sequence

import numpy as np

from ikcompare.compare.seam import seam_test
from ikcompare.compare.targets import Target
from ikcompare.compare.verify import normalise
from ikcompare.models import Chain, ChainModel
from ikcompare.models.tolerances import FAMILY_TOL, Tolerances
from ikcompare.results.rows import ResultRow
from ikcompare.results.table import Table, column_array
from ikcompare.solvers.batch.result import BatchResult, limit_violations
from ikcompare.solvers.closed_form.solutions import Family, FloatArray, Solutions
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
        "across_seam": column_array("bool", _seams(chain, items)),
        "q0": np.array([q0 for _, _, _, q0 in items], dtype=np.float64).reshape(
            len(items), chain.n
        ),
    }


def _seams(chain: Chain, items: Sequence[Item]) -> list[bool]:
    """Per item, whether its guess is across ±π from every legal solution (one test per target)."""
    tests: dict[int, Callable[[FloatArray], bool]] = {}
    out = []
    for target, sol, _, q0 in items:
        test = tests.get(target.id)
        if test is None:
            test = tests[target.id] = seam_test(chain, sol)
        out.append(test(q0))
    return out


def verdict_columns(
    model: ChainModel, items: Sequence[Item], batch: BatchResult, tolerances: Tolerances
) -> dict[str, np.ndarray]:
    """The verdict columns of one solver's results on the items (see :func:`verify`)."""
    chain = model.chain
    q = normalise(chain, np.asarray(batch.q, dtype=np.float64))
    errors, phis = [], []
    for (target, _, _, _), qi in zip(items, q, strict=True):
        tip = model.fk(qi)  # as fk_error and verify: the same scalar arithmetic
        errors.append(task_space_of(target.values).error(target.values, tip))
        phis.append(tip[2])
    error = np.array(errors, dtype=np.float64)
    viol = limit_violations(q, chain.lower, chain.upper)
    converged = error <= tolerances.success
    within = viol <= tolerances.limit
    success = converged & within
    claimed = np.asarray(batch.claimed_success, dtype=bool)
    labels: list[str | None] = [None] * len(items)
    legal: list[bool | None] = [None] * len(items)
    for k in np.flatnonzero(converged).tolist():
        labels[k] = items[k][1].nearest(chain, q[k])[0]
    for k, (_, sol, _, _) in enumerate(items):
        if isinstance(sol, Family):
            legal[k] = bool(converged[k]) and sol.lands_legally(labels[k], phis[k], FAMILY_TOL)
    return {
        "solver": column_array("str", [batch.solver] * len(items)),
        "status": column_array("str", batch.status.tolist()),
        "claimed_success": claimed,
        "converged": converged,
        "within_limits": within,
        "success": success,
        "false_success": claimed & ~success,
        "error": error,
        "max_limit_violation": viol,
        "iterations": np.asarray(batch.iterations, dtype=np.int64),
        "restarts": np.asarray(batch.restarts, dtype=np.int64),
        "branch": column_array("str | None", labels),
        "phi": np.array(phis, dtype=np.float64),
        "on_legal_family": column_array("bool | None", legal),
        "q": q,
    }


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
    """The ``results.csv`` rows of a chunk: every item × every solver, item-major."""
    n = model.chain.n
    if not items or not batches:
        return Table.empty(ResultRow, n)
    per_item = item_columns(model, items)
    per_solver = [verdict_columns(model, items, b, tolerances) for b in batches]
    cols = {name: np.repeat(col, len(batches), axis=0) for name, col in per_item.items()}
    for name in per_solver[0]:
        cols[name] = interleave([v[name] for v in per_solver])
    order = [name for name in ResultRow.__dataclass_fields__]
    return Table(ResultRow, n, {name: cols[name] for name in order})
