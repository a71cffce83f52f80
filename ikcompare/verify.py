"""Independent verification of numerical results against Pinocchio FK and the closed form.

DESIGN.md definitions: ``converged`` = verified task error ≤ tol (1e-6 m,
1e-6 rad); ``within_limits`` = every joint inside its limits by ≤ 1e-9;
``success`` = both. ``branch`` = the closed-form branch nearest the result,
revolute joints compared modulo 2π (only for converged results). A claimed
success that FK does not confirm is a *false success*.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers.angles import angle_distance
from ikcompare.solvers.branches import Branches
from ikcompare.solvers.closed_form import fk_error
from ikcompare.solvers.ik_result import FloatArray, IKResult, limit_violation

TOL = 1e-6
LIMIT_TOL = 1e-9
#: Slack [rad] when placing a numerical result's φ on a legal family interval: a
#: result verified to 1e-6 m sits within about that of the exact interval ends.
FAMILY_TOL = 1e-5


@dataclass(frozen=True)
class Verified:
    """One numerical result, verified.

    Attributes:
        solver: Solver name.
        q0: Initial guess.
        q: Result configuration.
        status: The solver's status.
        claimed_success: The solver's own claim.
        converged: Verified task error ≤ tol.
        within_limits: Every joint within its limits by ≤ 1e-9.
        success: ``converged and within_limits``.
        error: Verified task error, max(position [m], angle [rad]).
        max_limit_violation: Largest limit violation [rad] or [m].
        iterations: Iterations used.
        time_us: Wall time [µs].
        restarts: Random restarts used.
        branch: Nearest closed-form branch label (converged results only).
        branch_distance: Joint-space distance to that branch [rad].
        phi: End-effector angle of the result [rad] (from FK).
        on_legal_family: RRR position targets: whether (elbow, φ) lies on a legal interval.
    """

    solver: str
    q0: FloatArray
    q: FloatArray
    status: str
    claimed_success: bool
    converged: bool
    within_limits: bool
    success: bool
    error: float
    max_limit_violation: float
    iterations: int
    time_us: float
    restarts: int
    branch: str | None
    branch_distance: float
    phi: float
    on_legal_family: bool | None = None

    @property
    def false_success(self) -> bool:
        """The solver claimed success that verification does not confirm."""
        return bool(self.claimed_success) and not self.success

    def to_dict(self) -> dict[str, object]:
        """JSON-ready entry of ``results`` in ``solve --json``."""
        out: dict[str, object] = {
            "solver": self.solver,
            "q0": [float(v) for v in self.q0],
            "status": self.status,
            "claimed_success": bool(self.claimed_success),
            "success": self.success,
            "q": [float(v) for v in self.q],
            "error": self.error,
            "within_limits": self.within_limits,
            "max_limit_violation": self.max_limit_violation,
            "iterations": self.iterations,
            "time_us": round(self.time_us, 1),
            "restarts": self.restarts,
            "branch": self.branch,
        }
        if self.on_legal_family is not None:
            out["phi"] = self.phi
            out["on_legal_family"] = self.on_legal_family
        return out


def joint_distance(chain: Chain, a: FloatArray, b: FloatArray) -> float:
    """Euclidean joint distance, revolute joints compared modulo 2π."""
    total = 0.0
    for i, rev in enumerate(chain.revolute):
        d = angle_distance(float(a[i]), float(b[i])) if rev else abs(float(a[i]) - float(b[i]))
        total += d * d
    return math.sqrt(total)


def elbow_label(chain: Chain, q: FloatArray) -> str:
    """Elbow label of ``q`` from the sign of sin θ2 (standard coordinates)."""
    theta = chain.plane.to_standard(np.asarray(q, dtype=np.float64), chain.revolute)
    s = math.sin(float(theta[1]))
    if abs(s) < 1e-9:
        return "straight" if math.cos(float(theta[1])) > 0 else "folded"
    return "elbow_down" if s > 0 else "elbow_up"


def nearest_branch(chain: Chain, branches: Branches, q: FloatArray) -> tuple[str | None, float]:
    """Label of and distance to the nearest closed-form branch (None if there is none)."""
    if branches.family is not None:
        return elbow_label(chain, q), 0.0
    best: tuple[str | None, float] = (None, math.inf)
    for b in branches.branches:
        d = joint_distance(chain, q, b.q)
        if d < best[1]:
            best = (b.label, d)
    return best


def verify(
    model: ChainModel,
    branches: Branches,
    result: IKResult,
    target: Sequence[float],
    q0: FloatArray,
    tol: float = TOL,
) -> Verified:
    """Verify ``result`` with Pinocchio FK and match it to the closed form."""
    chain = model.chain
    q = np.asarray(result.q, dtype=np.float64)
    err = fk_error(model, q, target)
    viol = limit_violation(q, chain.lower, chain.upper)
    converged = bool(err <= tol)
    within = bool(viol <= LIMIT_TOL)
    label, dist = nearest_branch(chain, branches, q) if converged else (None, math.nan)
    phi = model.fk(q)[2]
    on_legal = None
    if branches.family is not None:
        on_legal = False
        if converged and label is not None:
            for fam in branches.family:
                if fam.elbow == label and fam.contains(phi, tol=FAMILY_TOL):
                    on_legal = True
    return Verified(
        solver=result.solver,
        q0=np.asarray(q0, dtype=np.float64),
        q=q,
        status=result.status,
        claimed_success=bool(result.claimed_success),
        converged=converged,
        within_limits=within,
        success=converged and within,
        error=float(err),
        max_limit_violation=viol,
        iterations=result.iterations,
        time_us=result.time_s * 1e6,
        restarts=result.restarts,
        branch=label,
        branch_distance=float(dist),
        phi=float(phi),
        on_legal_family=on_legal,
    )


def default_q0(chain: Chain) -> FloatArray:
    """The fixed initial guess: zero, clipped into the limits."""
    return np.minimum(np.maximum(np.zeros(chain.n), chain.lower), chain.upper)
