"""One Solver protocol, implemented by the iterative solver and the peer solver alike."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ikcompare.models import load_chain
from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.config.resolve import SolverConfig, resolve
from ikcompare.solvers.peers.config import PeerConfig
from ikcompare.solvers.peers.registry import PEERS, PREFIX, missing
from ikcompare.solvers.peers.solver import PeerSolver
from ikcompare.solvers.solver import Solver, make_solver
from ikcompare.solvers.solver_protocol import AnySolver

MODEL = load_chain("rr_limited").build()
INSTALLED = [
    PREFIX + name for name, info in PEERS.items() if not missing(info) and 2 in info.target_sizes
]  # on this RR chain: the peers that take position targets


@pytest.mark.parametrize("spec", ["dls", "qp", "lsq", "lm", *INSTALLED])
def test_every_solver_implements_the_protocol(spec: str) -> None:
    solver = make_solver(MODEL, spec)
    assert isinstance(solver, AnySolver)
    assert solver.spec == spec and solver.target_sizes == (2,)
    batch = solver.solve_batch(np.array([[1.2, 0.4], [0.9, -0.6]]), np.array([0.0, 1.0]))
    one = solver.solve((1.2, 0.4), np.array([0.0, 1.0]))
    assert batch.status[0] == one.status and len(batch) == 2
    assert solver.config.to_dict()["preset"]


def test_configs_are_a_union_without_optional_fields() -> None:
    assert isinstance(resolve("dls"), SolverConfig)
    peer = resolve("peer:pink")
    assert isinstance(peer, PeerConfig) and not isinstance(peer, SolverConfig)
    fields = {f.name: f for f in dataclasses.fields(PeerConfig)}
    assert all(f.default is dataclasses.MISSING for f in fields.values())  # info is required
    assert not issubclass(PeerSolver, Solver)


def test_a_peer_refuses_the_batched_mode_and_a_wrong_config() -> None:
    if not INSTALLED:
        pytest.fail("the peers extra is part of the test environment (./run installs it)")
    solver = make_solver(MODEL, INSTALLED[0])
    with pytest.raises(SolverError, match="cannot run batched"):
        solver.solve_batch(np.array([[1.2, 0.4]]), np.zeros(2), mode="batch")
    with pytest.raises(SolverError, match="expected a PeerConfig"):
        PeerSolver(MODEL, resolve("dls"))  # type: ignore[arg-type]
