r"""The exact solution set of an RRR arm for a position target: a family over φ.

For a target :math:`p = (x, y)` at distance :math:`r` and angle :math:`\beta`,
each end-effector angle :math:`\varphi` [rad] gives the wrist centre
:math:`w(\varphi) = p - l_3 (\cos\varphi, \sin\varphi)` with

.. math:: |w|^2 = r^2 + l_3^2 - 2 r l_3 \cos(\varphi - \beta),

and an RR problem that has a solution iff :math:`(l_1 - l_2)^2 \le |w|^2 \le
(l_1 + l_2)^2`, i.e. :math:`\cos(\varphi - \beta) \in [c_{min}, c_{max}]`:
the family *exists* on at most two φ arcs, found in closed form. On each arc
and for each elbow sign, the joint angles :math:`q(\varphi)` are continuous;
the *legal* sub-arcs are where every joint margin

.. math:: m_i(\varphi) = h_i - |\operatorname{wrap}(q_i(\varphi) - c_i)|

(:math:`c_i, h_i` the centre and half-width of joint :math:`i`'s range; a
full-circle joint is always legal) is non-negative. Sign changes are located on
a grid of :data:`GRID` points per arc, then refined by bisection to
:data:`REFINE_TOL` rad. A legal arc narrower than the grid step may be missed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.angles import TWO_PI
from ikcompare.solvers.solution_set import (
    FEASIBLE,
    LIMIT_BLOCKED,
    UNREACHABLE,
    Family,
    FamilyBranch,
    FloatArray,
    Interval,
)

if TYPE_CHECKING:
    from ikcompare.models import Chain, ChainModel

GRID = 4001
#: Slack on the cosine bounds of the existence arcs, so that targets on the
#: outer or inner workspace circle (a single φ) are not called unreachable.
COS_TOL = 1e-12
REFINE_TOL = 1e-10
ELBOWS = ("elbow_down", "elbow_up")


def existence_arcs(r: float, beta: float, l1: float, l2: float, l3: float) -> list[Interval]:
    """φ intervals [rad] on which the wrist centre is RR-reachable."""
    if r > l1 + l2 + l3 + 1e-9 * (l1 + l2 + l3):
        return []  # outside the outer circle (and r² may overflow)
    if r < 1e-12:
        return [(-math.pi, math.pi)] if abs(l1 - l2) <= l3 <= l1 + l2 else []
    cmin = (r * r + l3 * l3 - (l1 + l2) ** 2) / (2.0 * r * l3)
    cmax = (r * r + l3 * l3 - (l1 - l2) ** 2) / (2.0 * r * l3)
    if cmin > 1.0 + COS_TOL or cmax < -1.0 - COS_TOL or cmin > cmax + COS_TOL:
        return []
    a_out = math.acos(min(1.0, max(cmin, -1.0)))  # |ψ| <= a_out
    a_in = math.acos(min(1.0, max(cmax, -1.0)))  # |ψ| >= a_in
    if a_in <= 0.0 and a_out >= math.pi:
        return [(beta - math.pi, beta + math.pi)]
    if a_in <= 0.0:
        return [(beta - a_out, beta + a_out)]
    if a_out >= math.pi:
        return [(beta + a_in, beta + TWO_PI - a_in)]
    return [(beta - a_out, beta - a_in), (beta + a_in, beta + a_out)]


class FamilyEval:
    """q(φ) and the limit margin of one elbow sign, vectorised over φ."""

    def __init__(self, chain: Chain, x: float, y: float, elbow: str) -> None:
        self.x, self.y = x, y
        self.l1, self.l2, self.l3 = (float(v) for v in chain.lengths)
        self.sign = 1.0 if elbow == "elbow_down" else -1.0
        pl = chain.plane
        self.s = np.array(pl.signs)
        self.o = np.array(pl.offsets)
        lo, hi = chain.lower, chain.upper
        self.mid = 0.5 * (lo + hi)
        self.half = 0.5 * (hi - lo)
        self.full = np.array(chain.full_circle)

    def q(self, phi: FloatArray) -> FloatArray:
        """Model q (N×3) at end-effector angles ``phi``; NaN where the family does not exist."""
        l1, l2, l3 = self.l1, self.l2, self.l3
        wx = self.x - l3 * np.cos(phi)
        wy = self.y - l3 * np.sin(phi)
        c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        c2 = np.where(np.abs(c2) <= 1.0 + 1e-12, np.clip(c2, -1.0, 1.0), np.nan)
        s2 = self.sign * np.sqrt(1.0 - c2 * c2)
        k1 = l1 + l2 * c2
        k2 = l2 * s2
        t1 = np.arctan2(wy * k1 - wx * k2, wx * k1 + wy * k2)
        t2 = np.arctan2(s2, c2)
        t3 = phi - t1 - t2
        theta = np.stack([t1, t2, t3], axis=-1)
        q = self.s * (theta - self.o)
        return np.remainder(q + math.pi, TWO_PI) - math.pi

    def margin(self, phi: FloatArray) -> FloatArray:
        """Smallest joint-limit margin [rad] at each φ (negative: outside the limits)."""
        q = self.q(phi)
        dist = np.abs(np.remainder(q - self.mid + math.pi, TWO_PI) - math.pi)
        m = np.where(self.full, np.inf, self.half - dist)
        out = np.min(m, axis=-1)
        return np.where(np.isnan(out), -np.inf, out)


def _refine_all(ev: FamilyEval, a: FloatArray, b: FloatArray, a_ok: np.ndarray) -> FloatArray:
    """Bisect every bracket [a, b] (legal state ``a_ok`` at a) to :data:`REFINE_TOL` at once."""
    a, b = a.copy(), b.copy()
    while a.size and float(np.max(b - a)) > REFINE_TOL:
        m = 0.5 * (a + b)
        same = (ev.margin(m) >= 0.0) == a_ok
        a = np.where(same, m, a)
        b = np.where(same, b, m)
    return 0.5 * (a + b)


def legal_arcs(ev: FamilyEval, arc: Interval) -> list[Interval]:
    """Legal sub-intervals of an existence arc, crossings refined to :data:`REFINE_TOL`."""
    lo, hi = arc
    # stay a hair inside the arc ends, where the elbow meets its twin
    eps = min(1e-12, (hi - lo) * 1e-6)
    grid = np.linspace(lo + eps, hi - eps, GRID)
    ok = ev.margin(grid) >= 0.0
    idx = np.nonzero(ok[1:] != ok[:-1])[0]
    crossings = _refine_all(ev, grid[idx], grid[idx + 1], ok[idx]).tolist()
    out: list[Interval] = []
    start = float(grid[0]) if ok[0] else None
    for i, x in zip(idx.tolist(), crossings, strict=True):
        if ok[i + 1]:  # illegal → legal
            start = x
        else:  # legal → illegal
            out.append((float(start), x))  # type: ignore[arg-type]
            start = None
    if start is not None:
        out.append((start, float(grid[-1])))
    return out


def solve_family(
    chain: Chain,
    target: tuple[float, ...],
    model: ChainModel | None = None,
    verify: bool = True,
) -> Family:
    """The self-motion family of an RRR position target (x, y) [m]."""
    from ikcompare.solvers.closed_form import legal_representatives, preferred_q

    x, y = target[0], target[1]
    l1, l2, l3 = (float(v) for v in chain.lengths)
    r = math.hypot(x, y)
    beta = math.atan2(y, x)
    arcs = existence_arcs(r, beta, l1, l2, l3)
    if verify and model is None:
        model = chain.build()
    fams = []
    for elbow in ELBOWS:
        ev = FamilyEval(chain, x, y, elbow)
        legal: list[Interval] = []
        for arc in arcs:
            legal.extend(legal_arcs(ev, arc))
        reps, errs = [], []
        for lo, hi in legal:
            q = ev.q(np.array([0.5 * (lo + hi)]))[0]
            q = preferred_q(chain, q, legal_representatives(chain, q))
            reps.append(q)
            if verify and model is not None:
                fx, fy, _ = model.fk(q)
                errs.append(math.hypot(fx - x, fy - y))
            else:
                errs.append(float("nan"))
        fams.append(FamilyBranch(elbow, tuple(arcs), tuple(legal), tuple(reps), tuple(errs)))
    if not arcs:
        cls = UNREACHABLE
    elif any(f.legal for f in fams):
        cls = FEASIBLE
    else:
        cls = LIMIT_BLOCKED
    note = "position target on a 3-DoF chain: one-parameter family over phi per elbow sign"
    boundary = any(hi - lo < 1e-9 for lo, hi in arcs)
    if boundary:
        note += "; on the workspace boundary the family shrinks to single phi values"
    return Family(target, cls, boundary, tuple(fams), note)
