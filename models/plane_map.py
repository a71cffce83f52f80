r"""The map between a chain's model coordinates and its standard planar form.

The closed-form solvers work on a *standard* planar chain: base at the origin
of the 2-D frame, link :math:`i` of length :math:`l_i`, relative angles
:math:`\theta_i`, so that for an RR chain

.. math::

    x = l_1 \cos\theta_1 + l_2 \cos(\theta_1 + \theta_2), \quad
    y = l_1 \sin\theta_1 + l_2 \sin(\theta_1 + \theta_2), \quad
    \varphi = \textstyle\sum_i \theta_i .

A model joint coordinate :math:`q_i` relates to it by
:math:`\theta_i = s_i q_i + o_i` (revolute; :math:`s_i = \pm 1` is the sign of
the joint axis along the plane normal, :math:`o_i` [rad] the angle between
successive links in the zero configuration) and :math:`d_i = q_i`
(prismatic). Programmatic chains lie in the XY plane with axes about +Z: every
:math:`s_i = 1`, :math:`o_i = 0`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ikcompare.models.arrays import FloatArray


def _vec(values: tuple[float, ...] | list[float] | FloatArray) -> FloatArray:
    return np.asarray(values, dtype=np.float64)


@dataclass(frozen=True)
class PlaneMap:
    """Plane of a chain in the world frame, and the joint-coordinate map.

    Attributes:
        origin: World position of the first joint's axis in the plane [m].
        e1: World direction of the 2-D x axis (unit).
        e2: World direction of the 2-D y axis (unit), ``normal = e1 × e2``.
        normal: Plane normal (unit); revolute axes are ±normal.
        signs: :math:`s_i`, one per joint (+1 for prismatic joints).
        offsets: :math:`o_i` [rad], one per joint (0 for prismatic joints).
        tip_axis: Tip-frame vector that equals ``e1`` in the zero configuration.
        tip_angle: Angle of the last link in the zero configuration [rad].
        description: Human-readable statement of the plane (for reports).
    """

    origin: FloatArray = field(default_factory=lambda: _vec([0.0, 0.0, 0.0]))
    e1: FloatArray = field(default_factory=lambda: _vec([1.0, 0.0, 0.0]))
    e2: FloatArray = field(default_factory=lambda: _vec([0.0, 1.0, 0.0]))
    normal: FloatArray = field(default_factory=lambda: _vec([0.0, 0.0, 1.0]))
    signs: tuple[float, ...] = ()
    offsets: tuple[float, ...] = ()
    tip_axis: FloatArray = field(default_factory=lambda: _vec([1.0, 0.0, 0.0]))
    tip_angle: float = 0.0
    description: str = "XY plane, joint axes about +Z"

    @staticmethod
    def xy(n_joints: int) -> PlaneMap:
        """The map of a programmatic chain: XY plane, every axis about +Z."""
        return PlaneMap(signs=(1.0,) * n_joints, offsets=(0.0,) * n_joints)

    def to_standard(self, q: FloatArray, revolute: tuple[bool, ...]) -> FloatArray:
        r"""Standard coordinates :math:`\theta_i = s_i q_i + o_i` of model coordinates ``q``."""
        out = np.array(q, dtype=np.float64)
        for i, rev in enumerate(revolute):
            if rev:
                out[i] = self.signs[i] * out[i] + self.offsets[i]
        return out

    def from_standard(self, theta: FloatArray, revolute: tuple[bool, ...]) -> FloatArray:
        r"""Model coordinates :math:`q_i = s_i (\theta_i - o_i)` of standard coordinates."""
        out = np.array(theta, dtype=np.float64)
        for i, rev in enumerate(revolute):
            if rev:
                out[i] = self.signs[i] * (out[i] - self.offsets[i])
        return out

    def to_plane(self, point: FloatArray) -> tuple[float, float, float]:
        """``(x, y, off)``: a world point's 2-D coordinates [m] and its distance off the plane."""
        d = np.asarray(point, dtype=np.float64) - self.origin
        return float(d @ self.e1), float(d @ self.e2), float(d @ self.normal)

    def to_world(self, x: float, y: float) -> FloatArray:
        """The world point [m] of 2-D coordinates ``(x, y)``."""
        out: FloatArray = self.origin + x * self.e1 + y * self.e2
        return out

    def projector(self) -> FloatArray:
        r"""The 3×6 matrix mapping a LOCAL_WORLD_ALIGNED frame Jacobian to (x, y, φ) rows.

        .. math:: J_{2D} = \begin{bmatrix} e_1^T & 0 \\ e_2^T & 0 \\ 0 & n^T \end{bmatrix} J
        """
        proj = np.zeros((3, 6))
        proj[0, :3] = self.e1
        proj[1, :3] = self.e2
        proj[2, 3:] = self.normal
        return proj
