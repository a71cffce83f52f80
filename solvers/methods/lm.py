r"""Levenberg–Marquardt IK: a damped Gauss–Newton step, kept only if it reduces :math:`\|e\|`.

Each iteration proposes

.. math:: \Delta q = (J^T J + W_N)^{-1} J^T e = J^T (J J^T + \lambda^2 I)^{-1} e,
   \qquad W_N = \lambda^2 I,

(the two forms are equal for a scalar :math:`W_N`; the second solves a 2×2 or
3×3 system) with :math:`\lambda^2 = \mu\,w(e)` [m²]: a rule :math:`w` times an
adaptive multiplier :math:`\mu`. The loop takes :math:`q' = \Pi(q + \Delta q)`
(projected onto the limits, full-circle joints wrapped) and the method keeps it
only if :math:`\|e(q')\|^2 < \|e(q)\|^2` (the Euclidean norm of the task rows, whose
square the step minimises; on pose targets not the reported error max(‖Δp‖, |Δφ|),
which a good small step may raise); then :math:`\mu \leftarrow
\max(\mu\,\rho_{down}, \mu_{min})`, else the step is rejected and
:math:`\mu \leftarrow \mu\,\rho_{up}` (Marquardt 1963's multiplier update).
A start whose steps keep being rejected stalls (the loop's stall rule), and one
whose step vanishes under a huge :math:`\mu` stops ``stalled`` too.

Rules :math:`w(e)`, with :math:`E = \tfrac12\|e\|^2` [m²]:

* ``sugihara`` (Sugihara, "Solvability-unconcerned inverse kinematics by the
  Levenberg–Marquardt method", IEEE T-RO 27(5), 2011):
  :math:`w = E + \bar w`, the error-dependent damping plus a small bias
  :math:`\bar w` that keeps the step defined at a singular, solved pose;
* ``chan`` (Chan & Lawrence, "General inverse kinematics with the error damped
  pseudo-inverse", ICRA 1988): :math:`w = E`, the error-damped pseudo-inverse
  (no bias: the step becomes Gauss–Newton as the error vanishes);
* ``levenberg`` (Levenberg 1944): :math:`w = \lambda_0^2`, a constant, so only
  :math:`\mu` adapts.

roboticstoolbox's ``ik_LM`` offers the same three forms (``chan``,
``sugihara``, ``wampler``) with a fixed multiplier and no step rejection.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from ikcompare.solvers.core.damping import LENGTH_MAX
from ikcompare.solvers.core.method import IKMethod, MethodEntry, always
from ikcompare.solvers.core.option_fields import validate
from ikcompare.solvers.core.small_linalg import dot, dot_rows
from ikcompare.solvers.methods.dls import STEP_LIMIT_MODES, limited_step, limited_step_batch

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.problem import IKProblem, JointBox
    from ikcompare.solvers.core.result import FloatArray

LM_RULES = ("sugihara", "chan", "levenberg")


@dataclass(frozen=True)
class LMOptions:
    r"""Options of the LM method.

    Attributes:
        rule: The damping rule :math:`w(e)`: ``sugihara``, ``chan`` or ``levenberg``.
        mu_init: Initial multiplier :math:`\mu` of each start.
        mu_up: :math:`\rho_{up} > 1`, applied after a rejected step.
        mu_down: :math:`\rho_{down} \in (0, 1]`, applied after an accepted step.
        mu_min: Smallest multiplier.
        damping_bias: :math:`\bar w` [m²] of ``sugihara``.
        damping_value: :math:`\lambda_0` [m] of ``levenberg``.
        limits: ``project`` (onto the limits after each step), ``clamp`` (the clamping
            loop of :mod:`~ikcompare.solvers.core.clamping`, then the projection) or
            ``ignore``.
    """

    rule: str = field(default="sugihara", metadata={"choices": LM_RULES})
    mu_init: float = field(default=1.0, metadata={"positive": True, "inf": False})
    mu_up: float = field(default=10.0, metadata={"min": 1.0, "inf": False})
    mu_down: float = field(default=0.1, metadata={"positive": True, "max": 1.0})
    mu_min: float = field(default=1e-6, metadata={"positive": True, "inf": False})
    damping_bias: float = field(default=1e-6, metadata={"min": 0.0, "inf": False})
    damping_value: float = field(default=0.05, metadata={"positive": True, "max": LENGTH_MAX})
    limits: str = field(default="project", metadata={"choices": STEP_LIMIT_MODES})

    def __post_init__(self) -> None:
        """Validate every field; :class:`SolverError` names the bad one."""
        validate(self, "lm options")


Weight = TypeVar("Weight", float, np.ndarray)


def rule_weight(opt: LMOptions, e2: Weight) -> Weight:
    r""":math:`w(e)` [m²] of ``opt.rule`` at :math:`\|e\|^2 =` ``e2`` (a float or (M,) array)."""
    if opt.rule == "sugihara":
        return 0.5 * e2 + opt.damping_bias
    if opt.rule == "chan":
        return 0.5 * e2
    return 0.0 * e2 + opt.damping_value**2  # the constant, in e2's type and shape


class LMMethod(IKMethod):
    r"""The LM step and acceptance under :class:`LMOptions`; :math:`\mu` is per start."""

    def __init__(self, options: LMOptions, model: ChainModel) -> None:
        """An LM method for ``model``."""
        self.options = options
        self.limited = options.limits != "ignore"
        self.clamp = options.limits == "clamp"
        self._mu = options.mu_init
        self._mus: FloatArray = np.empty(0)

    def begin(self, problem: IKProblem) -> None:
        r"""Reset :math:`\mu` for a new start."""
        self._mu = self.options.mu_init

    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float]:
        r"""The damped step with :math:`\lambda^2 = \mu\,w(e)`."""
        lam2 = self._mu * rule_weight(self.options, dot(e, e))
        return limited_step(self.clamp, problem.limits, q, e, jac, lam2)

    def accept(self, e: list[float], e_new: list[float]) -> bool:
        r"""Keep a step that reduces the cost :math:`\|e\|^2`; adapt :math:`\mu` either way.

        The cost the step minimises, not the task error's norm: on pose targets that is
        max(‖Δp‖, |Δφ|), which a small step down :math:`\|e\|^2` may raise.
        """
        opt = self.options
        if dot(e_new, e_new) < dot(e, e):
            self._mu = max(self._mu * opt.mu_down, opt.mu_min)
            return True
        self._mu *= opt.mu_up
        return False

    def batch_begin(self, m: int) -> None:
        r"""One :math:`\mu` per problem of the batched start."""
        self._mus = np.full(m, self.options.mu_init)

    def batch_select(self, keep: np.ndarray) -> None:
        """Narrow the multipliers with the working set."""
        self._mus = self._mus[keep]

    def batch_state(self) -> FloatArray:
        r"""Each working column's :math:`\mu`, for the per-target loop to go on with."""
        return self._mus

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
        lam2 = self._mus * rule_weight(self.options, dot(e, e))
        dq = limited_step_batch(self.clamp, limits, q, e, jac, lam2)
        return dq, None

    def batch_accept(self, e: FloatArray, e_new: FloatArray) -> np.ndarray:
        """:meth:`accept` for M problems (``e``, ``e_new``: rows × M)."""
        opt = self.options
        acc = dot_rows(e_new, e_new) < dot_rows(e, e)
        self._mus = np.where(
            acc, np.maximum(self._mus * opt.mu_down, opt.mu_min), self._mus * opt.mu_up
        )
        return acc


#: This method's registry entry (gathered by :mod:`~ikcompare.solvers.methods.registry`).
METHOD = MethodEntry(
    "lm",
    LMOptions,
    lambda o, m, loop: LMMethod(o, m),
    "Levenberg-Marquardt: damped steps kept only if they reduce the error, adaptive damping",
    always,
)
