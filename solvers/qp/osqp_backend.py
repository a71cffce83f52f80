r"""OSQP, set up once and updated each iteration (the fast path).

An ``osqp.OSQP`` object per problem size is set up with the full upper-triangular
pattern of :math:`P` and :math:`A = I`; each iteration only updates
:math:`P_x, q, l, u` and solves, warm started from the previous solution. This
skips qpsolvers' per-call rebuild of the sparse matrices (≈ 27 µs against
≈ 500 µs here). The QP is scaled so that :math:`\|c\| = 1`: OSQP's absolute
tolerance then bounds the step's *relative* error. The C solver object is
called directly when the wrapper exposes it (same calls, less bookkeeping).

Determinism: OSQP keeps state between solves (warm start, factorisation), so
results depend on the order of solves at the 1e-15 level; a backend belongs to
one solver, and a comparison chunk owns its solvers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

from ikcompare.solvers.qp.backend import BackendEntry, QPBackend
from ikcompare.solvers.qp.problem import QPStep

#: Warm-started, so a tight absolute tolerance converges in a few ADMM
#: iterations (eps_rel = 0, eps_abs <= 1e-5 matched an exact QP solver); no
#: polishing: OSQP 1.x prints "Polishing not needed" to stdout from C.
SETTINGS: dict[str, object] = {
    "eps_abs": 1e-9,
    "eps_rel": 0.0,
    "max_iter": 20000,
    "polishing": False,
    "verbose": False,
    "warm_starting": True,
}
_OK = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
_INFTY = 1e30  # OSQP_INFTY: bounds beyond it are infinite
#: One buffer and its views c, l, u and P's upper triangle.
_Views = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class OsqpBackend(QPBackend):
    """OSQP problems kept set up, one per problem size, warm started."""

    name = "osqp (direct, warm)"

    def __init__(self) -> None:
        """No problem is set up until the first solve."""
        self._solvers: dict[int, osqp.OSQP] = {}
        self._exts: dict[int, Any] = {}
        self._buffers: dict[int, _Views] = {}

    def _solver(self, n: int) -> osqp.OSQP:
        if n not in self._solvers:
            rows, cols = np.triu_indices(n)
            pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
            solver = osqp.OSQP()
            solver.setup(
                P=pattern,
                q=np.zeros(n),
                A=sp.csc_matrix(np.eye(n)),
                l=-np.ones(n),
                u=np.ones(n),
                **SETTINGS,
            )
            self._solvers[n] = solver
        return self._solvers[n]

    def _ext(self, n: int) -> Any:
        """The C solver object behind :meth:`_solver` (None if this OSQP hides it), kept."""
        if n not in self._exts:
            ext = getattr(self._solver(n), "_solver", None)
            needed = ("update_data_vec", "update_data_mat", "solve", "info", "solution")
            ok = ext is not None and all(hasattr(ext, a) for a in needed)
            self._exts[n] = ext if ok else None
        return self._exts[n]

    def _buffer(self, n: int) -> _Views:
        """One array for c, l, u and P's upper triangle, and its four views (kept per size).

        OSQP copies what an update hands it, so the array is refilled for every solve.
        """
        if n not in self._buffers:
            buf = np.empty(3 * n + n * (n + 1) // 2)
            self._buffers[n] = (buf, buf[:n], buf[n : 2 * n], buf[2 * n : 3 * n], buf[3 * n :])
        return self._buffers[n]

    def solve(self, qp: QPStep) -> list[float] | None:
        r"""Solve the scaled QP; None unless OSQP reports it solved.

        The vectors are scaled by :math:`1/\|c\|` in floats (the bits of numpy's
        elementwise product) and the bounds cut at ±1e30 as ``np.maximum`` and
        ``np.minimum`` would (a NaN stays NaN); one array holds them and P's triangle.
        Two and three variables (the planar RR and RRR arms' QPs) are written out.
        """
        c, n = qp.c, len(qp.c)
        ss = 0.0  # sum(v * v for v in c), in order
        for v in c:
            ss += v * v
        s = math.sqrt(ss)
        if s == 0.0:
            return [0.0] * n
        if not math.isfinite(s):  # overflow: the loop ends the start as non-finite
            return [math.nan] * n
        inv = 1.0 / s
        buf, cvec, lvec, uvec, px = self._buffers[n] if n in self._buffers else self._buffer(n)
        buf[:] = _VALUES.get(n, _values)(qp, inv)
        ext = self._exts[n] if n in self._exts else self._ext(n)
        if ext is not None:
            ext.update_data_vec(cvec, lvec, uvec)
            ext.update_data_mat(px, None, None, None)
            ext.solve()
            status = ext.info.status_val
            x = ext.solution.x
        else:  # pragma: no cover - an OSQP build without the C object
            solver = self._solver(n)
            solver.update(Px=px, q=cvec, l=lvec, u=uvec)
            res = solver.solve(raise_error=False)
            status, x = res.info.status_val, res.x
        if status not in _OK or x is None:
            return None
        xs = x.tolist()
        if n == 2:  # written out: the same test and product
            x0, x1 = xs
            if not math.isfinite(x0 + x1) and not (math.isfinite(x0) and math.isfinite(x1)):
                return None
            return [x0 * s, x1 * s]
        if not math.isfinite(sum(xs)) and not all(math.isfinite(v) for v in xs):
            return None  # (a finite sum has finite terms; else term by term)
        return [v * s for v in xs]


def _values(qp: QPStep, inv: float) -> list[float]:
    """The buffer's values: c, lb and ub scaled by ``inv`` (bounds cut at ±1e30), P's triangle.

    P's upper triangle column by column (OSQP's CSC order).
    """
    P, n = qp.P, len(qp.c)
    return (
        [v * inv for v in qp.c]
        + [-_INFTY if w < -_INFTY else w for w in [v * inv for v in qp.lb]]
        + [_INFTY if w > _INFTY else w for w in [v * inv for v in qp.ub]]
        + [P[r][k] for k in range(n) for r in range(k + 1)]
    )


def _values2(qp: QPStep, inv: float) -> tuple[float, ...]:
    """:func:`_values` of two variables, written out (the same bits)."""
    (c0, c1), (l0, l1), (u0, u1), ((p00, p01), (_, p11)) = qp.c, qp.lb, qp.ub, qp.P
    l0, l1, u0, u1 = l0 * inv, l1 * inv, u0 * inv, u1 * inv
    return (
        c0 * inv,
        c1 * inv,
        -_INFTY if l0 < -_INFTY else l0,
        -_INFTY if l1 < -_INFTY else l1,
        _INFTY if u0 > _INFTY else u0,
        _INFTY if u1 > _INFTY else u1,
        p00,
        p01,
        p11,
    )


def _values3(qp: QPStep, inv: float) -> tuple[float, ...]:
    """:func:`_values` of three variables, written out (the same bits)."""
    (c0, c1, c2), (l0, l1, l2), (u0, u1, u2) = qp.c, qp.lb, qp.ub
    (p00, p01, p02), (_, p11, p12), (_, _, p22) = qp.P
    l0, l1, l2, u0, u1, u2 = l0 * inv, l1 * inv, l2 * inv, u0 * inv, u1 * inv, u2 * inv
    return (
        c0 * inv,
        c1 * inv,
        c2 * inv,
        -_INFTY if l0 < -_INFTY else l0,
        -_INFTY if l1 < -_INFTY else l1,
        -_INFTY if l2 < -_INFTY else l2,
        _INFTY if u0 > _INFTY else u0,
        _INFTY if u1 > _INFTY else u1,
        _INFTY if u2 > _INFTY else u2,
        p00,
        p01,
        p11,
        p02,
        p12,
        p22,
    )


#: The written-out :func:`_values`, by number of variables.
_VALUES: dict[int, Callable[[QPStep, float], Sequence[float]]] = {2: _values2, 3: _values3}


#: This backend's registry entry (gathered by :mod:`~ikcompare.solvers.qp.registry`).
BACKEND = BackendEntry(
    "osqp", OsqpBackend, "OSQP set up once, warm started, eps_abs 1e-9, eps_rel 0"
)
