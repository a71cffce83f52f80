r"""Options of the one iteration loop shared by every iterative IK method.

A *start* iterates from one initial guess until the task error
:math:`\|e\|_{task} \le` ``tol`` (converged), ``max_iterations`` steps were
taken, the error did not fall by a factor ``1 - stall_ratio`` over
``stall_window`` iterations (stalled), or ``time_limit_ms`` ran out. After a
failed start, up to ``restarts`` random restarts inside the limits follow,
while the ``budget`` of iterations over all starts lasts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.core.option_fields import validate

#: Sources of the solvers' kinematics.
KINEMATICS = ("planar", "pinocchio")
#: Largest number of random restarts accepted.
MAX_RESTARTS = 10_000
#: Largest number of limit crossings accepted.
MAX_CROSSINGS = 100
#: Largest iteration cap of one start, and of a budget.
MAX_ITERATIONS = 1_000_000
#: Largest number of iterations one solve may take over all its starts.
MAX_TOTAL_ITERATIONS = 10_000_000
#: Largest stop tolerance [m, rad]: its square (roboticstoolbox's ``tol = ½ tol²``) stays
#: finite, and a larger one accepts any configuration of a chain of at most 1e6 m.
TOL_MAX = 1e6


@dataclass(frozen=True)
class LoopOptions:
    r"""How a solver iterates, restarts and stops.

    Attributes:
        tol: Stop tolerance on the solver's own task error, position [m] and
            angle [rad]. It decides when the solver stops, never the verdict
            (:class:`~ikcompare.models.tolerances.Tolerances`).
        max_iterations: Iteration cap of one start.
        restarts: Random restarts (uniform inside the limits) after a failed start.
        crossings: Limit crossings per solve (:mod:`~ikcompare.solvers.core.crossing`):
            after a start of a limit-aware method that stalled or hit its cap with a
            revolute joint on a bound of a range narrower than 2π, the next start
            begins there with that joint on its other bound (0: none). They come
            before the random restarts and share the budget.
        budget: Iterations over all starts (0: ``max_iterations`` per start, no total).
        seed: Seed of the restart generator.
        stall_window: Iterations without a relative error decrease of
            ``stall_ratio`` after which a start is ``stalled`` (0: never).
        stall_ratio: See ``stall_window``.
        step_max: Largest joint step per iteration [rad] or [m] (inf: no bound).
        wrap_full_circle: Treat a revolute joint whose range spans 2π or more as a
            circle (wrapped into :math:`[l, l + 2\pi)`) instead of a box.
        time_limit_ms: Wall-time limit of one solve, all starts [ms] (0: none).
        trace: Record the task error after every iteration.
        kinematics: Where the solver's FK and Jacobian come from: ``planar``
            (the chain's planar form, derived from its Pinocchio model and
            checked against it; the batched engine's) or ``pinocchio``
            (Pinocchio's FK and frame Jacobian on every iteration, per target
            only). The verdict always uses Pinocchio.
    """

    tol: float = field(default=1e-6, metadata={"positive": True, "max": TOL_MAX})
    max_iterations: int = field(default=100, metadata={"min": 1, "max": MAX_ITERATIONS})
    restarts: int = field(default=0, metadata={"max": MAX_RESTARTS})
    crossings: int = field(default=3, metadata={"max": MAX_CROSSINGS})
    budget: int = field(default=0, metadata={"max": MAX_ITERATIONS})
    seed: int = field(default=0, metadata={"max": 2**63 - 1})
    stall_window: int = field(default=10, metadata={"max": MAX_ITERATIONS})
    stall_ratio: float = field(default=1e-3, metadata={"min": 0.0, "inf": False})
    step_max: float = field(default=math.inf, metadata={"positive": True})
    wrap_full_circle: bool = True
    time_limit_ms: float = field(default=0.0, metadata={"min": 0.0, "inf": False})
    trace: bool = False
    kinematics: str = field(default="planar", metadata={"choices": KINEMATICS})

    def __post_init__(self) -> None:
        """Validate every field and the solve's total iterations; :class:`SolverError`."""
        validate(self, "loop options")
        starts = self.restarts + self.crossings + 1
        total = self.budget or starts * self.max_iterations
        if total > MAX_TOTAL_ITERATIONS:
            raise SolverError(
                f"loop options: (restarts + crossings + 1) × max_iterations = {starts} × "
                f"{self.max_iterations} = {total} iterations per solve; expected at most "
                f"{MAX_TOTAL_ITERATIONS} (set a budget, or fewer restarts or iterations)",
                value=total,
            )
