r"""Angles modulo :math:`2\pi` and their representatives inside joint limits."""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
#: Slack on joint limits [rad] or [m]: a value this far outside a limit is inside.
LIMIT_TOL = 1e-9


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
    k_lo = math.ceil((lower - tol - angle) / TWO_PI)
    k_hi = math.floor((upper + tol - angle) / TWO_PI)
    return [min(max(angle + TWO_PI * k, lower), upper) for k in range(k_lo, k_hi + 1)]


def prismatic_representatives(
    value: float, lower: float, upper: float, tol: float = LIMIT_TOL
) -> list[float]:
    """``[value]`` clipped to the limits if within ``tol`` of them, else ``[]`` [m]."""
    if lower - tol <= value <= upper + tol:
        return [min(max(value, lower), upper)]
    return []


def nearest_representative(angle: float, candidates: list[float]) -> float:
    """The candidate closest to ``angle`` (ties: the lower one)."""
    return min(candidates, key=lambda c: (abs(c - angle), c))
