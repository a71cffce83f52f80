r"""What an iterative IK method supplies to the loop: a step, and whether to keep it.

A method proposes :math:`\Delta q` at the current iterate; the loop scales it to
``step_max``, takes :math:`q' = \Pi(q + \Delta q)` (projected onto the limits
when the method is limit-aware), evaluates the task error at :math:`q'` and asks
the method whether to accept it. DLS and QP always accept; a method with step
control (Levenberg–Marquardt) may reject a step that does not reduce the error
and adapt its own state (its damping) before the next proposal.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ikcompare.solvers.ik_problem import IKProblem


class IKMethod(ABC):
    """An iterative IK method (one instance per solver; it may keep warm state).

    Attributes:
        limited: Whether the loop keeps ``q`` within the limits (projection after
            each step). A limit-unaware method lets ``q`` leave them.
        backend_name: What solves its subproblem (for results' extras), or "".
    """

    limited: bool = True
    backend_name: str = ""

    def begin(self, problem: IKProblem) -> None:  # noqa: B027 - optional hook
        """Called before each start (reset per-start state)."""

    @abstractmethod
    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float] | None:
        """The proposed step at ``q`` (task error ``e``, Jacobian rows ``jac``, norm ``err``).

        Returns None when the method's subproblem failed (status ``qp_failed``).
        """

    def accept(self, err: float, err_new: float) -> bool:
        """Whether to keep a step that takes the error from ``err`` to ``err_new``."""
        return True
