r"""How far a target is out of reach, and the legal configuration that comes closest.

* Distance outside the workspace (limits ignored): the tip's distance from the
  base lies in :math:`[r_{in}, r_{out}]` — for revolute chains :math:`r_{out} =
  \sum l_i`, :math:`r_{in} = \max(0, 2 \max_i l_i - \sum l_i)`; for the RP arm
  :math:`a + b + d` over the slider's range. The target is
  :math:`\max(0, r - r_{out}, r_{in} - r)` outside it.
* The closest legal configuration: :math:`\arg\min_{l \le q \le u} \|p(q) - t\|`,
  found by the planar FK of a grid of legal configurations (vectorised; 241² or
  61³ points) and a bounded least-squares polish (SciPy TRF) from the 5 best;
  the reported distance is Pinocchio's FK of the result. For a limit-blocked
  target it is the shortfall the limits impose; 0 (up to 1e-9) when reachable.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers.planar_kinematics import planar_kinematics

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
    lo = chain.lower
    hi = np.where(np.array(chain.full_circle), lo + 2 * math.pi, chain.upper)
    axes = [np.linspace(a, b, GRID.get(chain.n, 61)) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    fk = kin.fk_jacobian_t(grid, rows=2)[0]
    dist = np.hypot(fk[0] - tx, fk[1] - ty)
    best_q, best_d = grid[:, int(np.argmin(dist))], float(dist.min())
    bounds = (chain.lower, chain.upper)
    for k in np.argsort(dist)[:POLISH]:
        q0 = np.clip(grid[:, k], chain.lower, chain.upper)

        def residual(q: np.ndarray) -> np.ndarray:
            p = kin.fk_jacobian_t(q[:, None], rows=2)[0][:, 0]
            return np.array([p[0] - tx, p[1] - ty])

        res = least_squares(residual, q0, bounds=bounds, method="trf", xtol=1e-14, ftol=1e-14)
        x, y, _ = model.fk(res.x)
        d = math.hypot(x - tx, y - ty)
        if d < best_d:
            best_q, best_d = res.x, d
    x, y, _ = model.fk(best_q)
    return {
        "outside_workspace": outside,
        "workspace_radii": [r_in, r_out],
        "closest_legal_distance": math.hypot(x - tx, y - ty),
        "closest_legal_q": [float(v) for v in best_q],
        "closest_legal_tip": [float(x), float(y)],
    }
