"""QP agreement: does each other QP IK reach what the exact box QP (``qp``) reaches?

Every QP IK solver of a run (method ``qp``: OSQP on the fast path, qpsolvers with a
backend, ...) solves the same per-iteration problem as ``qp``, which solves it exactly
(the faces of the box). So on the runs both made (the same target and initial guess,
matched by target, guess kind and q0), they should agree. Per compared solver:

* ``runs``: the runs both made (a sample solver's are the sample's);
* ``success_both``, ``success_reference_only``, ``success_other_only``: how the verdicts
  split;
* ``same_branch``: among runs both solved, the share that reached the same branch
  (the elbow, on a self-motion family);
* ``max_dq``: among runs both solved, the largest joint difference
  ``max_j |q_j − q_ref,j|`` [rad or m], revolute joints compared modulo 2π. On a
  self-motion family two successes may lie at different φ, so it can be large there
  without either being wrong.

A baseline (``run.json`` ``solvers[].baseline``) is not compared.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ikcompare.results.rows import ResultRow
from ikcompare.results.table import Table

#: The solver the other QP IK solvers are compared with: the exact box QP.
REFERENCE = "qp"


def _keys(rows: Table[ResultRow], at: np.ndarray) -> list[tuple[Any, ...]]:
    """One key per row: (target id, guess kind, q0): the run's item."""
    cols = [rows["target_id"][at].tolist(), rows["guess"][at].tolist(), *rows["q0"][at].T.tolist()]
    return list(zip(*cols, strict=True))


def _same_items(rows: Table[ResultRow], a: np.ndarray, b: np.ndarray) -> bool:
    """Whether rows ``a`` and ``b`` are the same items in the same order (their keys)."""
    if a.size != b.size:
        return False
    return bool(
        np.array_equal(rows["target_id"][a], rows["target_id"][b])
        and np.array_equal(rows["guess"][a], rows["guess"][b])
        and np.array_equal(rows["q0"][a], rows["q0"][b])
    )


def qp_agreement(rows: Table[ResultRow], run: dict[str, Any]) -> dict[str, Any]:
    """Per QP IK solver other than :data:`REFERENCE`, its agreement with it (see the module)."""
    entries = {e["solver"]: e for e in run["solvers"]}
    if REFERENCE not in entries:
        return {}
    others = [
        s
        for s, e in entries.items()
        if s != REFERENCE and e["config"].get("method") == "qp" and not e.get("baseline")
    ]
    revolute = np.array([j["type"] == "revolute" for j in run["chain"]["joints"]])
    ref_at = np.flatnonzero(rows["solver"] == REFERENCE)
    ref: dict[tuple[Any, ...], int] | None = None
    out: dict[str, Any] = {}
    for s in others:
        at = np.flatnonzero(rows["solver"] == s)
        if _same_items(rows, ref_at, at):  # a run's solvers go through its items in turn
            a, b = ref_at, at
        else:  # a sample solver's rows, say: matched by their keys
            if ref is None:
                ref = dict(zip(_keys(rows, ref_at), ref_at.tolist(), strict=True))
            keys = zip(_keys(rows, at), at.tolist(), strict=True)
            pairs = [(ref[k], i) for k, i in keys if k in ref]
            a = np.array([p[0] for p in pairs], dtype=np.int64)
            b = np.array([p[1] for p in pairs], dtype=np.int64)
        if not a.size:
            continue
        ok_a, ok_b = rows["success"][a], rows["success"][b]
        both = ok_a & ok_b
        dq = rows["q"][b[both]] - rows["q"][a[both]]
        dq[:, revolute] = (dq[:, revolute] + math.pi) % (2 * math.pi) - math.pi
        same = rows["branch"][a[both]] == rows["branch"][b[both]]
        out[s] = {
            "runs": int(a.size),
            "success_both": int(both.sum()),
            "success_reference_only": int((ok_a & ~ok_b).sum()),
            "success_other_only": int((ok_b & ~ok_a).sum()),
            "same_branch": float(same.mean()) if same.size else None,
            "max_dq": float(np.abs(dq).max()) if dq.size else None,
        }
    return out
