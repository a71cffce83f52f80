r"""Closed-form IK of the RR arm, both branches, by the cosine rule and atan2.

For a target at distance :math:`r` [m] from the base, links :math:`l_1, l_2` [m]:

.. math::

    c_2 = \frac{r^2 - l_1^2 - l_2^2}{2 l_1 l_2}, \quad
    s_2 = \pm\sqrt{1 - c_2^2}, \quad \theta_2 = \operatorname{atan2}(s_2, c_2),

.. math::

    \theta_1 = \operatorname{atan2}\big(y k_1 - x k_2,\; x k_1 + y k_2\big),
    \quad k_1 = l_1 + l_2 c_2,\ k_2 = l_2 s_2 .

Labels: ``elbow_down`` ⇔ :math:`\sin\theta_2 > 0`, ``elbow_up`` ⇔
:math:`\sin\theta_2 < 0`. The target is reachable iff
:math:`|l_1 - l_2| \le r \le l_1 + l_2` (the annulus). On either circle the
branches coincide: one solution, ``straight`` (:math:`\theta_2 = 0`) or
``folded`` (:math:`\theta_2 = \pi`). At the origin with :math:`l_1 = l_2`
every :math:`\theta_1` works (singular).

Numerical care: a target within :data:`RADIAL_TOL` (5e-13 m) of either circle
is on the boundary: one solution with :math:`c_2 = \pm 1`, whose tip error is
at most that distance. Farther outside the annulus the target is unreachable
(a target 1e-9 m outside is not called reachable); farther inside, the two
branches are distinct and :math:`c_2` is clipped to [-1, 1] only against
rounding.
"""

from __future__ import annotations

import math

#: Distance from a workspace circle within which a target is on it [m].
RADIAL_TOL = 5e-13
#: Distance from the origin under which the l1 = l2 arm is singular [m].
ORIGIN_TOL = 1e-12

StdSolution = tuple[str, float, float]


def rr_standard(x: float, y: float, l1: float, l2: float) -> tuple[str, list[StdSolution]]:
    """Standard-coordinate solutions.

    Returns:
        ``(kind, [(label, θ1, θ2), ...])`` with kind ``regular``, ``boundary``,
        ``singular`` or ``unreachable`` and angles in [-π, π] [rad].
    """
    r2 = x * x + y * y
    if abs(l1 - l2) <= ORIGIN_TOL * max(l1, l2) and r2 <= ORIGIN_TOL * ORIGIN_TOL:
        return "singular", [("folded", 0.0, math.pi)]
    r = math.sqrt(r2)
    d_out = r - (l1 + l2)
    d_in = abs(l1 - l2) - r
    if d_out > RADIAL_TOL or d_in > RADIAL_TOL:
        return "unreachable", []
    if abs(d_out) <= RADIAL_TOL or abs(d_in) <= RADIAL_TOL:
        c2 = 1.0 if abs(d_out) <= RADIAL_TOL else -1.0
        k1 = l1 + l2 * c2
        theta1 = math.atan2(y * k1, x * k1)
        if c2 > 0.0:
            return "boundary", [("straight", theta1, 0.0)]
        return "boundary", [("folded", theta1, math.pi)]
    c2 = min(1.0, max(-1.0, (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)))
    s2 = math.sqrt(1.0 - c2 * c2)
    sols: list[StdSolution] = []
    for label, s in (("elbow_down", s2), ("elbow_up", -s2)):
        k1 = l1 + l2 * c2
        k2 = l2 * s
        theta1 = math.atan2(y * k1 - x * k2, x * k1 + y * k2)
        sols.append((label, theta1, math.atan2(s, c2)))
    return "regular", sols
