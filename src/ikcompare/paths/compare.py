"""One path, every solver: the exact track, each solver's steps and its summary (``path``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

from ikcompare.models import Chain
from ikcompare.models.exceptions import ChainError
from ikcompare.models.tolerances import Tolerances
from ikcompare.paths.exact_track import exact_track, solutions_along
from ikcompare.paths.geometry import PathSpec, sample
from ikcompare.paths.summary import JUMP, solver_summary
from ikcompare.paths.tracking import start_q, track
from ikcompare.solvers.peers.registry import check_installed
from ikcompare.solvers.solver import make_solver


def compare_path(
    chain: Chain,
    spec: PathSpec,
    solvers: Sequence[str],
    start: str | Sequence[float] = "fixed",
    pose: bool = False,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    jump_threshold: float = JUMP,
) -> dict[str, Any]:
    """The ``path --json`` document: the path, the exact track, per solver steps and summary."""
    if pose and chain.topology != "RRR":
        raise ChainError(
            f"pose targets (x, y, phi) need an RRR chain; {chain.name!r} is {chain.topology}",
            value=chain.topology,
        )
    check_installed(list(solvers))
    tol = tolerances or Tolerances()
    model = chain.build()
    path = sample(spec, chain.reach, pose)
    sols = solutions_along(model, path.targets)
    q0 = start_q(model, start, sols[0])  # a label must be legal at step 0
    label = start if isinstance(start, str) and start != "fixed" else ""
    exact = exact_track(chain, sols, label)
    built = [make_solver(model, s, common) for s in solvers]
    per = [track(model, solver, path, sols, q0, tol) for solver in built]
    unreachable = [k for k, labels in enumerate(exact.legal) if not labels]
    return {
        "chain": chain.name,
        "path": {
            "kind": spec.kind,
            "name": spec.name,
            "steps": len(path.s),
            "length": path.length,
            "pose": pose,
            "start": start if isinstance(start, str) else [float(v) for v in start],
            "q_start": [float(v) for v in q0],
        },
        "exact": {
            "family": exact.family,
            "switches": exact.switches,
            "windows_s": [[float(path.s[a]), float(path.s[b + 1])] for a, b in exact.windows],
            "max_jump": None if exact.family else exact.max_jump,
            "travel": None if exact.family else exact.travel,
            "steps_without_legal_branch": [] if exact.family else unreachable,
            "track": exact.track,
        },
        "jump_threshold": jump_threshold,
        "solvers": [solver_summary(steps, exact, jump_threshold) for steps in per],
        "steps": [asdict(st) for steps in per for st in steps],
    }
