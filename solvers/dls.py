r"""Damped least squares (DLS) IK on Pinocchio's FK and frame Jacobian.

Each iteration takes the step

.. math:: \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e

(Wampler 1986; Nakamura & Hanafusa 1986), with :math:`\lambda^2` from the
damping scheme of :class:`IKOptions` (fixed, error-dependent after Sugihara
2011, or singular-value-dependent after Nakamura & Hanafusa). With
``respect_limits`` (default) the configuration is projected onto the joint
limits after each step (full-circle joints wrapped); without it the limits are
ignored, as a limit-unaware solver does. For a redundant target (RRR,
position only) the step is the damped minimum-norm step: the solver stays on
the self-motion family point nearest its start, without a secondary objective.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.ik_problem import IKProblem, run
from ikcompare.solvers.ik_result import FloatArray, IKResult

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


def dls_step(
    problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], lam2: float
) -> list[float]:
    r"""The DLS step :math:`J^T (J J^T + \lambda^2 I)^{-1} e` (2 or 3 task rows)."""
    if len(jac) == 2:
        j0, j1 = jac
        a00 = sum(v * v for v in j0) + lam2
        a11 = sum(v * v for v in j1) + lam2
        a01 = sum(a * b for a, b in zip(j0, j1, strict=True))
        det = a00 * a11 - a01 * a01
        w0 = (a11 * e[0] - a01 * e[1]) / det
        w1 = (a00 * e[1] - a01 * e[0]) / det
        return [a * w0 + b * w1 for a, b in zip(j0, j1, strict=True)]
    j = np.array(jac)
    a = j @ j.T
    a[np.diag_indices_from(a)] += lam2
    out: list[float] = (j.T @ np.linalg.solve(a, np.array(e))).tolist()
    return out


def solve(
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: IKOptions | None = None,
    name: str = "dls",
) -> IKResult:
    """Solve IK by damped least squares from ``q0``.

    Args:
        model: The chain's built model.
        target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
        q0: Initial guess [rad] or [m].
        options: Solver options (defaults: :class:`IKOptions`).
        name: Name recorded in the result.

    Returns:
        The result; non-convergence is a status, not an exception.
    """
    opt = options or IKOptions()
    problem = IKProblem(model, target, q0, opt)
    return run(problem, dls_step, name, limited=opt.respect_limits)
