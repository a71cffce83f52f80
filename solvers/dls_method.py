r"""Damped least squares (DLS) IK on Pinocchio's FK and frame Jacobian.

Each iteration takes the step

.. math:: \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e

(Wampler 1986; Nakamura & Hanafusa 1986), with :math:`\lambda^2` from the
damping scheme (:mod:`damping`: fixed, error-dependent after Sugihara 2011, or
singular-value-dependent after Nakamura & Hanafusa). With ``limits = project``
(default) the loop projects the configuration onto the joint limits after each
step (full-circle joints wrapped); with ``ignore`` the limits are ignored, as a
limit-unaware solver does. For a redundant target (RRR, position only) the
step is the damped minimum-norm step, so the solver stays near its start on the
self-motion family; ``secondary`` adds a null-space step towards the middle of
the joint ranges (Liégeois 1977) or the initial guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.damping import DampingOptions, damping_lam2, damping_lam2_batch
from ikcompare.solvers.ik_method import IKMethod
from ikcompare.solvers.option_fields import validate
from ikcompare.solvers.small_linalg import gram, j_times, jt_times, solve_spd

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.ik_problem import IKProblem, JointBox
    from ikcompare.solvers.ik_result import FloatArray

LIMIT_MODES = ("project", "ignore")
SECONDARY_OBJECTIVES = ("none", "mid_range", "initial")


@dataclass(frozen=True)
class DLSOptions(DampingOptions):
    r"""Options of the DLS method (with those of :class:`DampingOptions`).

    Attributes:
        limits: ``project`` (onto the limits after each step) or ``ignore``.
        secondary: Null-space objective on a redundant task: ``none``,
            ``mid_range`` or ``initial``.
        secondary_gain: Gain :math:`k` of the secondary step
            :math:`(I - J^+ J)\,k\,(q_{ref} - q)`.
    """

    limits: str = field(default="project", metadata={"choices": LIMIT_MODES})
    secondary: str = field(default="none", metadata={"choices": SECONDARY_OBJECTIVES})
    secondary_gain: float = field(default=0.1, metadata={"min": 0.0, "inf": False})

    def __post_init__(self) -> None:
        """Validate every field; :class:`SolverError` names the bad one."""
        validate(self, "dls options")


def dls_step(e: list[float], jac: list[list[float]], lam2: float) -> list[float]:
    r"""The DLS step :math:`J^T (J J^T + \lambda^2 I)^{-1} e` (2 or 3 task rows)."""
    if len(jac) == 2:
        j0, j1 = jac
        a00 = sum(v * v for v in j0) + lam2
        a11 = sum(v * v for v in j1) + lam2
        a01 = sum(a * b for a, b in zip(j0, j1, strict=True))
        det = a00 * a11 - a01 * a01
        if det == 0.0:  # singular and undamped: no step (status non_finite)
            return [math.nan] * len(j0)
        w0 = (a11 * e[0] - a01 * e[1]) / det
        w1 = (a00 * e[1] - a01 * e[0]) / det
        return [a * w0 + b * w1 for a, b in zip(j0, j1, strict=True)]
    j = np.array(jac)
    a = j @ j.T
    a[np.diag_indices_from(a)] += lam2
    try:
        out: list[float] = (j.T @ np.linalg.solve(a, np.array(e))).tolist()
    except np.linalg.LinAlgError:  # singular and undamped
        return [math.nan] * j.shape[1]
    return out


def dls_step_batch(e: FloatArray, jac: FloatArray, lam2: FloatArray) -> FloatArray:
    """:func:`dls_step` for ``e`` (r, M), ``jac`` (r, n, M) and ``lam2`` (M,): (n, M)."""
    return jt_times(jac, solve_spd(gram(jac, lam2), e))


def secondary_step_batch(
    limits: JointBox,
    opt: DLSOptions,
    q: FloatArray,
    q0: FloatArray,
    jac: FloatArray,
    lam2: FloatArray,
) -> FloatArray:
    """:func:`secondary_step` for iterates ``q`` (n, M) (``q0``: the initial guesses)."""
    rows, n = jac.shape[0], jac.shape[1]
    if rows >= n:
        return np.zeros_like(q)
    ref = limits.mid[:, None] if opt.secondary == "mid_range" else q0
    z = opt.secondary_gain * (ref - q)
    if opt.secondary == "mid_range":
        z = np.where(limits.circle[:, None], 0.0, z)
    out: FloatArray = z - jt_times(jac, solve_spd(gram(jac, lam2), j_times(jac, z)))
    return out


def secondary_step(
    problem: IKProblem, opt: DLSOptions, q: list[float], jac: list[list[float]], lam2: float
) -> list[float]:
    r"""Null-space step :math:`(I - J^+ J)\,k\,(q_{ref} - q)` with the damped pseudo-inverse.

    :math:`J^+ = J^T (J J^T + \lambda^2 I)^{-1}`; :math:`q_{ref}` is the middle of
    the joint ranges (``mid_range``) or the initial guess (``initial``). Zero on a
    task that is not redundant, and on full-circle joints for ``mid_range``.
    """
    j = np.array(jac)
    rows, n = j.shape
    if rows >= n:
        return [0.0] * n
    limits = problem.limits
    ref = limits.mid if opt.secondary == "mid_range" else problem.q0
    z = opt.secondary_gain * (ref - np.array(q))
    if opt.secondary == "mid_range":  # full-circle joints have no middle to return to
        z = np.where(limits.circle, 0.0, z)
    a = j @ j.T
    a[np.diag_indices_from(a)] += lam2
    try:
        out: list[float] = (z - j.T @ np.linalg.solve(a, j @ z)).tolist()
    except np.linalg.LinAlgError:  # singular and undamped
        return [math.nan] * n
    return out


class DLSMethod(IKMethod):
    """The DLS step under :class:`DLSOptions`."""

    def __init__(self, options: DLSOptions, model: ChainModel) -> None:
        """A DLS method for ``model`` (no per-model state)."""
        self.options = options
        self.limited = options.limits == "project"

    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float]:
        """The damped step, plus the secondary null-space step if configured."""
        opt = self.options
        lam2 = damping_lam2(opt, e, jac)
        primary = dls_step(e, jac, lam2)
        if opt.secondary == "none" or not math.isfinite(primary[0]):
            return primary
        extra = secondary_step(problem, opt, q, jac, lam2)
        return [a + b for a, b in zip(primary, extra, strict=True)]

    def batch_step(
        self,
        limits: JointBox,
        q: FloatArray,
        e: FloatArray,
        jac: FloatArray,
        err: FloatArray,
        q0: FloatArray,
    ) -> tuple[FloatArray, np.ndarray]:
        """:meth:`step` for M iterates (never fails)."""
        opt = self.options
        lam2 = damping_lam2_batch(opt, e, jac)
        dq = dls_step_batch(e, jac, lam2)
        if opt.secondary != "none":
            dq = dq + secondary_step_batch(limits, opt, q, q0, jac, lam2)
        return dq, np.zeros(q.shape[1], dtype=bool)
