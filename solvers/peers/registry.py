"""The registry of other IK libraries' adapters, named ``peer:NAME`` in solver specs.

Each adapter (``peer_<library>.py``) runs its library on the chain's URDF from
ikcompare's initial guess; :class:`~ikcompare.solvers.peers.solver.PeerSolver`
wraps it in the solver interface, and ikcompare verifies its answers like any
other. The libraries are optional (``pip install 'ikcompare[peers]'``).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from collections.abc import Sequence

from ikcompare.models.exceptions import PeerNotInstalledError
from ikcompare.solvers.peers import (
    ikpy_adapter,
    mink_adapter,
    pink_adapter,
    rtb_adapter,
    trac_ik_adapter,
)
from ikcompare.solvers.peers.info import PeerInfo

#: Prefix of a peer's solver spec.
PREFIX = "peer:"
#: How to install every peer library.
INSTALL = "pip install 'ikcompare[peers]'"

PEERS: dict[str, PeerInfo] = {
    info.name: info
    for info in (
        pink_adapter.INFO,
        mink_adapter.INFO,
        ikpy_adapter.INFO,
        rtb_adapter.INFO,
        rtb_adapter.INFO_RESTARTS,
        trac_ik_adapter.INFO,
        trac_ik_adapter.INFO_DISTANCE,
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
    return f"{PREFIX}{info.name} needs {info.distribution}, which is not installed: {INSTALL}"


def version(info: PeerInfo) -> str:
    """The installed version of ``info``'s distribution, or "" if it is not installed."""
    try:
        return importlib.metadata.version(info.distribution)
    except importlib.metadata.PackageNotFoundError:
        return ""


def check_installed(specs: Sequence[str]) -> None:
    """Refuse (:class:`PeerNotInstalledError`, with the install command) a named peer not installed.

    A peer the user names is bad input when its library is missing, in every command,
    before any work; only lists the tool makes itself (``bench``'s default solvers) leave
    missing peers out, with one line each.
    """
    from ikcompare.solvers.core.spec import parse_spec

    for spec in specs:
        name = parse_spec(spec).name
        info = PEERS.get(name[len(PREFIX) :]) if is_peer(name) else None
        why = missing(info) if info is not None else ""
        if why:
            raise PeerNotInstalledError(why, value=spec)


def installed_peers() -> tuple[list[str], list[str]]:
    """``(peer specs installed, one line per peer that is not)``, reproducible peers only.

    These are the lists the tool makes itself (the committed reports, ``bench``).
    """
    specs, lines = [], []
    for info in PEERS.values():
        if not info.reproducible:  # committed rows repeat bit for bit: name it to run it
            continue
        why = missing(info)
        if why:
            lines.append(why)
        else:
            specs.append(PREFIX + info.name)
    return specs, lines
