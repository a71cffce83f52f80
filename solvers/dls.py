r"""Damped least squares (DLS) IK on Pinocchio's FK and frame Jacobian.

Each iteration takes the step

.. math:: \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e

(Wampler 1986; Nakamura & Hanafusa 1986), with :math:`\lambda^2` from the
damping scheme of :class:`IKOptions` (fixed, error-dependent after Sugihara
2011, or singular-value-dependent after Nakamura & Hanafusa). With
``respect_limits`` (default) the configuration is projected onto the joint
limits after each step (full-circle joints wrapped); without it the limits are
ignored, as a limit-unaware solver does. For a redundant target (RRR,
position only) the step is the damped minimum-norm step, so the solver stays
near its start on the self-motion family; the ``secondary`` option adds a
null-space step towards the middle of the joint ranges or the initial guess.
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


def secondary_step(
    problem: IKProblem, q: list[float], jac: list[list[float]], lam2: float
) -> list[float]:
    r"""Null-space step :math:`(I - J^+ J)\,k\,(q_{ref} - q)` with the damped pseudo-inverse.

    :math:`J^+ = J^T (J J^T + \lambda^2 I)^{-1}`; :math:`q_{ref}` is the middle of
    the joint ranges (``mid_range``) or the initial guess (``initial``). Zero on a
    task that is not redundant.
    """
    j = np.array(jac)
    rows, n = j.shape
    if rows >= n:
        return [0.0] * n
    opt = problem.options
    ref = problem.mid if opt.secondary == "mid_range" else problem.q0
    z = opt.secondary_gain * (ref - np.array(q))
    if opt.secondary == "mid_range":  # full-circle joints have no middle to return to
        z = np.where(problem.circle, 0.0, z)
    a = j @ j.T
    a[np.diag_indices_from(a)] += lam2
    out: list[float] = (z - j.T @ np.linalg.solve(a, j @ z)).tolist()
    return out


def _dls_with_secondary(
    problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], lam2: float
) -> list[float]:
    primary = dls_step(problem, q, e, jac, lam2)
    extra = secondary_step(problem, q, jac, lam2)
    return [a + b for a, b in zip(primary, extra, strict=True)]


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
    step = dls_step if opt.secondary == "none" else _dls_with_secondary
    return run(problem, step, name, limited=opt.respect_limits)
