r"""Every solver along a path, each step warm started from its own last success.

Step 0 starts from the stated start: ``fixed`` (the reports' fixed guess), a branch
label (that branch's exact q at step 0, which must be legal there) or a given q0.
Step :math:`k > 0` starts from the solver's result at the last step it solved (a
failed step is recorded, and the next one starts from the last success, or from the
start while there is none). Every step is verified like every other result
(:func:`~ikcompare.compare.verify.verify`: Pinocchio FK and the limits).

Per step: the status, the verdict, the error, the limit violation, the branch reached
(converged results), the **flip** flag (the branch changed between two successive
successes), the joint jump from the previous success
(:func:`~ikcompare.paths.exact_track.joint_jump`), q and the time of the call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import ChainModel
from ikcompare.models.tolerances import Tolerances
from ikcompare.paths.exact_track import joint_jump
from ikcompare.paths.geometry import PathError, SampledPath
from ikcompare.solvers.closed_form.solutions import Branches, Solutions
from ikcompare.solvers.solver_protocol import AnySolver


@dataclass(frozen=True)
class PathStep:
    """One solver's result at one step of a path (a ``path_steps`` row).

    Attributes:
        step, s: The step and its arc length [m].
        solver: The solver spec.
        status: The solver's status.
        success: Verified: FK error within the tolerance and within the limits.
        error: Verified task error [m, rad].
        violation: Largest limit violation [rad or m].
        branch: The branch reached ("" unless converged).
        flip: The branch differs from the one at the solver's previous success.
        jump: Joint jump from the previous success [rad or m] (None: failed, or the first).
        q: The result.
        time_us: Wall time of the call [µs].
    """

    step: int
    s: float
    solver: str
    status: str
    success: bool
    error: float
    violation: float
    branch: str
    flip: bool
    jump: float | None
    q: tuple[float, ...]
    time_us: float


def start_q(model: ChainModel, start: str | Sequence[float], sol0: Solutions) -> np.ndarray:
    """Step 0's initial guess: ``fixed``, a branch label legal at step 0, or a q0."""
    chain = model.chain
    if isinstance(start, str):
        if start == "fixed":
            return default_q0(chain)
        if isinstance(sol0, Branches):
            for b in sol0.branches:
                if b.label == start and b.within_limits:
                    return np.asarray(b.q, dtype=np.float64)
            legal = ", ".join(sol0.legal_labels) or "none"
            raise PathError(
                f"start {start!r}: not a legal branch at the path's first point "
                f"(legal there: {legal}); expected fixed, a legal branch or a q0"
            )
        raise PathError(f"start {start!r}: expected fixed or a q0 (a family has no labels)")
    q = np.asarray(start, dtype=np.float64)
    if q.shape != (chain.n,) or not np.all(np.isfinite(q)):
        raise PathError(f"start q0 {list(start)}: expected {chain.n} finite values")
    return q


def track(
    model: ChainModel,
    solver: AnySolver,
    path: SampledPath,
    sols: Sequence[Solutions],
    q_start: np.ndarray,
    tolerances: Tolerances,
) -> list[PathStep]:
    """``solver`` along ``path`` (see the module)."""
    chain = model.chain
    out: list[PathStep] = []
    q_from = q_start
    last_branch: str | None = None
    last_q: np.ndarray | None = None
    for k, (target, sol) in enumerate(zip(path.targets, sols, strict=True)):
        t = tuple(float(v) for v in target)
        res = solver.solve(t, q_from)
        v = verify(model, sol, res, t, q_from, tolerances)
        branch = v.branch or ""
        flip = jump = None
        if v.success:
            flip = last_branch is not None and branch != last_branch
            jump = joint_jump(chain, last_q, v.q) if last_q is not None else None
            last_branch, last_q, q_from = branch, v.q, v.q
        out.append(
            PathStep(
                k,
                float(path.s[k]),
                solver.spec,
                v.status,
                v.success,
                v.error,
                v.max_limit_violation,
                branch if v.converged else "",
                bool(flip),
                jump,
                tuple(float(x) for x in v.q),
                v.time_us,
            )
        )
    return out
