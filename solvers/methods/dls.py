r"""Damped least squares (DLS) IK on Pinocchio's FK and frame Jacobian.

Each iteration takes the step

.. math:: \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e

(Wampler 1986; Nakamura & Hanafusa 1986), with :math:`\lambda^2` from the
damping scheme (:mod:`damping`: fixed, error-dependent after Sugihara 2011, or
singular-value-dependent after Nakamura & Hanafusa). With ``limits = project``
(default) the loop projects the configuration onto the joint limits after each
step (full-circle joints wrapped); ``clamp`` first takes the step through the clamping
loop (:mod:`~ikcompare.solvers.core.clamping`: a joint the step would push past a limit
is held on it and the step re-solved for the others, Baerlocher & Boulic 2004), then
projects; with ``ignore`` the limits are ignored, as a limit-unaware solver does. For a
redundant target (RRR, position only) the step is the damped minimum-norm step, so the
solver stays near its start on the self-motion family; ``secondary`` adds a null-space
step towards the middle of the joint ranges (Liégeois 1977) or the initial guess. A task
with as many rows as joints (an RR or RP position, an RRR pose) has no null space: the
step is then the primary one itself, not that step plus a zero (so the kernels run it as
plain DLS, with the same bits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.core.clamping import clamp_step, clamp_step_batch
from ikcompare.solvers.core.damping import DampingOptions, damping_lam2, damping_lam2_batch
from ikcompare.solvers.core.method import BatchDefaults, IKMethod, MethodEntry, always
from ikcompare.solvers.core.option_fields import validate
from ikcompare.solvers.core.small_linalg import (
    gram,
    gram_entries,
    j_entries,
    j_times,
    jt_entries,
    jt_times,
    solve_spd,
    sym_solve,
)

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.problem import IKProblem, JointBox
    from ikcompare.solvers.core.result import FloatArray

LIMIT_MODES = ("project", "ignore")
#: The limit modes of the damped-step methods (DLS, LM): :data:`LIMIT_MODES` and ``clamp``.
STEP_LIMIT_MODES = ("project", "clamp", "ignore")
SECONDARY_OBJECTIVES = ("none", "mid_range", "initial")


@dataclass(frozen=True)
class DLSOptions(DampingOptions):
    r"""Options of the DLS method (with those of :class:`DampingOptions`).

    Attributes:
        limits: ``project`` (onto the limits after each step), ``clamp`` (the clamping
            loop, then the projection) or ``ignore``.
        secondary: Null-space objective on a redundant task: ``none``,
            ``mid_range`` or ``initial``.
        secondary_gain: Gain :math:`k` of the secondary step
            :math:`(I - J^+ J)\,k\,(q_{ref} - q)`.
    """

    limits: str = field(default="project", metadata={"choices": STEP_LIMIT_MODES})
    secondary: str = field(default="none", metadata={"choices": SECONDARY_OBJECTIVES})
    secondary_gain: float = field(default=0.1, metadata={"min": 0.0, "inf": False})

    def __post_init__(self) -> None:
        """Validate every field; :class:`SolverError` names the bad one."""
        validate(self, "dls options")
        if self.limits == "clamp" and self.damping == "none":
            raise SolverError(
                "dls options: limits = 'clamp' with damping = 'none' is singular once a "
                "joint is clamped (J Jᵀ loses rank); expected fixed, error or sigma damping",
                value=self.damping,
            )


def dls_step(e: list[float], jac: list[list[float]], lam2: float) -> list[float]:
    r"""The DLS step :math:`J^T (J J^T + \lambda^2 I)^{-1} e` (2 or 3 task rows).

    The arithmetic of :func:`dls_step_batch`, on floats (:mod:`small_linalg`). A
    singular, undamped system gives NaN (status ``non_finite``).
    """
    if len(jac) == 2:  # sym_solve's and jt_entries' arithmetic, written out (the hot path)
        j0, j1 = jac
        a00 = a11 = a01 = 0.0
        for u, v in zip(j0, j1, strict=True):
            a00 += u * u
            a11 += v * v
            a01 += u * v
        a00 += lam2
        a11 += lam2
        det = a00 * a11 - a01 * a01
        if det == 0.0:  # singular and undamped: no step (status non_finite)
            return [math.nan] * len(j0)
        w0 = (a11 * e[0] - a01 * e[1]) / det
        w1 = (a00 * e[1] - a01 * e[0]) / det
        return [u * w0 + v * w1 for u, v in zip(j0, j1, strict=True)]
    try:
        return jt_entries(jac, sym_solve(gram_entries(jac, lam2), e))
    except ZeroDivisionError:  # singular and undamped: no step
        return [math.nan] * len(jac[0])


def dls_step_batch(e: FloatArray, jac: FloatArray, lam2: FloatArray) -> FloatArray:
    """:func:`dls_step` for ``e`` (r, M), ``jac`` (r, n, M) and ``lam2`` (M,): (n, M)."""
    return jt_times(jac, solve_spd(gram(jac, lam2), e))


def limited_step(
    clamp: bool, limits: JointBox, q: list[float], e: list[float], jac: list[list[float]],
    lam2: float,
) -> list[float]:  # fmt: skip
    """:func:`dls_step`, through the clamping loop when ``clamp`` (DLS's and LM's step)."""
    if not clamp:
        return dls_step(e, jac, lam2)
    return clamp_step(
        lambda e_, j_: dls_step(e_, j_, lam2), q, e, jac, limits.lo, limits.hi, limits.circ
    )


def limited_step_batch(
    clamp: bool, limits: JointBox, q: FloatArray, e: FloatArray, jac: FloatArray,
    lam2: FloatArray,
) -> FloatArray:  # fmt: skip
    """:func:`limited_step` for M iterates (:func:`dls_step_batch`, ``clamp_step_batch``)."""
    if not clamp:
        return dls_step_batch(e, jac, lam2)
    lo, hi = limits.lower[:, None], limits.upper[:, None]
    return clamp_step_batch(dls_step_batch, q, e, jac, lam2, lo, hi, limits.box)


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
    task that is not redundant, and on full-circle joints for ``mid_range``. The
    arithmetic of :func:`secondary_step_batch`, on floats.
    """
    rows, n = len(jac), len(q)
    if rows >= n:
        return [0.0] * n
    limits = problem.limits
    ref = limits.mid if opt.secondary == "mid_range" else problem.q0
    z = [opt.secondary_gain * (float(r) - v) for r, v in zip(ref, q, strict=True)]
    if opt.secondary == "mid_range":  # full-circle joints have no middle to return to
        z = [0.0 if c else v for v, c in zip(z, limits.circ, strict=True)]
    try:
        back = jt_entries(jac, sym_solve(gram_entries(jac, lam2), j_entries(jac, z)))
    except ZeroDivisionError:  # singular and undamped
        return [math.nan] * n
    return [a - b for a, b in zip(z, back, strict=True)]


