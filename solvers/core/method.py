r"""What an iterative IK method supplies to the loop: a step, and whether to keep it.

A method proposes :math:`\Delta q` at the current iterate; the loop scales it to
``step_max``, takes :math:`q' = \Pi(q + \Delta q)` (projected onto the limits
when the method is limit-aware), evaluates the task error at :math:`q'` and asks
the method whether to accept it. DLS and QP always accept; a method with step
control (Levenberg–Marquardt) may reject a step that does not reduce the error
and adapt its own state (its damping) before the next proposal.

Capabilities are protocols, checked with ``isinstance``, never found by
looking for overridden methods:

* :class:`StartRunner`: a method with an algorithm of its own for a whole start
  (bounded least squares through SciPy) implements ``run_start`` instead of
  ``step``; the loop still runs its starts, restarts and budget.
* :class:`BatchStepper`: a method that also implements ``batch_step`` runs in the
  batched engine (:mod:`~ikcompare.solvers.batch.loop`): the same step for M
  problems at once, as arrays. A method with per-problem state keeps it in
  arrays aligned with the working set, reset by ``batch_begin`` and narrowed by
  ``batch_select`` (:class:`BatchDefaults` gives the stateless ones).

Whether a configuration batches is known from its options alone
(:attr:`MethodEntry.batched`), so nobody builds a solver to ask.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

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

    def accept(self, e: list[float], e_new: list[float]) -> bool:
        """Whether to keep a step that takes the task error vector from ``e`` to ``e_new``."""
        return True


@runtime_checkable
class StartRunner(Protocol):
    """A method that runs whole starts itself (instead of :meth:`IKMethod.step`)."""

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
        ...


@runtime_checkable
class BatchStepper(Protocol):
    """A method with a batched step (the batched engine runs it)."""

    limited: bool

    def batch_step(
        self,
        limits: JointBox,
        q: FloatArray,
        e: FloatArray,
        jac: FloatArray,
        err: FloatArray,
        q0: FloatArray,
    ) -> tuple[FloatArray, np.ndarray | None]:
        """Steps (n, M) at M iterates, and (M,) whether each one's subproblem failed.

        The batch axis is last: ``q`` (n, M), ``e`` (r, M), ``jac`` (r, n, M),
        ``err`` (M,), ``q0`` the problems' initial guesses (n, M). Same step as
        :meth:`IKMethod.step`, column by column. None for the mask: none can fail (no
        array per iteration for a method that never fails).
        """
        ...

    def batch_begin(self, m: int) -> None:
        """Called before each batched start of ``m`` problems."""
        ...

    def batch_select(self, keep: np.ndarray) -> None:
        """The working set keeps the columns where ``keep`` is true."""
        ...

    def batch_accept(self, e: FloatArray, e_new: FloatArray) -> np.ndarray | None:
        """(M,) whether to keep each step (batched :meth:`IKMethod.accept`; rows × M).

        None: every step is kept.
        """
        ...

    def batch_state(self) -> FloatArray | None:
        """(M,) the state a per-target loop takes a start up with (LM's μ); None: none."""
        ...


class BatchDefaults:
    """The batched hooks (``batch_begin`` ... ``batch_state``) of a method without state."""

    def batch_begin(self, m: int) -> None:
        """Called before each batched start of ``m`` problems (no state to reset)."""

    def batch_select(self, keep: np.ndarray) -> None:
        """The working set keeps the columns where ``keep`` is true (no state to narrow)."""

    def batch_accept(self, e: FloatArray, e_new: FloatArray) -> np.ndarray | None:
        """Every step kept (None)."""
        return None

    def batch_state(self) -> FloatArray | None:
        """No state between iterations (None)."""
        return None


def always(options: Any) -> bool:
    """:attr:`MethodEntry.batched` of a method that batches with every option."""
    return True


def never(options: Any) -> bool:
    """:attr:`MethodEntry.batched` of a method that never batches."""
    return False


@dataclass(frozen=True)
class MethodEntry:
    """A method's registry entry, declared beside its implementation (``METHOD``).

    Attributes:
        name: Method name (``config.method``).
        options: Its options dataclass.
        make: ``make(options, model, loop) -> IKMethod`` (a new instance per solver).
        summary: One line for help texts.
        batched: ``batched(options)``: whether ``make`` gives a :class:`BatchStepper`
            for these options (tested against what ``make`` gives).
    """

    name: str
    options: type
    make: Callable[[Any, ChainModel, LoopOptions], IKMethod]
    summary: str
    batched: Callable[[Any], bool]
