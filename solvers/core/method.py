r"""What an iterative IK method supplies to the loop: a step, and whether to keep it.

A method proposes :math:`\Delta q` at the current iterate; the loop scales it to
``step_max``, takes :math:`q' = \Pi(q + \Delta q)` (projected onto the limits
when the method is limit-aware), evaluates the task error at :math:`q'` and asks
the method whether to accept it. DLS and QP always accept; a method with step
control (Levenberg–Marquardt) may reject a step that does not reduce the error
and adapt its own state (its damping) before the next proposal.

A method with an algorithm of its own for a whole start (bounded least
squares through SciPy) implements :meth:`IKMethod.run_start` instead of
:meth:`IKMethod.step`; the loop still runs its starts, restarts and budget.

A method that also implements :meth:`IKMethod.batch_step` runs in the batched
engine (:mod:`batch_loop`): the same step for M problems at once, as arrays.
A method with per-problem state keeps it in arrays aligned with the working
set, reset by :meth:`batch_begin` and narrowed by :meth:`batch_select`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import IKProblem, JointBox
    from ikcompare.solvers.core.result import FloatArray


class IKMethod:
    """An iterative IK method (one instance per solver; it may keep warm state).

    Attributes:
        limited: Whether the loop keeps ``q`` within the limits (projection after
            each step). A limit-unaware method lets ``q`` leave them.
        clips: With ``limited``, whether the projection clips box joints (else it
            only wraps full-circle joints, and a step's excursion stays visible).
        backend_name: What solves its subproblem (for results' extras), or "".
    """

    limited: bool = True
    clips: bool = True
    backend_name: str = ""

    def begin(self, problem: IKProblem) -> None:
        """Called before each start (reset per-start state)."""

    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float] | None:
        """The proposed step at ``q`` (task error ``e``, Jacobian rows ``jac``, norm ``err``).

        Returns None when the method's subproblem failed (status ``qp_failed``).
        """
        raise NotImplementedError(f"{type(self).__name__} runs whole starts (run_start)")

    @property
    def owns_start(self) -> bool:
        """Whether this method runs whole starts itself (:meth:`run_start`)."""
        return type(self).run_start is not IKMethod.run_start

    def run_start(
        self,
        problem: IKProblem,
        loop: LoopOptions,
        q: FloatArray,
        cap: int,
        deadline: float,
        trace: list[float] | None = None,
    ) -> tuple[FloatArray, str, float, int]:
        """One start from ``q`` of at most ``cap`` iterations before ``deadline``.

        Returns the final q, its status, task error and the iterations used; appends the
        task error of every iterate to ``trace`` when given.
        """
        raise NotImplementedError(f"{type(self).__name__} steps (step)")

    def accept(self, err: float, err_new: float) -> bool:
        """Whether to keep a step that takes the error from ``err`` to ``err_new``."""
        return True

    @property
    def batched(self) -> bool:
        """Whether this method implements :meth:`batch_step`."""
        return type(self).batch_step is not IKMethod.batch_step

    def batch_step(
        self,
        limits: JointBox,
        q: FloatArray,
        e: FloatArray,
        jac: FloatArray,
        err: FloatArray,
        q0: FloatArray,
    ) -> tuple[FloatArray, np.ndarray]:
        """Steps (n, M) at M iterates, and (M,) whether each one's subproblem failed.

        The batch axis is last: ``q`` (n, M), ``e`` (r, M), ``jac`` (r, n, M),
        ``err`` (M,), ``q0`` the problems' initial guesses (n, M). Same step as
        :meth:`step`, column by column.
        """
        raise NotImplementedError(f"{type(self).__name__} has no batched step")

    def batch_begin(self, m: int) -> None:
        """Called before each batched start of ``m`` problems."""

    def batch_select(self, keep: np.ndarray) -> None:
        """The working set keeps the columns where ``keep`` is true."""

    def batch_accept(self, err: FloatArray, err_new: FloatArray) -> np.ndarray:
        """(M,) whether to keep each step (batched :meth:`accept`)."""
        return np.ones(err.shape, dtype=bool)


@dataclass(frozen=True)
class MethodEntry:
    """A method's registry entry, declared beside its implementation (``METHOD``).

    Attributes:
        name: Method name (``config.method``).
        options: Its options dataclass.
        make: ``make(options, model, loop) -> IKMethod`` (a new instance per solver).
        summary: One line for help texts.
    """

    name: str
    options: type
    make: Callable[[Any, ChainModel, LoopOptions], IKMethod]
    summary: str
