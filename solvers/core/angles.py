r"""Angles modulo :math:`2\pi` and their representatives inside joint limits."""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.arrays import TWO_PI
from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.core.result import FloatArray

if TYPE_CHECKING:
    from ikcompare.models import Chain


def wrap(angle: float) -> float:
    r"""``angle`` wrapped to :math:`[-\pi, \pi]` [rad]."""
    return math.remainder(angle, TWO_PI)


def angle_distance(a: float, b: float) -> float:
    r"""Distance between two angles on the circle, in :math:`[0, \pi]` [rad]."""
    return abs(math.remainder(a - b, TWO_PI))


def revolute_representatives(
    angle: float, lower: float, upper: float, tol: float = LIMIT_TOL
) -> list[float]:
    r"""Every :math:`\theta + 2\pi k` within :math:`\epsilon` of :math:`[l, u]`, clipped to it.

    Ordered by increasing value; empty when no representative is legal. A range
    wider than :math:`2\pi` can hold several.
    """
    hi = upper + tol
    v = angle + TWO_PI * math.ceil((lower - tol - angle) / TWO_PI)
    out = []
    while v <= hi:
        out.append(lower if v < lower else upper if v > upper else v)
        v += TWO_PI
    return out


def prismatic_representatives(
    value: float, lower: float, upper: float, tol: float = LIMIT_TOL
) -> list[float]:
    """``[value]`` clipped to the limits if within ``tol`` of them, else ``[]`` [m]."""
    if lower - tol <= value <= upper + tol:
        return [min(max(value, lower), upper)]
    return []


def nearest_representative(angle: float, candidates: list[float]) -> float:
    """The candidate closest to ``angle`` (ties: the lower one)."""
    if len(candidates) == 1:
        return candidates[0]
    return min(candidates, key=lambda c: (abs(c - angle), c))


def legal_representatives(chain: Chain, q: FloatArray) -> list[FloatArray]:
    """Every joint-wise representative of ``q`` within the chain's limits."""
    per_joint = []
    for value, joint in zip(q, chain.joints, strict=True):
        if joint.is_revolute:
            per_joint.append(revolute_representatives(float(value), joint.lower, joint.upper))
        else:
            per_joint.append(prismatic_representatives(float(value), joint.lower, joint.upper))
    return [np.array(combo) for combo in itertools.product(*per_joint)]


def preferred_legal_q(chain: Chain, q: list[float]) -> list[float]:
    """:func:`preferred_q` of :func:`legal_representatives` in plain floats (same values).

    Per joint the legal representative of ``q`` nearest its principal value
    (ties: the lower); ``q`` itself when some joint has none.
    """
    c = chain.compiled
    out = []
    for v, rev, lo, hi in zip(q, c.revolute, c.lower, c.upper, strict=True):
        reps = revolute_representatives(v, lo, hi) if rev else prismatic_representatives(v, lo, hi)
        if not reps:
            return list(q)
        out.append(nearest_representative(v, reps))
    return out


def preferred_q(chain: Chain, q: FloatArray, reps: list[FloatArray]) -> FloatArray:
    """The legal representative nearest the principal values ``q``, or ``q`` itself."""
    if not reps:
        return q
    out = np.array(q, dtype=np.float64)
    for i in range(chain.n):
        out[i] = nearest_representative(float(q[i]), sorted({float(r[i]) for r in reps}))
    return out
