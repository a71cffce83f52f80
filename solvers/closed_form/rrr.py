r"""Closed-form IK of the RRR arm for a pose target (x, y, φ), by the wrist centre.

The wrist centre :math:`w = (x - l_3\cos\varphi,\ y - l_3\sin\varphi)` [m] is an
RR problem in :math:`l_1, l_2` (:mod:`closed_form_rr`); then
:math:`\theta_3 = \varphi - \theta_1 - \theta_2` [rad]. Branch labels, the
annulus, boundary and singular cases are those of the wrist-centre RR problem.
"""

from __future__ import annotations

import math

from ikcompare.solvers.closed_form.rr import rr_standard
from ikcompare.solvers.core.angles import wrap


def rrr_pose_standard(
    x: float, y: float, phi: float, l1: float, l2: float, l3: float
) -> tuple[str, list[tuple[str, float, float, float]]]:
    """Standard-coordinate solutions ``(kind, [(label, θ1, θ2, θ3), ...])`` [rad]."""
    wx = x - l3 * math.cos(phi)
    wy = y - l3 * math.sin(phi)
    kind, sols = rr_standard(wx, wy, l1, l2)
    return kind, [(lab, t1, t2, wrap(phi - t1 - t2)) for lab, t1, t2 in sols]
