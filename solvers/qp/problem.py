r"""The differential-IK QP of one iteration, built apart from solving it.

.. math::

    \min_{\Delta q}\ \tfrac12 \|J \Delta q - e\|^2 + \tfrac12 \lambda^2 \|\Delta q\|^2
    \quad \text{s.t.} \quad l - q \le \Delta q \le u - q,\ |\Delta q| \le \delta

i.e. :math:`P = J^T J + \lambda^2 I`, :math:`c = -J^T e`, bounds
:math:`\max(l - q, -\delta) \le \Delta q \le \min(u - q, \delta)` on box joints
and :math:`\pm\delta` on full-circle joints (wrapped after the step), with
:math:`\delta` the ``step_max`` loop option (infinite by default). This is the
only construction: every QP backend solves exactly this problem.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ikcompare.solvers.core.problem import JointBox
from ikcompare.solvers.core.result import FloatArray
from ikcompare.solvers.core.small_linalg import dot


class QPStep(NamedTuple):
    """The QP of one iteration: minimise ½ xᵀPx + cᵀx subject to lb ≤ x ≤ ub.

    Plain Python lists (the solvers' hot path); :meth:`arrays` gives numpy arrays. A named
    tuple, immutable like a frozen dataclass: it is built once per QP iteration, at a
    third of a frozen dataclass's cost (0.31 against 0.73 µs).
    """

    P: list[list[float]]
    c: list[float]
    lb: list[float]
    ub: list[float]

    def arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(P, c, lb, ub)`` as numpy arrays."""
        return np.array(self.P), np.array(self.c), np.array(self.lb), np.array(self.ub)

    def contains(self, x: list[float]) -> bool:
        """Whether ``x`` satisfies every bound."""
        return all(lo <= v <= hi for v, lo, hi in zip(x, self.lb, self.ub, strict=True))


def build_qp(
    limits: JointBox,
    q: list[float],
    e: list[float],
    jac: list[list[float]],
    lam2: float,
    step_max: float,
) -> QPStep:
    """The QP of one IK iteration at ``q`` (see the module docstring)."""
    n = len(q)
    cols = [[row[c] for row in jac] for c in range(n)]
    P = [[0.0] * n for _ in range(n)]
    for c in range(n):
        for r in range(c + 1):
            v = dot(cols[r], cols[c])  # the batched step's arithmetic (small_linalg)
            if r == c:
                P[r][c] = v + lam2
            else:
                P[r][c] = P[c][r] = v
    cvec = [-dot(col, e) for col in cols]
    lb, ub = [], []
    for v, lo, hi, circ in zip(q, limits.lo, limits.hi, limits.circ, strict=True):
        if circ:
            lb.append(-step_max)
            ub.append(step_max)
        else:
            lb.append(max(lo - v, -step_max))
            ub.append(min(hi - v, step_max))
    return QPStep(P, cvec, lb, ub)