class DLSMethod(BatchDefaults, IKMethod):
    """The DLS step under :class:`DLSOptions`."""

    def __init__(self, options: DLSOptions, model: ChainModel) -> None:
        """A DLS method for ``model`` (no per-model state)."""
        self.options = options
        self.limited = options.limits != "ignore"
        self.clamp = options.limits == "clamp"

    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float]:
        """The damped step, plus the secondary null-space step if configured (redundant only)."""
        opt = self.options
        lam2 = damping_lam2(opt, e, jac)
        primary = limited_step(self.clamp, problem.limits, q, e, jac, lam2)
        # a null-space objective moves a redundant task only: with as many rows as joints
        # (an RR or RP position, an RRR pose) the step is the primary one itself
        if opt.secondary == "none" or len(jac) >= len(q) or not math.isfinite(primary[0]):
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
    ) -> tuple[FloatArray, None]:
        """:meth:`step` for M iterates (never fails)."""
        opt = self.options
        lam2 = damping_lam2_batch(opt, e, jac)
        dq = limited_step_batch(self.clamp, limits, q, e, jac, lam2)
        if opt.secondary != "none" and jac.shape[0] < jac.shape[1]:  # redundant only (step)
            dq = dq + secondary_step_batch(limits, opt, q, q0, jac, lam2)
        return dq, None


#: This method's registry entry (gathered by :mod:`~ikcompare.solvers.methods.registry`).
METHOD = MethodEntry(
    "dls",
    DLSOptions,
    lambda o, m, loop: DLSMethod(o, m),
    "damped least squares",
    always,
)
