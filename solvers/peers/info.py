"""What ikcompare records about another IK library's adapter, and what an adapter returns.

An adapter runs a peer library on the chain's URDF (written by
:mod:`ikcompare.models.urdf_writer`), from ikcompare's initial guess, and
returns the library's answer as it is. ikcompare then judges it with its own
Pinocchio FK and limit check, like every other solver.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray


@dataclass(frozen=True)
class PeerOutcome:
    """One solve by a peer library.

    Attributes:
        q: The configuration it returned [rad] or [m].
        status: An ikcompare status (``converged``, ``max_iterations``, ``stalled``,
            ``qp_failed`` for an exception raised by the library's solver).
        claimed_success: The library's own success flag where it has one, else the
            adapter's stop test on the library's own FK.
        own_flag: The library's own success flag, or None if it has none.
        error: Position error [m] by the library's own FK.
        iterations: Iterations the library reports, or the adapter's loop steps.
        restarts: The library's own restarts (searches after the first).
        extras: Anything else worth keeping (the library's reason, an exception's type).
    """

    q: FloatArray
    status: str
    claimed_success: bool
    own_flag: bool | None
    error: float
    iterations: int
    restarts: int = 0
    extras: dict[str, object] = field(default_factory=dict)


class PeerCore(Protocol):
    """A peer library prepared on one chain."""

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """Solve ``target`` (x, y) [m] or (x, y, φ) [m, m, rad] from ``q0``."""
        ...


@dataclass(frozen=True)
class PeerSettings:
    """The settings ikcompare gives every adapter.

    Attributes:
        tol: Stop tolerance on the position error [m] (translated into each
            library's own criterion).
        max_iterations: Iteration cap of one search.
    """

    tol: float = 1e-6
    max_iterations: int = 100


#: :attr:`PeerInfo.timed` of an adapter whose loop drives the library (as a user calls it).
WHOLE_CALL = "the adapter's whole solve call (its loop is how the library is called)"
#: :attr:`PeerInfo.timed` of an adapter that times its library's one call alone.
LIBRARY_CALL = (
    "the library's call alone, timed inside the adapter (not ikcompare's input checks, "
    "conversions, seeding and result around it)"
)


@dataclass(frozen=True)
class PeerInfo:
    """An adapter and how it configures its library (documented in ``run.json``).

    Attributes:
        name: Name after ``peer:`` in a solver spec.
        library: What it runs (package and function).
        distribution: The pip distribution to install.
        module: The module whose presence means the library is installed.
        summary: One line for help texts and reports.
        limits: How the joint limits are given to the library.
        stop: The stop test, in the library's terms.
        iteration_cap: What caps the iterations.
        failure_signal: How the library says it failed.
        on_failure: What it returns on failure.
        differs: Where it is configured unlike its defaults or unlike ikcompare, and why.
        make: ``make(model, settings) -> PeerCore`` (imports the library).
        target_sizes: The target lengths the adapter takes: (2,) positions only, (3,)
            poses (x, y, φ) only, (2, 3) both.
        reproducible: Whether the same call returns the same q in every run (a library
            that races threads or stops on wall time does not: it is left out of the
            committed reports).
        timed: What its latency and time per solve cover: the library's own call where
            the adapter times it alone (its result's extra ``library_call_s``), else the
            adapter's whole ``solve`` call.
    """

    name: str
    library: str
    distribution: str
    module: str
    summary: str
    limits: str
    stop: str
    iteration_cap: str
    failure_signal: str
    on_failure: str
    differs: str
    make: Callable[[ChainModel, PeerSettings], PeerCore]
    target_sizes: tuple[int, ...] = (2,)
    reproducible: bool = True
    timed: str = WHOLE_CALL

    def to_dict(self) -> dict[str, Any]:
        """The adapter's documentation (``config.adapter`` in ``run.json``)."""
        return {
            "library": self.library,
            "distribution": self.distribution,
            "limits": self.limits,
            "stop": self.stop,
            "iteration_cap": self.iteration_cap,
            "failure_signal": self.failure_signal,
            "on_failure": self.on_failure,
            "differs": self.differs,
            "timed": self.timed,
        }
