"""The registry of other IK libraries' adapters, named ``peer:NAME`` in solver specs.

Each adapter (``peer_<library>.py``) runs its library on the chain's URDF from
ikcompare's initial guess; :class:`~ikcompare.solvers.peer_solver.PeerSolver`
wraps it in the solver interface, and ikcompare verifies its answers like any
other. The libraries are optional (``pip install 'ikcompare[peers]'``).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util

from ikcompare.solvers import peer_ikpy, peer_mink, peer_pink, peer_rtb
from ikcompare.solvers.peer_info import PeerInfo

#: Prefix of a peer's solver spec.
PREFIX = "peer:"
#: How to install every peer library.
INSTALL = "pip install 'ikcompare[peers]'"

PEERS: dict[str, PeerInfo] = {
    info.name: info
    for info in (
        peer_pink.INFO,
        peer_mink.INFO,
        peer_ikpy.INFO,
        peer_rtb.INFO,
        peer_rtb.INFO_RESTARTS,
    )
}


def is_peer(name: str) -> bool:
    """Whether a solver name (before any ``[...]``) names a peer library."""
    return name.startswith(PREFIX)


def peer_names() -> list[str]:
    """Every peer's solver name (``peer:NAME``)."""
    return [PREFIX + n for n in PEERS]


def missing(info: PeerInfo) -> str:
    """One line saying how to install ``info``'s library, or "" when it is installed."""
    if importlib.util.find_spec(info.module) is not None:
        return ""
    return (
        f"{PREFIX}{info.name} needs {info.distribution}, which is not installed: "
        f"{INSTALL} (skipped)"
    )


def version(info: PeerInfo) -> str:
    """The installed version of ``info``'s distribution, or "" if it is not installed."""
    try:
        return importlib.metadata.version(info.distribution)
    except importlib.metadata.PackageNotFoundError:
        return ""
