r"""How far a target is out of reach, and the legal configuration that comes closest.

* Distance outside the workspace (limits ignored): the tip's distance from the
  base lies in :math:`[r_{in}, r_{out}]` — for revolute chains :math:`r_{out} =
  \sum l_i`, :math:`r_{in} = \max(0, 2 \max_i l_i - \sum l_i)`; for the RP arm
  :math:`a + b + d` over the slider's range. The target is
  :math:`\max(0, r - r_{out}, r_{in} - r)` outside it.
* The closest legal configuration: :math:`\arg\min_{l \le q \le u} \|p(q) - t\|`.

  - **Two joints (RR, RP): exact.** The minimum lies at a legal exact solution
    (distance 0), at an interior critical point, or on a face of the box. An interior
    critical point has :math:`J^T (p - t) = 0` with :math:`p \ne t`, so :math:`J` is
    singular: the RR arm straight or folded (:math:`q_2 \in \{0, \pi\}`), the RP arm's
    tip at the base. So the candidates are the one-joint problems with the other joint
    fixed at each of its limits and at those singular values. With one joint fixed the
    tip moves on a circle (a revolute joint free) or a line (the slider free), whose
    closest point to :math:`t` within the joint's range is in closed form: the
    unconstrained minimiser if it is legal, else an end of the range. Locked joints
    (lower = upper) are a range of one point.
  - **Three joints: a bounded search.** The planar FK of a grid of legal
    configurations (61³ points) gives a configuration within
    :math:`\varepsilon = \tfrac12 \sum_i h_i \sum_{k \ge i} l_k` of the nearest
    (:math:`h_i` the grid step of joint :math:`i`); a bounded least-squares polish
    (SciPy TRF, the locked joints held) from the 5 best can only come closer. The
    result states ``closest_legal_bound`` = ε: the reported distance exceeds the
    nearest by at most that (in practice the polish reaches the nearest).

  The reported distance is Pinocchio's FK of the result. For a limit-blocked target it
  is the shortfall the limits impose; 0 (up to 1e-9) when reachable.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers import closed_form
from ikcompare.solvers.core.kinematics import planar_kinematics

#: Grid points per joint (two joints, three joints).
GRID = {2: 241, 3: 61}
#: Grid points polished by least squares.
POLISH = 5


def workspace_radii(chain: Chain) -> tuple[float, float]:
    """``(r_in, r_out)`` [m] of the workspace with the limits ignored (see the module)."""
    if chain.topology == "RP":
        a, b = chain.joints[0].length, chain.joints[1].length
        lo, hi = a + b + chain.joints[1].lower, a + b + chain.joints[1].upper
        r_in = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
        return r_in, max(abs(lo), abs(hi))
    lengths = chain.lengths
    total = float(lengths.sum())
    return max(0.0, 2.0 * float(lengths.max()) - total), total


def nearest_legal(chain: Chain, model: ChainModel, target: Any) -> dict[str, Any]:
    """How far ``target`` (x, y) is outside the workspace, and the closest legal pose."""
    tx, ty = float(target[0]), float(target[1])
    r = math.hypot(tx, ty)
    r_in, r_out = workspace_radii(chain)
    outside = max(0.0, r - r_out, r_in - r)
    kin = planar_kinematics(model)
    if chain.n == 2:
        best_q, bound = _nearest_two_joint(chain, model, kin, tx, ty), 0.0
    else:
        best_q, bound = _nearest_searched(chain, kin, model, tx, ty)
    x, y, _ = model.fk(best_q)
    return {
        "outside_workspace": outside,
        "workspace_radii": [r_in, r_out],
        "closest_legal_distance": math.hypot(x - tx, y - ty),
        "closest_legal_q": [float(v) for v in best_q],
        "closest_legal_tip": [float(x), float(y)],
        "closest_legal_bound": bound,
    }


def _ranges(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's range, a full-circle joint's as [l, l + 2π] (one turn)."""
    lo = np.asarray(chain.lower, dtype=float)
    hi = np.where(np.array(chain.full_circle), lo + 2 * math.pi, chain.upper)
    return lo, hi


def _singular_values(chain: Chain) -> list[tuple[int, float]]:
    """``(joint, value)`` where the two-joint chain's position Jacobian is singular."""
    if chain.topology == "RP":  # the tip at the base: a + b + d = 0
        a, b = chain.joints[0].length, chain.joints[1].length
        return [(1, -(a + b))]
    return [(1, 0.0), (1, math.pi)]  # RR: straight or folded


