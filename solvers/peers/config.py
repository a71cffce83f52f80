"""A peer library's config: the adapter and the options a ``peer:NAME[...]`` spec takes.

The keys a peer spec accepts are ``tol`` [m] and ``max_iterations``, translated into
each library's own terms (:class:`~ikcompare.solvers.peers.info.PeerSettings`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ikcompare.models.exceptions import SolverError, UnknownSolverError
from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.option_fields import check_value, parse_value, to_json_value
from ikcompare.solvers.core.spec import parse_spec
from ikcompare.solvers.peers.info import PeerInfo, PeerSettings
from ikcompare.solvers.peers.registry import PEERS, PREFIX, peer_names, version

#: The options a peer spec accepts (LoopOptions' fields of the same name).
PEER_KEYS = ("tol", "max_iterations")


@dataclass(frozen=True)
class PeerConfig:
    """A peer's config: the adapter, its settings and the loop options it takes.

    Attributes:
        spec: The spec string as given.
        preset: ``peer:NAME``.
        method: ``peer``.
        options: The settings translated into the library's terms.
        loop: The loop options (``tol`` and ``max_iterations`` apply).
        info: The adapter.
    """

    spec: str
    preset: str
    method: str
    options: PeerSettings
    loop: LoopOptions
    info: PeerInfo

    @property
    def summary(self) -> str:
        """The adapter's one-line description, with the spec's own keys."""
        keys = parse_spec(self.spec).keys
        text = self.info.summary
        return text + (" — " + ", ".join(f"{k}={v}" for k, v in keys) if keys else "")

    def to_dict(self) -> dict[str, Any]:
        """``preset``, ``method`` (``peer``), ``options``, ``loop``, ``adapter``, ``version``."""
        loop = {k: to_json_value(v) for k, v in dataclasses.asdict(self.loop).items()}
        return {
            "preset": self.preset,
            "method": "peer",
            "options": {k: to_json_value(v) for k, v in dataclasses.asdict(self.options).items()},
            "loop": loop,
            "adapter": self.info.to_dict(),
            "version": version(self.info),
        }

    @property
    def baseline(self) -> str:
        """A peer library is a candidate, never a baseline."""
        return ""

    @property
    def batch_reason(self) -> str:
        """Why this solver cannot run batched: a peer solves one target at a time."""
        return "a peer library solves one target at a time"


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
