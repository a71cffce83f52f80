"""A prepared solver: a resolved config on a built model, ready for many solves.

.. code-block:: python

    model = load_chain("rr_limited").build()
    solver = make_solver(model, "qp[backend=daqp]")
    for target, q0 in work:
        result = solver.solve(target, q0)

A :class:`Solver` resolves its config once and owns its method's warm state
(an OSQP problem kept set up, for instance); one solver is one sequence of
solves. :func:`run_solver` is the one-call form: it keeps one solver per
(spec, options) on the model, so a loop of calls takes the same fast path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ikcompare.solvers.ik_loop import run
from ikcompare.solvers.ik_problem import IKProblem, JointBox
from ikcompare.solvers.ik_result import FloatArray, IKResult
from ikcompare.solvers.methods import METHODS
from ikcompare.solvers.solver_config import SolverConfig, resolve

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

#: Largest number of solvers :func:`run_solver` keeps per model.
_CACHE_SIZE = 64


class Solver:
    """A numerical IK solver prepared on one model.

    Attributes:
        model: The built chain model.
        config: The resolved config.
    """

    def __init__(self, model: ChainModel, config: SolverConfig) -> None:
        """Prepare ``config`` on ``model`` (limits, the method and its backend)."""
        from ikcompare.models import ChainModel

        if not isinstance(model, ChainModel):
            from ikcompare.models.exceptions import SolverError

            raise SolverError(
                f"model = {type(model).__name__}: expected a ChainModel (chain.build())"
            )
        self.model = model
        self.config = config
        self.method = METHODS[config.method].make(config.options, model, config.loop)
        self._limits = JointBox(model, config.loop.wrap_full_circle)

    @property
    def spec(self) -> str:
        """The spec string as given."""
        return self.config.spec

    def solve(self, target: Sequence[float], q0: Sequence[float] | FloatArray) -> IKResult:
        """Solve IK for ``target`` from ``q0``.

        Args:
            target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
            q0: Initial guess [rad] or [m], one value per joint.

        Returns:
            The solver's own result; non-convergence is a status, not an exception.

        Raises:
            TargetError, SolverError: the target or ``q0`` is malformed.
        """
        problem = IKProblem(self.model, self._limits, target, q0)
        return run(problem, self.method, self.config.loop, self.config.spec)


def make_solver(model: ChainModel, spec: str, common: Mapping[str, Any] | None = None) -> Solver:
    """A solver for ``spec`` (``NAME[key=value,...]``) with ``common`` options on ``model``."""
    return Solver(model, resolve(spec, common))


def run_solver(
    spec: str,
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: Mapping[str, Any] | None = None,
) -> IKResult:
    """Solve once with ``spec``; repeated calls reuse one prepared solver per model."""
    key = (spec, tuple(sorted((options or {}).items())))
    cache = model.solver_cache
    solver = cache.get(key)
    if solver is None:
        solver = make_solver(model, spec, options)
        if len(cache) >= _CACHE_SIZE:
            cache.pop(next(iter(cache)))
        cache[key] = solver
    assert isinstance(solver, Solver)
    return solver.solve(target, q0)
