"""A peer library behind the solver interface: the same calls, results and verdict.

``make_solver(model, "peer:pink")`` gives a :class:`PeerSolver`: ``solve`` runs
the library once and returns an :class:`IKResult` (its q as returned, a status,
its claim, the limit violation of that q); ``solve_batch`` solves target by
target. Only position targets; the keys a peer spec accepts are ``tol`` [m]
and ``max_iterations`` (translated into each library's own terms).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ikcompare.models.exceptions import PeerNotInstalledError, SolverError, UnknownSolverError
from ikcompare.solvers.ik_result import FloatArray, IKResult, limit_violation
from ikcompare.solvers.loop_options import LoopOptions
from ikcompare.solvers.option_fields import check_value, parse_value, to_json_value
from ikcompare.solvers.peer_info import PeerCore, PeerInfo, PeerSettings
from ikcompare.solvers.peers import PEERS, PREFIX, missing, peer_names, version
from ikcompare.solvers.solver import Solver
from ikcompare.solvers.solver_config import SolverConfig
from ikcompare.solvers.solver_spec import parse_spec
from ikcompare.solvers.targets import check_q0, check_target

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

#: The options a peer spec accepts (LoopOptions' fields of the same name).
PEER_KEYS = ("tol", "max_iterations")


@dataclass(frozen=True)
class PeerConfig(SolverConfig):
    """A peer's config: the adapter, its settings and the library's version."""

    info: PeerInfo | None = None

    @property
    def summary(self) -> str:
        """The adapter's one-line description, with the spec's own keys."""
        assert self.info is not None
        keys = parse_spec(self.spec).keys
        text = self.info.summary
        return text + (" — " + ", ".join(f"{k}={v}" for k, v in keys) if keys else "")

    def to_dict(self) -> dict[str, Any]:
        """``preset``, ``method`` (``peer``), ``options``, ``loop``, ``adapter``, ``version``."""
        assert self.info is not None
        loop = {k: to_json_value(v) for k, v in dataclasses.asdict(self.loop).items()}
        return {
            "preset": self.preset,
            "method": "peer",
            "options": {k: to_json_value(v) for k, v in dataclasses.asdict(self.options).items()},
            "loop": loop,
            "adapter": self.info.to_dict(),
            "version": version(self.info),
        }


def resolve_peer(spec: str, common: Mapping[str, Any] | None = None) -> PeerConfig:
    """The config of a ``peer:NAME[tol=...,max_iterations=...]`` spec."""
    parsed = parse_spec(spec)
    name = parsed.name[len(PREFIX) :]
    if name not in PEERS:
        raise UnknownSolverError(parsed.name, peer_names(), kind="peer library")
    where = f"solver {parsed.text!r}"
    values: dict[str, Any] = {}
    for key, value in (common or {}).items():
        if key in PEER_KEYS:
            check_value(LoopOptions, key, value, f"option {key}")
            values[key] = value
    for key, text in parsed.keys:
        if key not in PEER_KEYS:
            raise SolverError(
                f"{where}: unknown option {key!r}; a peer takes {', '.join(PEER_KEYS)}",
                value=key,
            )
        values[key] = parse_value(LoopOptions, key, text, where)
    loop = LoopOptions(**values)
    settings = PeerSettings(tol=loop.tol, max_iterations=loop.max_iterations)
    return PeerConfig(parsed.text, parsed.name, "peer", settings, loop, PEERS[name])


class PeerSolver(Solver):
    """A peer library prepared on one model (built once, reused for every solve)."""

    def __init__(self, model: ChainModel, config: SolverConfig) -> None:
        """Import the library and prepare it on ``model``'s chain."""
        from ikcompare.models import ChainModel

        if not isinstance(model, ChainModel):
            raise SolverError(
                f"model = {type(model).__name__}: expected a ChainModel (chain.build())"
            )
        assert isinstance(config, PeerConfig) and config.info is not None
        why = missing(config.info)
        if why:
            raise PeerNotInstalledError(why, value=config.spec)
        self.model = model
        self.config = config
        self._sizes = config.info.target_sizes
        self.core: PeerCore = config.info.make(model, config.options)

    @property
    def batch_reason(self) -> str:
        """Peers solve one target at a time."""
        return "a peer library solves one target at a time"

    def solve(self, target: Sequence[float], q0: Sequence[float] | FloatArray) -> IKResult:
        """Run the library once for the position ``target`` from ``q0``."""
        t = check_target(target)
        if len(t) != 2:
            raise SolverError(
                f"target {list(t)}: {self.spec} takes position targets (x, y) only", value=t
            )
        q = check_q0(q0, self.model.nq, self.model.chain.name)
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
            time_s=elapsed,
            max_limit_violation=viol,
            restarts=out.restarts,
            extras=extras,
        )
