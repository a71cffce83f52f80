r"""The differential-IK QP of one iteration, built apart from solving it.

.. math::

    \min_{\Delta q}\ \tfrac12 \|J \Delta q - e\|^2 + \tfrac12 \lambda^2 \|\Delta q\|^2
    \quad \text{s.t.} \quad l - q \le \Delta q \le u - q,\ |\Delta q| \le \delta

i.e. :math:`P = J^T J + \lambda^2 I`, :math:`c = -J^T e`, bounds
:math:`\max(l - q, -\delta) \le \Delta q \le \min(u - q, \delta)` on box joints
and :math:`\pm\delta` on full-circle joints (wrapped after the step), with
:math:`\delta` the ``step_max`` option (infinite by default).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.ik_result import FloatArray

if TYPE_CHECKING:
    from ikcompare.solvers.ik_problem import IKProblem


@dataclass(frozen=True)
class QPStep:
    """The QP of one iteration: minimise ½ xᵀPx + cᵀx subject to lb ≤ x ≤ ub."""

    P: FloatArray
    c: FloatArray
    lb: FloatArray
    ub: FloatArray


def build_qp(
    problem: IKProblem,
    q: FloatArray | list[float],
    e: FloatArray | list[float],
    jac: FloatArray | list[list[float]],
    lam2: float,
) -> QPStep:
    """The QP of one IK iteration at ``q`` (see the module docstring)."""
    q = np.asarray(q, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    jac = np.asarray(jac, dtype=np.float64)
    n = q.size
    P = jac.T @ jac
    P[np.diag_indices(n)] += lam2
    c = -(jac.T @ e)
    delta = problem.options.step_max
    lb = np.where(problem.box, problem.lower - q, -np.inf)
    ub = np.where(problem.box, problem.upper - q, np.inf)
    lb = np.maximum(lb, -delta)
    ub = np.minimum(ub, delta)
    return QPStep(P, c, lb, ub)
