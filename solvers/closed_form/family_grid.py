r"""The legal φ intervals of the RRR family on a grid: the reference the exact method is checked by.

Superseded by the closed form of :mod:`rrr_family` and used by nothing that
solves: the tests use it as an independent oracle, and ``ikcompare bench``
times it against the exact method in the same run. Sign changes of the joint
margin (:meth:`FamilyEval.margin`) are located on a grid of :data:`GRID`
points per existence arc, then refined by bisection to :data:`REFINE_TOL` rad;
a legal arc narrower than the grid step may be missed, which the exact method
cannot do.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.closed_form.family import FamilyEval
from ikcompare.solvers.closed_form.solutions import FloatArray, Interval

if TYPE_CHECKING:
    from ikcompare.models import Chain

GRID = 4001
REFINE_TOL = 1e-10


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


def grid_intervals(chain: Chain, x: float, y: float) -> dict[str, list[Interval]]:
    """Legal φ intervals [rad] per elbow of the RRR position target (x, y) [m], on the grid."""
    import math

    from ikcompare.solvers.closed_form.family import ELBOWS, existence_arcs

    l1, l2, l3 = (float(v) for v in chain.lengths)
    arcs = existence_arcs(math.hypot(x, y), math.atan2(y, x), l1, l2, l3)
    out: dict[str, list[Interval]] = {}
    for elbow in ELBOWS:
        ev = FamilyEval(chain, x, y, elbow)
        out[elbow] = [iv for arc in arcs for iv in legal_arcs(ev, arc)]
    return out
