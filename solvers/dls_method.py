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

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.damping import DampingOptions, damping_lam2, damping_lam2_batch
from ikcompare.solvers.ik_method import IKMethod
from ikcompare.solvers.option_fields import validate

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
        w0 = (a11 * e[0] - a01 * e[1]) / det
        w1 = (a00 * e[1] - a01 * e[0]) / det
        return [a * w0 + b * w1 for a, b in zip(j0, j1, strict=True)]
    j = np.array(jac)
    a = j @ j.T
    a[np.diag_indices_from(a)] += lam2
    out: list[float] = (j.T @ np.linalg.solve(a, np.array(e))).tolist()
    return out


def dls_step_batch(e: FloatArray, jac: FloatArray, lam2: FloatArray) -> FloatArray:
    """:func:`dls_step` for ``e`` (M, r), ``jac`` (M, r, n) and ``lam2`` (M,)."""
    if jac.shape[1] == 2:
        j0, j1 = jac[:, 0], jac[:, 1]
        a00 = np.einsum("ij,ij->i", j0, j0) + lam2
        a11 = np.einsum("ij,ij->i", j1, j1) + lam2
        a01 = np.einsum("ij,ij->i", j0, j1)
        det = a00 * a11 - a01 * a01
        w0 = (a11 * e[:, 0] - a01 * e[:, 1]) / det
        w1 = (a00 * e[:, 1] - a01 * e[:, 0]) / det
        out: FloatArray = j0 * w0[:, None] + j1 * w1[:, None]
        return out
    if jac.shape[1] == 3:
        return jac_t_times(jac, solve_sym3(gram_rows(jac, lam2), e))
    a = np.einsum("mik,mjk->mij", jac, jac)
    a += lam2[:, None, None] * np.eye(jac.shape[1])
    w = np.linalg.solve(a, e[..., None])
    out = np.einsum("mrk,mr->mk", jac, w[..., 0])
    return out


def gram_rows(jac: FloatArray, lam2: FloatArray) -> list[FloatArray]:
    r"""The entries of :math:`J J^T + \lambda^2 I` for (M, 3, n) Jacobians.

    Returns :math:`a_{00}, a_{01}, a_{02}, a_{11}, a_{12}, a_{22}`, each (M,).
    """
    r0, r1, r2 = jac[:, 0], jac[:, 1], jac[:, 2]

    def dot(a: FloatArray, b: FloatArray) -> FloatArray:
        out: FloatArray = np.einsum("ij,ij->i", a, b)
        return out

    return [
        dot(r0, r0) + lam2,
        dot(r0, r1),
        dot(r0, r2),
        dot(r1, r1) + lam2,
        dot(r1, r2),
        dot(r2, r2) + lam2,
    ]


def solve_sym3(a: list[FloatArray], b: FloatArray) -> FloatArray:
    """Solutions (M, 3) of M symmetric 3 × 3 systems (:func:`gram_rows`), by the adjugate."""
    a00, a01, a02, a11, a12, a22 = a
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    out = np.empty_like(b)
    out[:, 0] = (c00 * b0 + c01 * b1 + c02 * b2) / det
    out[:, 1] = (c01 * b0 + c11 * b1 + c12 * b2) / det
    out[:, 2] = (c02 * b0 + c12 * b1 + c22 * b2) / det
    return out


def jac_t_times(jac: FloatArray, w: FloatArray) -> FloatArray:
    """:math:`J^T w` for (M, r, n) Jacobians and (M, r) vectors."""
    out: FloatArray = np.einsum("mrk,mr->mk", jac, w)
    return out


def secondary_step_batch(
    limits: JointBox,
    opt: DLSOptions,
    q: FloatArray,
    q0: FloatArray,
    jac: FloatArray,
    lam2: FloatArray,
) -> FloatArray:
    """:func:`secondary_step` for M iterates (``q0``: each problem's initial guess)."""
    rows, n = jac.shape[1], jac.shape[2]
    if rows >= n:
        return np.zeros_like(q)
    ref = limits.mid if opt.secondary == "mid_range" else q0
    z = opt.secondary_gain * (ref - q)
    if opt.secondary == "mid_range":
        z = np.where(limits.circle, 0.0, z)
    a = np.einsum("mik,mjk->mij", jac, jac)
    a += lam2[:, None, None] * np.eye(rows)
    jz = np.einsum("mrk,mk->mr", jac, z)
    out: FloatArray = z - np.einsum("mrk,mr->mk", jac, np.linalg.solve(a, jz[..., None])[..., 0])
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
    out: list[float] = (z - j.T @ np.linalg.solve(a, j @ z)).tolist()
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
        if opt.secondary == "none":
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
        return dq, np.zeros(q.shape[0], dtype=bool)
