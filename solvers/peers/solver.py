"""A peer library behind the solver interface: the same calls, results and verdict.

``make_solver(model, "peer:pink")`` gives a :class:`PeerSolver`: ``solve`` runs
the library once and returns an :class:`IKResult` (its q as returned, a status,
its claim, the limit violation of that q); ``solve_batch`` solves target by
target. Only position targets (its config: :mod:`peer_config`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.exceptions import PeerNotInstalledError, SolverError
from ikcompare.solvers.batch.result import BatchResult, batch_inputs, solve_each
from ikcompare.solvers.core.result import FloatArray, IKResult, call_time_s, limit_violation
from ikcompare.solvers.core.targets import (
    angle_in_range,
    check_q0,
    check_target,
    plain_values,
    target_sizes,
)
from ikcompare.solvers.peers.config import PEER_KEYS, PeerConfig, resolve_peer
from ikcompare.solvers.peers.info import PeerCore
from ikcompare.solvers.peers.registry import missing

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

__all__ = ["PEER_KEYS", "PeerConfig", "PeerNotInstalledError", "PeerSolver", "resolve_peer"]


class PeerSolver:
    """A peer library prepared on one model (built once, reused for every solve).

    It implements the :class:`~ikcompare.solvers.solver_protocol.Solver` protocol, as
    the iterative solver does: ``solve``, ``solve_batch`` (target by target),
    ``spec``, ``config``, ``model``, ``target_sizes`` and ``batch_reason``.
    """

    def __init__(self, model: ChainModel, config: PeerConfig) -> None:
        """Import the library and prepare it on ``model``'s chain."""
        from ikcompare.models import ChainModel

        if not isinstance(model, ChainModel):
            raise SolverError(
                f"model = {type(model).__name__}: expected a ChainModel (chain.build())"
            )
        if not isinstance(config, PeerConfig):
            raise SolverError(f"config = {config!r}: expected a PeerConfig (resolve_peer)")
        why = missing(config.info)
        if why:
            raise PeerNotInstalledError(why, value=config.spec)
        self.model = model
        self.config = config
        chain_sizes = target_sizes(model.chain.topology)  # a pose needs an RRR chain
        self.target_sizes = tuple(k for k in config.info.target_sizes if k in chain_sizes)
        self.core: PeerCore = config.info.make(model, config.options)

    @property
    def spec(self) -> str:
        """The spec string as given."""
        return self.config.spec

    @property
    def batch_reason(self) -> str:
        """Peers solve one target at a time."""
        return self.config.batch_reason

    def solve_batch(
        self,
        targets: Sequence[Sequence[float]] | FloatArray,
        q0: Sequence[Sequence[float]] | FloatArray,
        mode: str = "auto",
    ) -> BatchResult:
        """Solve N targets one after another (``mode="batch"`` is refused)."""
        t, q = batch_inputs(self.model, self.target_sizes, targets, q0, mode)
        if mode == "batch":
            raise SolverError(f"solver {self.spec!r} cannot run batched: {self.batch_reason}")
        return solve_each(self, t, q)

    def solve(self, target: Sequence[float], q0: Sequence[float] | FloatArray) -> IKResult:
        """Run the library once for ``target`` (a position, or a pose where it takes one)."""
        t, q = self._inputs(target, q0)
        start = time.perf_counter()
        out = self.core.solve(t, q)
        elapsed = time.perf_counter() - start
        viol = limit_violation(out.q, self.model.lower, self.model.upper)
        extras: dict[str, object] = {"own_flag": out.own_flag, **out.extras}
        return IKResult(
            solver=self.spec,
            q=out.q,
            status=out.status,
            claimed_success=out.claimed_success,
            error=out.error,
            iterations=out.iterations,
            time_s=call_time_s(out.extras, elapsed),
            max_limit_violation=viol,
            restarts=out.restarts,
            extras=extras,
        )

    def _inputs(
        self, target: Sequence[float], q0: Sequence[float] | FloatArray
    ) -> tuple[tuple[float, ...], FloatArray]:
        """The checked target (floats) and q0 (a float64 array).

        Plain finite numbers of the right lengths pass at once (as the solvers' kernels
        take them, so a peer's latency does not carry ikcompare's slower checks);
        anything else gets the full validation and its error message.
        """
        t, q = plain_values(target), plain_values(q0)
        if (
            t is not None
            and q is not None
            and len(t) in self.target_sizes
            and len(q) == self.model.nq
            and math.isfinite(sum(t) + sum(q))
            and angle_in_range(t)
        ):
            return tuple(float(v) for v in t), np.array(q, dtype=np.float64)
        checked = check_target(target)
        if len(checked) not in self.target_sizes:
            kind = {(2,): "position targets (x, y) only", (3,): "pose targets (x, y, phi) only"}
            what = kind.get(self.target_sizes, "no target of this chain")
            raise SolverError(
                f"target {list(checked)}: {self.spec} takes {what} here", value=checked
            )
        return checked, check_q0(q0, self.model.nq, self.model.chain.name)
