r"""QP IK on one OSQP problem kept set up and updated each iteration (the fast path).

The QP is the same as :mod:`qp` (see :mod:`qp_problem`), solved by an
``osqp.OSQP`` object set up once per :class:`OsqpContext` with the full
upper-triangular pattern of :math:`P` and :math:`A = I`; each iteration only
calls ``update(Px=, q=, l=, u=)`` and ``solve(raise_error=False)``, warm
started from the previous iteration. This skips qpsolvers' per-call rebuild of
the sparse matrices. The QP is scaled so that :math:`\|c\| = 1` (OSQP's
absolute tolerance then bounds the step's *relative* error).

With ``qp_shortcut`` (default) the unconstrained minimiser is tried first: if
it satisfies every bound it is the QP's exact solution and OSQP is not
called; otherwise OSQP solves the QP. ``qp_osqp`` turns the shortcut off so
that every iteration goes through OSQP.

Determinism: OSQP keeps state between solves (warm start, factorisation), so
results depend on the order of solves at the 1e-15 level. A context is
therefore owned by one sequence of solves (one chunk of a report), never
shared across processes; the same chunk gives the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import osqp
import scipy.sparse as sp

from ikcompare.solvers.dls import dls_step
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.ik_problem import IKProblem, StepFn, run
from ikcompare.solvers.ik_result import FloatArray, IKResult

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

#: OSQP settings of the fast path: warm-started, so a tight absolute tolerance
#: converges in a few ADMM iterations (FACTS.md: eps_rel = 0, eps_abs <= 1e-5
#: matched an exact QP solver); no polishing (it prints to stdout from C).
FAST_SETTINGS: dict[str, object] = {
    "eps_abs": 1e-9,
    "eps_rel": 0.0,
    "max_iter": 20000,
    "polishing": False,
    "verbose": False,
    "warm_starting": True,
}
_OK = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
_INFTY = 1e30  # OSQP_INFTY: bounds beyond it are infinite


class OsqpContext:
    """OSQP problems kept set up, one per problem size."""

    def __init__(self) -> None:
        """An empty context."""
        self._solvers: dict[int, osqp.OSQP] = {}

    def solver(self, n: int) -> osqp.OSQP:
        """The OSQP object of size ``n``, set up on the pattern of triu(P) and A = I."""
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
                **FAST_SETTINGS,
            )
            self._solvers[n] = solver
        return self._solvers[n]

    def ext(self, n: int) -> Any:
        """The C solver object behind :meth:`solver` (None if this OSQP hides it)."""
        solver = self.solver(n)
        ext = getattr(solver, "_solver", None)
        needed = ("update_data_vec", "update_data_mat", "solve", "info", "solution")
        return ext if ext is not None and all(hasattr(ext, a) for a in needed) else None


def qp_rows(
    problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], lam2: float
) -> tuple[list[float], list[float], list[float], list[float]]:
    """The QP of :func:`qp_problem.build_qp` as lists: (triu(P) in CSC order, c, lb, ub)."""
    n = len(q)
    cols = [[row[c] for row in jac] for c in range(n)]
    px = []
    for c in range(n):
        for r in range(c + 1):
            v = sum(a * b for a, b in zip(cols[r], cols[c], strict=True))
            px.append(v + lam2 if r == c else v)
    cvec = [-sum(a * b for a, b in zip(col, e, strict=True)) for col in cols]
    delta = problem.options.step_max
    lb, ub = [], []
    for v, lo, hi, circ in zip(q, problem._lo, problem._hi, problem._circle, strict=True):
        lo_b, hi_b = (-delta, delta) if circ else (max(lo - v, -delta), min(hi - v, delta))
        lb.append(lo_b)
        ub.append(hi_b)
    return px, cvec, lb, ub


def _inside(problem: IKProblem, q: list[float], x: list[float]) -> bool:
    delta = problem.options.step_max
    for v, dv, lo, hi, circ in zip(q, x, problem._lo, problem._hi, problem._circle, strict=True):
        if abs(dv) > delta:
            return False
        if not circ and not (lo <= v + dv <= hi):
            return False
    return True


def _fast_step_factory(context: OsqpContext) -> StepFn:
    def step(
        problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], lam2: float
    ) -> list[float] | None:
        if problem.options.qp_shortcut:
            # The QP is strictly convex (λ² > 0): when its unconstrained minimiser
            # (JᵀJ + λ²I)⁻¹Jᵀe — the DLS step — satisfies every bound, it is the
            # QP's solution, exactly. Only steps that hit a bound go to OSQP.
            x = dls_step(problem, q, e, jac, lam2)
            if _inside(problem, q, x):
                return x
        px, cvec, lb, ub = qp_rows(problem, q, e, jac, lam2)
        # Scale the QP so that ‖c‖ = 1: x = s·z solves the original problem, and
        # OSQP's absolute tolerance becomes relative to the step.
        s = math.sqrt(sum(v * v for v in cvec))
        if s == 0.0:
            return [0.0] * len(q)
        if not math.isfinite(s):  # overflow: the caller ends the start as non-finite
            return [math.nan] * len(q)
        inv = 1.0 / s
        ext = context.ext(len(q))
        lvec = np.maximum(np.array(lb) * inv, -_INFTY)
        uvec = np.minimum(np.array(ub) * inv, _INFTY)
        if ext is not None:
            # OSQP's C solver object, bypassing the Python wrapper's per-call
            # bookkeeping (derivative cache, info dictionary): same calls, same result.
            ext.update_data_vec(q=np.array(cvec) * inv, l=lvec, u=uvec)
            ext.update_data_mat(P_x=np.array(px), P_i=None, A_x=None, A_i=None)
            ext.solve()
            status = ext.info.status_val
            x = ext.solution.x
        else:
            solver = context.solver(len(q))
            solver.update(Px=np.array(px), q=np.array(cvec) * inv, l=lvec, u=uvec)
            res = solver.solve(raise_error=False)
            status, x = res.info.status_val, res.x
        if status not in _OK or x is None or not np.all(np.isfinite(x)):
            return None
        return [float(v) * s for v in x]

    return step


def solve(
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: IKOptions | None = None,
    name: str = "qp",
    context: OsqpContext | None = None,
) -> IKResult:
    """Solve IK by QP on the OSQP fast path.

    Args:
        model: The chain's built model.
        target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
        q0: Initial guess [rad] or [m].
        options: Solver options (defaults: :class:`IKOptions`).
        name: Name recorded in the result.
        context: OSQP problems to reuse; a fresh one if None.
    """
    opt = options or IKOptions()
    problem = IKProblem(model, target, q0, opt)
    ctx = context if context is not None else OsqpContext()
    result = run(problem, _fast_step_factory(ctx), name, limited=True)
    result.extras["qp_solver"] = "osqp (fast path)"
    return result
