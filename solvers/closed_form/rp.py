r"""Closed-form IK of the RP arm (revolute, then a slider along the rotated link).

With :math:`a` the revolute joint's length, :math:`b` the slider's tip offset
and :math:`r = \sqrt{x^2 + y^2}` [m], the tip is at
:math:`(a + d + b)(\cos\theta, \sin\theta)`, so

.. math::

    \text{forward: } \theta = \operatorname{atan2}(y, x),\ d = r - a - b; \qquad
    \text{reverse: } \theta = \operatorname{atan2}(y, x) + \pi,\ d = -r - a - b .

For :math:`a = b = 0` forward is :math:`d \ge 0` and reverse :math:`d < 0`;
reverse is legal only where the slider range admits it. At :math:`r = 0`
every :math:`\theta` works: the target is singular.
"""

from __future__ import annotations

import math

#: Distance from the origin under which an RP target is singular [m].
ORIGIN_TOL = 1e-12


def rp_standard(
    x: float, y: float, a: float, b: float
) -> tuple[bool, list[tuple[str, float, float]]]:
    """Standard-coordinate solutions ``(singular, [(label, θ [rad], d [m]), ...])``."""
    r = math.hypot(x, y)
    if r <= ORIGIN_TOL:
        return True, [("forward", 0.0, -(a + b))]
    theta = math.atan2(y, x)
    back = theta - math.pi if theta > 0.0 else theta + math.pi
    return False, [("forward", theta, r - a - b), ("reverse", back, -r - a - b)]
