"""What every solver offers, the iterative one and a peer library alike (a Protocol).

:class:`~ikcompare.solvers.solver.Solver` (an iterative method under the loop) and
:class:`~ikcompare.solvers.peers.solver.PeerSolver` (another IK library) both implement
it, without inheritance; :func:`~ikcompare.solvers.solver.make_solver` returns one of
them, and the application uses nothing else.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from ikcompare.solvers.batch.result import BatchResult
from ikcompare.solvers.core.result import FloatArray, IKResult

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


@runtime_checkable
class AnySolver(Protocol):
    """A solver prepared on one model.

    Attributes:
        model: The built chain model.
        config: The resolved config (``SolverConfig`` or ``PeerConfig``), with ``to_dict``.
        target_sizes: The target lengths it takes: (2,) positions, (2, 3) also poses.
    """

    model: ChainModel
    config: Any
    target_sizes: tuple[int, ...]

    @property
    def spec(self) -> str:
        """The spec string as given."""
        ...

    @property
    def batch_reason(self) -> str:
        """Why it cannot run batched, or "" when it can."""
        ...

    def solve(self, target: Sequence[float], q0: Sequence[float] | FloatArray) -> IKResult:
        """One target [m, rad] from ``q0``; non-convergence is a status."""
        ...

    def solve_batch(
        self,
        targets: Sequence[Sequence[float]] | FloatArray,
        q0: Sequence[Sequence[float]] | FloatArray,
        mode: str = "auto",
    ) -> BatchResult:
        """N targets, each from its own guess."""
        ...
