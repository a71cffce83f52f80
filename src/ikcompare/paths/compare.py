"""One path, every solver: the exact track, each solver's steps and its summary (``path``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

from ikcompare.models import Chain
from ikcompare.models.exceptions import ChainError
from ikcompare.models.tolerances import Tolerances
from ikcompare.paths.exact_track import PHI_STEP, exact_track, solutions_along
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
    built, skipped = [], []
    for s in solvers:
        solver = make_solver(model, s, common)
        if path.targets.shape[1] not in solver.target_sizes:  # a position-only peer, a pose
            why = (
                "takes position targets (x, y) only, and the path's targets are poses"
                if pose
                else "takes pose targets (x, y, phi) only, and the path's targets are positions"
            )
            skipped.append({"solver": s, "why": why})
            continue
        built.append(solver)
    per = [track(model, solver, path, sols, q0, tol) for solver in built]
    unreachable = [k for k, labels in enumerate(exact.legal) if not labels]
    labels = sorted({b.label for sol in sols for b in getattr(sol, "branches", ())})
    branches = {lab: [_legal_q(sol, lab) for sol in sols] for lab in labels}
    branches = {lab: qs for lab, qs in branches.items() if any(q is not None for q in qs)}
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
            "phi_step": PHI_STEP if exact.family else None,
            "max_jump": exact.max_jump,
            "travel": exact.travel,
            "least_travel": exact.least_travel,
            "steps_without_legal_branch": unreachable,
            "track": exact.track,
            "q": [None if q is None else [float(v) for v in q] for q in exact.q],
        },
        "reach": chain.reach,
        "s": [float(v) for v in path.s],
        "targets": [[float(v) for v in t] for t in path.targets],
        "branches": branches,
        "jump_threshold": jump_threshold,
        "skipped": skipped,
        "solvers": [solver_summary(steps, exact, jump_threshold) for steps in per],
        "steps": [asdict(st) for steps in per for st in steps],
    }


def _legal_q(sol: Any, label: str) -> list[float] | None:
    for b in getattr(sol, "branches", ()):
        if b.label == label and b.within_limits:
            return [float(v) for v in b.q]
    return None
