r"""Bounded nonlinear least squares IK through :func:`scipy.optimize.least_squares`.

One start solves

.. math:: \min_q \tfrac12 \|e(q)\|^2 \quad \text{s.t.}\quad l \le q \le u

with the trust-region reflective method (``trf``, Branch, Coleman & Li 1999;
or ``dogbox``), the task error :math:`e` of :mod:`ik_problem` as the residual
and :math:`\partial e / \partial q = -J` from the chain's analytic Jacobian (the
planar form derived from Pinocchio, or Pinocchio's frame Jacobian with
``kinematics = pinocchio``). Box joints are bounds; a full-circle joint (with
``wrap_full_circle``) is unbounded and wrapped into its range afterwards. With
``limits = ignore`` nothing is bounded.

This is what IKPy does internally, with finite differences instead of the
analytic Jacobian. A start stops when an iterate's task error is within the
loop's ``tol`` (``converged``; SciPy's callback, as every other method stops),
on SciPy's own tests (``ftol``, ``xtol``, ``gtol``: ``stalled``, a stationary
point that is not a solution, e.g. at a limit or a singularity) or after
``max_iterations`` residual evaluations (``max_iterations``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ikcompare.solvers.core.method import IKMethod, MethodEntry, never
from ikcompare.solvers.core.option_fields import validate
from ikcompare.solvers.core.result import CONVERGED, MAX_ITERATIONS, NON_FINITE, STALLED, TIME_LIMIT
from ikcompare.solvers.methods.dls import LIMIT_MODES

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import IKProblem
    from ikcompare.solvers.core.result import FloatArray

LSQ_ALGORITHMS = ("trf", "dogbox")


@dataclass(frozen=True)
class LSQOptions:
    """Options of the bounded least-squares method.

    Attributes:
        algorithm: SciPy's bounded method: ``trf`` or ``dogbox``.
        ftol: Relative decrease of the cost below which SciPy stops.
        xtol: Relative step size below which SciPy stops.
        gtol: Scaled gradient norm below which SciPy stops.
        limits: ``project`` (the limits as bounds) or ``ignore``.
    """

    algorithm: str = field(default="trf", metadata={"choices": LSQ_ALGORITHMS})
    ftol: float = field(default=1e-12, metadata={"min": 1e-15, "max": 1.0})
    xtol: float = field(default=1e-12, metadata={"min": 1e-15, "max": 1.0})
    gtol: float = field(default=1e-12, metadata={"min": 1e-15, "max": 1.0})
    limits: str = field(default="project", metadata={"choices": LIMIT_MODES})

    def __post_init__(self) -> None:
        """Validate every field; :class:`SolverError` names the bad one."""
        validate(self, "lsq options")


class _OutOfTime(Exception):
    """Raised inside SciPy's callbacks when the time limit ran out."""


class LSQMethod(IKMethod):
    """Whole starts by :func:`scipy.optimize.least_squares` under :class:`LSQOptions`."""

    backend_name = "scipy.optimize.least_squares"

    def __init__(self, options: LSQOptions, model: ChainModel) -> None:
        """An LSQ method for ``model``."""
        self.options = options
        self.limited = options.limits == "project"

    def run_start(
        self,
        problem: IKProblem,
        loop: LoopOptions,
        q: FloatArray,
        cap: int,
        deadline: float,
        trace: list[float] | None = None,
    ) -> tuple[FloatArray, str, float, int]:
        """One bounded least-squares solve from ``q`` (at most ``cap`` residual evaluations)."""
        opt = self.options
        limits = problem.limits
        if self.limited:
            lower = np.where(limits.box, limits.lower, -np.inf)
            upper = np.where(limits.box, limits.upper, np.inf)
        else:
            lower = np.full(q.size, -np.inf)
            upper = np.full(q.size, np.inf)
        last: list[Any] = [q, None]  # the last point evaluated, and its residual
        calls = [0]
        timed = deadline < math.inf

        def evaluate(x: FloatArray) -> tuple[list[float], list[list[float]], float]:
            if last[1] is None or not np.array_equal(last[0], x):
                if timed and time.perf_counter() > deadline:
                    raise _OutOfTime
                calls[0] += 1
                last[0], last[1] = x.copy(), problem.residual(x.tolist())
            out: tuple[list[float], list[list[float]], float] = last[1]
            return out

        def fun(x: FloatArray) -> FloatArray:
            return np.array(evaluate(x)[0])

        def jac(x: FloatArray) -> FloatArray:
            return -np.array(evaluate(x)[1])

        tol = loop.tol

        def callback(x: FloatArray) -> None:
            err = evaluate(x)[2]
            if trace is not None:
                trace.append(err)
            if err <= tol:
                raise StopIteration  # solved to the loop's tol, like every other method
            if timed and time.perf_counter() > deadline:
                raise _OutOfTime

        if cap < 1:
            return q, MAX_ITERATIONS, problem.residual(q.tolist())[2], 0
        from scipy.optimize import least_squares  # 0.4 s to import: only when lsq runs

        try:
            err0 = evaluate(q)[2]
            if trace is not None:
                trace.append(err0)
            if err0 <= tol:
                return self._final(problem, q, CONVERGED, 0, tol)
            res = least_squares(
                fun,
                q,
                jac=jac,
                bounds=(lower, upper),
                method=opt.algorithm,
                ftol=opt.ftol,
                xtol=opt.xtol,
                gtol=opt.gtol,
                max_nfev=cap,
                callback=callback,
            )
        except _OutOfTime:
            return self._final(problem, last[0], TIME_LIMIT, calls[0], tol)
        except ValueError:  # SciPy refuses residuals that are not finite
            return q, NON_FINITE, math.inf, 0
        status = MAX_ITERATIONS if res.status == 0 else STALLED
        return self._final(problem, res.x, status, int(res.njev or res.nfev), tol)

    def _final(
        self, problem: IKProblem, x: FloatArray, status: str, its: int, tol: float
    ) -> tuple[FloatArray, str, float, int]:
        """Wrap full-circle joints (box joints are inside already) and judge by ``tol``."""
        q = problem.limits.project(x) if self.limited else np.array(x, dtype=np.float64)
        err = problem.residual(q.tolist())[2]
        if not math.isfinite(err):
            return q, NON_FINITE, err, its
        return q, CONVERGED if err <= tol else status, err, its


#: This method's registry entry (gathered by :mod:`~ikcompare.solvers.methods.registry`).
METHOD = MethodEntry(
    "lsq",
    LSQOptions,
    lambda o, m, loop: LSQMethod(o, m),
    "bounded nonlinear least squares (scipy.optimize.least_squares, TRF)",
    never,
)