def _in_range(v: float, lo: float, hi: float, revolute: bool) -> list[float]:
    """``v`` (a revolute value shifted by whole turns) wherever it lies in [lo, hi]."""
    if not revolute:
        return [v] if lo <= v <= hi else []
    first = v + math.ceil((lo - v) / (2 * math.pi)) * 2 * math.pi
    out = []
    while first <= hi:
        out.append(first)
        first += 2 * math.pi
    return out


def _nearest_two_joint(
    chain: Chain, model: ChainModel, kin: Any, tx: float, ty: float
) -> np.ndarray:
    """The exact nearest legal configuration of a two-joint chain (see the module)."""
    lo, hi = _ranges(chain)
    exact = closed_form.solve(model, (tx, ty))
    cands = [np.array(r, dtype=float) for b in exact.branches for r in b.representatives]
    revolute = [j.type == "revolute" for j in chain.joints]
    fixed = [(j, v) for j in (0, 1) for v in (lo[j], hi[j])]
    fixed += [
        (j, w) for j, v in _singular_values(chain) for w in _in_range(v, lo[j], hi[j], revolute[j])
    ]
    for j, v in fixed:
        k = 1 - j
        for w in _face_minimisers(kin, j, v, k, revolute[k], lo[k], hi[k], tx, ty):
            q = np.empty(2)
            q[j], q[k] = v, w
            cands.append(q)
    qs = np.array(cands).T
    fk = kin.fk_jacobian_t(qs, rows=2)[0]
    return qs[:, int(np.argmin(np.hypot(fk[0] - tx, fk[1] - ty)))]


def _face_minimisers(
    kin: Any, j: int, v: float, k: int, revolute: bool, lo: float, hi: float, tx: float, ty: float
) -> list[float]:
    """Values of joint ``k`` in [lo, hi] among which the nearest tip lies, joint ``j`` = v.

    The tip traces a circle (revolute ``k``) or a line (prismatic ``k``); the distance to
    the target along it has one minimum, so the nearest point in the range is that
    minimiser when legal, else an end of the range.
    """
    probe = np.array([0.0, 0.5 * math.pi, math.pi] if revolute else [0.0, 1.0])
    qs = np.empty((2, probe.size))
    qs[j], qs[k] = v, probe
    p = kin.fk_jacobian_t(qs, rows=2)[0]
    out = [lo, hi]
    if revolute:
        c = 0.5 * (p[:, 0] + p[:, 2])  # the circle's centre: opposite points
        a, b = p[:, 0] - c, p[:, 1] - c
        if math.hypot(*a) > 0.0 and math.hypot(tx - c[0], ty - c[1]) > 0.0:
            turn = 1.0 if a[0] * b[1] - a[1] * b[0] >= 0.0 else -1.0
            angle = math.atan2(ty - c[1], tx - c[0]) - math.atan2(a[1], a[0])
            out += _in_range(turn * angle, lo, hi, True)
    else:
        u = p[:, 1] - p[:, 0]
        uu = float(u @ u)
        if uu > 0.0:
            d = ((tx - p[0, 0]) * u[0] + (ty - p[1, 0]) * u[1]) / uu
            out.append(min(max(d, lo), hi))
    return out


def _nearest_searched(
    chain: Chain, kin: Any, model: ChainModel, tx: float, ty: float
) -> tuple[np.ndarray, float]:
    """The grid-and-polish search of three-joint chains, with its bound ε (see the module)."""
    lo, hi = _ranges(chain)
    steps = GRID.get(chain.n, 61)
    axes = [np.linspace(a, b, steps) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    fk = kin.fk_jacobian_t(grid, rows=2)[0]
    dist = np.hypot(fk[0] - tx, fk[1] - ty)
    best_q, best_d = grid[:, int(np.argmin(dist))], float(dist.min())
    h = (hi - lo) / (steps - 1)
    outer = np.cumsum(chain.lengths[::-1])[::-1]  # reach beyond each joint
    bound = 0.5 * float(np.sum(h * outer))
    free = chain.upper > chain.lower
    if not free.any():
        return best_q, bound
    for k in np.argsort(dist)[:POLISH]:
        q_start = np.clip(grid[:, k], chain.lower, chain.upper)

        def residual(x: np.ndarray, q_start: np.ndarray = q_start) -> np.ndarray:
            q = q_start.copy()
            q[free] = x
            p = kin.fk_jacobian_t(q[:, None], rows=2)[0][:, 0]
            return np.array([p[0] - tx, p[1] - ty])

        res = least_squares(
            residual,
            q_start[free],
            bounds=(chain.lower[free], chain.upper[free]),
            method="trf",
            xtol=1e-14,
            ftol=1e-14,
        )
        q = q_start.copy()
        q[free] = res.x
        x, y, _ = model.fk(q)
        d = math.hypot(x - tx, y - ty)
        if d < best_d:
            best_q, best_d = q, d
    return best_q, bound
