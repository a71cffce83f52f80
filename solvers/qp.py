r"""QP IK under joint limits, one QP per iteration through qpsolvers.

Each iteration solves the QP of :mod:`qp_problem` with the chosen qpsolvers
backend (OSQP by default, tight settings from :mod:`qp_backends`) and takes
:math:`q \leftarrow \Pi(q + \Delta q)`, where :math:`\Pi` clips box joints to
their limits (removing a backend's primal residual, at most its tolerance)
and wraps full-circle joints. A failed QP ends the solve with status
``qp_failed``. Nothing a backend prints reaches stdout. For a redundant target
the damping term :math:`\tfrac12\lambda^2\|\Delta q\|^2` keeps the step short:
the solver stays near its start on the self-motion family.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import qpsolvers

from ikcompare.quiet import silenced
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.ik_problem import IKProblem, run
from ikcompare.solvers.ik_result import FloatArray, IKResult
from ikcompare.solvers.qp_backends import backend_settings, check_backend
from ikcompare.solvers.qp_problem import build_qp

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


def _finite_bounds(v: FloatArray, sign: float) -> FloatArray:
    """Qpsolvers backends disagree on infinite bounds: use a large finite number."""
    return np.where(np.isfinite(v), v, sign * 1e20)


def qpsolvers_step(
    problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], lam2: float
) -> list[float] | None:
    """One QP IK step solved by qpsolvers' ``solve_problem``; None if the backend failed."""
    qp = build_qp(problem, q, e, jac, lam2)
    name = problem.options.qp_solver
    prob = qpsolvers.Problem(
        qp.P, qp.c, lb=_finite_bounds(qp.lb, -1.0), ub=_finite_bounds(qp.ub, 1.0)
    )
    with warnings.catch_warnings(), silenced("stdout"):
        warnings.simplefilter("ignore")
        try:
            sol = qpsolvers.solve_problem(prob, solver=name, **backend_settings(name))
        except Exception:  # a backend error is a failed QP, recorded as a status
            return None
    if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    return [float(v) for v in sol.x]


def solve(
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: IKOptions | None = None,
    name: str = "qp_qpsolvers",
) -> IKResult:
    """Solve IK by a QP per iteration through qpsolvers (backend ``options.qp_solver``).

    Args:
        model: The chain's built model.
        target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
        q0: Initial guess [rad] or [m].
        options: Solver options (defaults: :class:`IKOptions`).
        name: Name recorded in the result.
    """
    opt = options or IKOptions()
    check_backend(opt.qp_solver)
    problem = IKProblem(model, target, q0, opt)
    result = run(problem, qpsolvers_step, name, limited=True)
    result.extras["qp_solver"] = opt.qp_solver
    return result
