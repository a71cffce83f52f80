r"""Independent verification of numerical results against Pinocchio FK and the closed form.

Definitions (``docs/DEFINITIONS.md``): ``converged`` = verified task error ≤ the
success tolerance (default 1e-6 m, 1e-6 rad); ``within_limits`` = every joint
inside its limits by ≤ the limit tolerance (1e-9), a full-circle joint (a
revolute range of 2π or more) judged modulo 2π: its angle is first normalised
into :math:`[l, l + 2\pi)`, the same pose, and reported so; ``success`` = both.
``branch`` = the closed-form branch nearest the result, revolute joints compared
modulo 2π (converged results only). A claimed success that FK does not confirm
is a *false success*. The solver's stop tolerance plays no part here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ikcompare.models import Chain, ChainModel
from ikcompare.models.tolerances import FAMILY_TOL, Tolerances
from ikcompare.results.table import column_array
from ikcompare.solvers.batch.result import BatchResult, gather, limit_violations
from ikcompare.solvers.closed_form.solutions import Family, Solutions
from ikcompare.solvers.core.result import FloatArray, IKResult
from ikcompare.solvers.core.task_space import TASK_SPACES, task_space_of


@dataclass(frozen=True)
class Verified:
    """One numerical result, verified.

    Attributes:
        solver: The solver spec as given.
        q0: Initial guess.
        q: Result configuration.
        status: The solver's status.
        claimed_success: The solver's own claim.
        converged: Verified task error ≤ the success tolerance.
        within_limits: Every joint within its limits (limit tolerance).
        success: ``converged and within_limits``.
        error: Verified task error, max(position [m], angle [rad]).
        max_limit_violation: Largest limit violation [rad] or [m].
        iterations: Iterations used.
        time_us: Wall time [µs].
        restarts: Random restarts used.
        branch: Nearest closed-form branch label (converged results only).
        phi: End-effector angle of the result [rad] (from FK).
        on_legal_family: Family targets: whether (elbow, φ) lies on a legal interval.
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
    phi: float
    on_legal_family: bool | None = None

    @property
    def false_success(self) -> bool:
        """The solver claimed success that verification does not confirm."""
        return bool(self.claimed_success) and not self.success

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready entry of ``results`` in ``solve --json``."""
        out: dict[str, Any] = {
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


def normalise(chain: Chain, q: FloatArray) -> FloatArray:
    r"""``q`` (n,) or (N, n) with every full-circle joint wrapped into :math:`[l, l + 2\pi)`.

    Box joints (and prismatic joints) are left as they are: a box is judged as a box.
    """
    circle = np.array(chain.full_circle, dtype=bool)
    if not circle.any():
        return q
    lo = chain.lower
    wrapped = lo + np.remainder(q - lo, 2.0 * math.pi)
    out: FloatArray = np.where(circle, wrapped, q)
    return out


def verify(
    model: ChainModel,
    solutions: Solutions,
    result: IKResult,
    target: Sequence[float],
    q0: FloatArray,
    tolerances: Tolerances | None = None,
) -> Verified:
    """Verify ``result`` with Pinocchio FK and the limits, and match it to the closed form.

    The one-row case of :func:`verdict_columns`. ``tolerances``: the verdict's (default
    :class:`Tolerances`: 1e-6 m / rad, 1e-9).
    """
    tolerances = tolerances or Tolerances()
    one = gather(result.solver, model.nq, [result], result.time_s)
    c = verdict_columns(model, [target], [solutions], one, tolerances)
    converged = bool(c["converged"][0])
    return Verified(
        solver=result.solver,
        q0=np.asarray(q0, dtype=np.float64),
        q=c["q"][0],
        status=result.status,
        claimed_success=bool(result.claimed_success),
        converged=converged,
        within_limits=bool(c["within_limits"][0]),
        success=bool(c["success"][0]),
        error=float(c["error"][0]),
        max_limit_violation=float(c["max_limit_violation"][0]),
        iterations=result.iterations,
        time_us=result.time_s * 1e6,
        restarts=result.restarts,
        branch=c["branch"][0],
        phi=float(c["phi"][0]),
        on_legal_family=c["on_legal_family"][0],
    )


#: What the verdict of one configuration for one item is: [error, φ, branch label]
#: (the label is :data:`_UNSET` until a converged row asks for it).
Seen = dict[tuple[int, bytes], list[Any]]
_UNSET = object()


def verdict_columns(
    model: ChainModel,
    targets: Sequence[Sequence[float]],
    sols: Sequence[Solutions],
    batch: BatchResult,
    tolerances: Tolerances,
    seen: Seen | None = None,
) -> dict[str, np.ndarray]:
    """The verdict of one solver's results (``batch``) on ``targets``, as results columns.

    The one definition of the verdict (see the module): :func:`verify` is its one-row case.
    On arrays where that gives the same bits (normalising, limit violations, masks); Pinocchio's
    FK and the task error row by row (a vectorised dot or ``hypot`` rounds differently).

    ``seen``: the FK, error and branch label of each (target index, configuration's bits)
    verified so far, shared by the solvers of one chunk. Solvers often reach the very same
    configuration from the same start (``dls`` and ``dls_restarts`` on a first-start
    success: 51 % of the rows of ``report rr_limited``), and its verdict is then the
    same values.
    """
    chain = model.chain
    q = normalise(chain, np.asarray(batch.q, dtype=np.float64))
    seen = {} if seen is None else seen
    errors, phis, entries = [], [], []
    for k, (target, qi) in enumerate(zip(targets, q, strict=True)):
        key = (k, qi.tobytes())  # the bits: -0.0 and 0.0 differ in φ's atan2
        entry = seen.get(key)
        if entry is None:
            tip = model.fk(qi)  # as fk_error: the same scalar arithmetic
            entry = seen[key] = [task_space_of(target).error(target, tip), tip[2], _UNSET]
        errors.append(entry[0])
        phis.append(entry[1])
        entries.append(entry)
    error = np.array(errors, dtype=np.float64)
    viol = limit_violations(q, chain.lower, chain.upper)
    converged = error <= tolerances.success
    within = viol <= tolerances.limit
    success = converged & within
    claimed = np.asarray(batch.claimed_success, dtype=bool)
    labels: list[str | None] = [None] * len(sols)
    legal: list[bool | None] = [None] * len(sols)
    for k in np.flatnonzero(converged).tolist():
        entry = entries[k]
        if entry[2] is _UNSET:
            entry[2] = sols[k].nearest(chain, q[k])[0]
        labels[k] = entry[2]
    for k, sol in enumerate(sols):
        if isinstance(sol, Family):
            legal[k] = bool(converged[k]) and sol.lands_legally(labels[k], phis[k], FAMILY_TOL)
    return {
        "solver": column_array("str", [batch.solver] * len(sols)),
        "status": column_array("str", batch.status.tolist()),
        "claimed_success": claimed,
        "converged": converged,
        "within_limits": within,
        "success": success,
        "false_success": claimed & ~success,
        "error": error,
        "max_limit_violation": viol,
        "iterations": np.asarray(batch.iterations, dtype=np.int64),
        "restarts": np.asarray(batch.restarts, dtype=np.int64),
        "branch": column_array("str | None", labels),
        "phi": np.array(phis, dtype=np.float64),
        "on_legal_family": column_array("bool | None", legal),
        "q": q,
    }


def verify_many(
    model: ChainModel, q: FloatArray, targets: FloatArray, tolerances: Tolerances
) -> tuple[np.ndarray, np.ndarray]:
    """(converged, within limits) of N results ``q`` (N, n) for ``targets`` (N, 2 | 3).

    The verdict of :func:`verify`, vectorised: Pinocchio's FK of every row
    (:meth:`ChainModel.fk_many`), task error max(position [m], wrapped angle [rad]).
    """
    q = normalise(model.chain, q)
    err = TASK_SPACES[targets.shape[1]].errors(targets, model.fk_many(q))
    within = limit_violations(q, model.lower, model.upper) <= tolerances.limit
    return err <= tolerances.success, within


#: A start is singular when its position Jacobian's smallest singular value is below this
#: fraction of the chain's reach [m/rad].
SINGULAR_FRACTION = 0.05
#: How far a joint of a singular middle pose is moved off the middle [rad].
NUDGE = 0.5
_FIXED: dict[tuple[object, ...], FloatArray] = {}


def zero_q0(chain: Chain) -> FloatArray:
    """The start kind ``zero``: q = 0 clipped into the limits (the stretched arm)."""
    return np.minimum(np.maximum(np.zeros(chain.n), chain.lower), chain.upper)


def sigma_min(model: ChainModel, q: FloatArray) -> float:
    """Smallest singular value of the position Jacobian d(x, y)/dq at ``q`` [m/rad]."""
    _, jac = model.fk_jacobian(np.asarray(q, dtype=np.float64))
    return float(np.linalg.svd(np.asarray(jac)[:2], compute_uv=False)[-1])


def default_q0(chain: Chain) -> FloatArray:
    """The fixed initial guess: the middle of each range, moved off a singular pose.

    Start from the middle of every joint range (0 for a full circle [-π, π]). While
    the position Jacobian there is singular (σ_min < :data:`SINGULAR_FRACTION` ×
    reach, e.g. the stretched arm), move the next revolute joint after the first by
    :data:`NUDGE` rad off its middle, inside its limits. q = 0 is the start kind
    ``zero`` (:func:`zero_q0`).
    """
    key = (chain.name, chain.source, chain.topology, *chain.lengths, *chain.lower, *chain.upper)
    cached = _FIXED.get(key)
    if cached is not None:
        return cached.copy()
    model = chain.build()
    lo, hi = chain.lower, chain.upper
    q = 0.5 * (lo + hi)
    floor = SINGULAR_FRACTION * chain.reach
    for j in range(1, chain.n):
        if sigma_min(model, q) >= floor:
            break
        if not chain.joints[j].is_revolute:
            continue
        up = q[j] + NUDGE
        q[j] = up if up <= hi[j] else max(lo[j], q[j] - NUDGE)
    _FIXED[key] = q
    return q.copy()
