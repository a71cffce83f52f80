r"""A chain's Pinocchio model, with forward kinematics and the planar Jacobian.

Forward kinematics of the ``ikcompare_tip`` frame in the chain's 2-D frame:

.. math::

    x = e_1 \cdot (p(q) - o), \quad y = e_2 \cdot (p(q) - o), \quad
    \varphi = \varphi_0 + \operatorname{atan2}(e_2 \cdot R(q) u,\; e_1 \cdot R(q) u)

with :math:`p, R` the ``ikcompare_tip`` placement from Pinocchio [m], :math:`o, e_1, e_2`
the plane (:class:`PlaneMap`), :math:`u` the tip-frame vector equal to
:math:`e_1` at :math:`q = 0` and :math:`\varphi_0` the last link's angle at
:math:`q = 0` [rad]. The Jacobian rows are those of the ``LOCAL_WORLD_ALIGNED``
frame Jacobian projected on :math:`e_1, e_2` (linear) and :math:`n` (angular).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ikcompare.models.exceptions import ChainError
from ikcompare.models.frames import EE_FRAME
from ikcompare.models.plane_map import FloatArray, PlaneMap

if TYPE_CHECKING:  # a chain builds its model (Chain.build): the runtime import goes one way
    from ikcompare.models.chain import Chain

#: The tip frame ikcompare adds to every model (a name no URDF is expected to use).


@dataclass
class ChainModel:
    """A built chain: Pinocchio model and data, ``ikcompare_tip`` frame id and plane map.

    Attributes:
        chain: The chain description.
        model: The Pinocchio model (position limits set from the chain).
        data: A Pinocchio data for ``model``; overwritten by every call.
        frame_id: Index of the ``ikcompare_tip`` frame.
        plane: The chain's plane map.
    """

    chain: Chain
    model: pin.Model
    data: pin.Data
    frame_id: int
    plane: PlaneMap
    #: The chain's limits [rad] or [m] and full-circle joints as arrays, read in every
    #: solve (``chain.lower`` builds a new array on each call).
    lower: FloatArray = field(init=False, repr=False, compare=False)
    upper: FloatArray = field(init=False, repr=False, compare=False)
    full_circle: np.ndarray = field(init=False, repr=False, compare=False)
    #: Solvers prepared by :func:`ikcompare.solvers.solver.run_solver` on this model, by
    #: (spec, options); they live as long as the model.
    solver_cache: dict[tuple[str, tuple[tuple[str, Any], ...]], Any] = field(
        init=False, repr=False, compare=False
    )
    #: Objects the solvers derive once from this model, by name (its planar kinematics).
    derived: dict[str, Any] = field(init=False, repr=False, compare=False)
    # the plane as floats and the Jacobian projector, for the per-call FK
    _proj: FloatArray = field(init=False, repr=False, compare=False)
    _xy: bool = field(init=False, repr=False, compare=False)
    _e1: list[float] = field(init=False, repr=False, compare=False)
    _e2: list[float] = field(init=False, repr=False, compare=False)
    _n: list[float] = field(init=False, repr=False, compare=False)
    _o: list[float] = field(init=False, repr=False, compare=False)
    _u: list[float] = field(init=False, repr=False, compare=False)
    _axes: bool = field(init=False, repr=False, compare=False)  # e1, e2, u: signed unit axes

    @staticmethod
    def from_chain(chain: Chain) -> ChainModel:
        """Build the model of a programmatic chain or load the URDF of a URDF chain."""
        if chain.urdf is not None:
            from ikcompare.models.urdf_model import load_urdf_model

            model = load_urdf_model(chain.urdf)
        else:
            model = _build_programmatic(chain)
        model.lowerPositionLimit = chain.lower.copy()
        model.upperPositionLimit = chain.upper.copy()
        frame_id = model.getFrameId(EE_FRAME)
        return ChainModel(chain, model, model.createData(), frame_id, chain.plane)

    @property
    def nq(self) -> int:
        """Number of configuration variables."""
        return int(self.model.nq)

    def fk(self, q: FloatArray) -> tuple[float, float, float]:
        """End-effector (x [m], y [m], φ [rad]) of ``q`` in the chain's 2-D frame.

        Raises:
            ChainError: ``q`` is not one real value per joint (Pinocchio's own message
                would be its C++ assertion).
        """
        pin.forwardKinematics(self.model, self.data, self._configurations(q, 1))
        oMf = pin.updateFramePlacement(self.model, self.data, self.frame_id)
        if self._axes:
            return self._project_axes(oMf.homogeneous.tolist())
        return self._project(oMf.translation, oMf.rotation)

    def _configurations(self, q: Any, ndim: int) -> FloatArray:
        """``q`` as float64 of shape (nq,) (``ndim`` 1) or (N, nq) (2), else a ChainError."""
        try:
            arr = np.asarray(q, dtype=np.float64)
        except (TypeError, ValueError):
            arr = None
        nq = self.model.nq
        if arr is None or arr.ndim != ndim or arr.shape[-1] != nq:
            shape = "not real numbers" if arr is None else f"shape {arr.shape}"
            want = f"({nq},)" if ndim == 1 else f"(N, {nq})"
            raise ChainError(
                f"q: {shape}; expected {want}, one value per joint of {self.chain.name!r}"
            )
        return arr

    def _project_axes(self, h: list[list[float]]) -> tuple[float, float, float]:
        """:meth:`_project` in floats, for a plane of signed unit axes (``_axes``): its bits.

        Each dot product with a unit axis has one nonzero term at most, so it is that term
        exactly, or +0.0 when every term is a zero; numpy's dot and matrix-vector product
        sum from +0.0, and so does each sum here (``0.0 + …``).
        """
        (a1, a2, a3), (b1, b2, b3) = self._e1, self._e2
        o1, o2, o3 = self._o
        u1, u2, u3 = self._u
        (h00, h01, h02, h03), (h10, h11, h12, h13), (h20, h21, h22, h23) = h[0], h[1], h[2]
        d1, d2, d3 = h03 - o1, h13 - o2, h23 - o3
        v1 = 0.0 + h00 * u1 + h01 * u2 + h02 * u3
        v2 = 0.0 + h10 * u1 + h11 * u2 + h12 * u3
        v3 = 0.0 + h20 * u1 + h21 * u2 + h22 * u3
        phi = self.plane.tip_angle + math.atan2(
            0.0 + b1 * v1 + b2 * v2 + b3 * v3, 0.0 + a1 * v1 + a2 * v2 + a3 * v3
        )
        return 0.0 + a1 * d1 + a2 * d2 + a3 * d3, 0.0 + b1 * d1 + b2 * d2 + b3 * d3, phi

    def fk_many(self, q: FloatArray) -> FloatArray:
        """(N, 3) :meth:`fk` of (N, nq) configurations: Pinocchio per row, projection vectorised.

        Raises:
            ChainError: ``q`` is not (N, nq) real values.
        """
        q = self._configurations(q, 2)
        m = q.shape[0]
        placements = np.empty((m, 4, 4))  # one copy per row: the 4 × 4 homogeneous matrix
        model, data, fid = self.model, self.data, self.frame_id
        fk, place = pin.forwardKinematics, pin.updateFramePlacement
        for i, qi in enumerate(q):
            fk(model, data, qi)
            placements[i] = place(model, data, fid).homogeneous
        pos, rot = placements[:, :3, 3], placements[:, :3, :3]
        pl = self.plane
        d = pos - pl.origin
        v = rot @ pl.tip_axis
        out = np.empty((m, 3))
        out[:, 0] = d @ pl.e1
        out[:, 1] = d @ pl.e2
        out[:, 2] = pl.tip_angle + np.arctan2(v @ pl.e2, v @ pl.e1)
        return out

    def _project(self, p: FloatArray, rot: FloatArray) -> tuple[float, float, float]:
        pl = self.plane
        d = p - pl.origin
        v = rot @ pl.tip_axis
        phi = pl.tip_angle + math.atan2(float(pl.e2 @ v), float(pl.e1 @ v))
        return float(pl.e1 @ d), float(pl.e2 @ d), phi

    def fk_jacobian(self, q: FloatArray) -> tuple[tuple[float, float, float], FloatArray]:
        """FK (x, y, φ) and the 3×nq planar Jacobian d(x, y, φ)/dq at ``q``."""
        q = np.asarray(q, dtype=np.float64)
        jac6 = pin.computeFrameJacobian(
            self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        oMf = pin.updateFramePlacement(self.model, self.data, self.frame_id)
        return self._project(oMf.translation, oMf.rotation), self._proj @ jac6

    def fk_jacobian_lists(self, q: FloatArray) -> tuple[list[float], list[list[float]]]:
        """FK ``[x, y, φ]`` and the planar Jacobian rows as Python floats (the fast path).

        Same values as :meth:`fk_jacobian`; lists avoid numpy's per-call
        overhead on 2×2 and 3×3 arithmetic in the solvers' inner loops.
        """
        jac6 = pin.computeFrameJacobian(
            self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        h = pin.updateFramePlacement(self.model, self.data, self.frame_id).homogeneous.tolist()
        j = jac6.tolist()
        if self._xy:
            fk = [h[0][3], h[1][3], math.atan2(h[1][0], h[0][0])]
            return fk, [j[0], j[1], j[5]]
        (a1, a2, a3), (b1, b2, b3), (n1, n2, n3) = self._e1, self._e2, self._n
        o1, o2, o3 = self._o
        d1, d2, d3 = h[0][3] - o1, h[1][3] - o2, h[2][3] - o3
        u1, u2, u3 = self._u
        v = [h[r][0] * u1 + h[r][1] * u2 + h[r][2] * u3 for r in range(3)]
        phi = self.plane.tip_angle + math.atan2(
            b1 * v[0] + b2 * v[1] + b3 * v[2], a1 * v[0] + a2 * v[1] + a3 * v[2]
        )
        fk = [a1 * d1 + a2 * d2 + a3 * d3, b1 * d1 + b2 * d2 + b3 * d3, phi]
        cols = range(len(j[0]))
        rows = [
            [a1 * j[0][c] + a2 * j[1][c] + a3 * j[2][c] for c in cols],
            [b1 * j[0][c] + b2 * j[1][c] + b3 * j[2][c] for c in cols],
            [n1 * j[3][c] + n2 * j[4][c] + n3 * j[5][c] for c in cols],
        ]
        return fk, rows

    def __post_init__(self) -> None:
        """Cache the Jacobian projector, the plane as floats and the limits."""
        pl = self.plane
        self._proj = pl.projector()
        self._xy = bool(
            np.array_equal(pl.origin, [0.0, 0.0, 0.0])
            and np.array_equal(pl.e1, [1.0, 0.0, 0.0])
            and np.array_equal(pl.e2, [0.0, 1.0, 0.0])
            and np.array_equal(pl.tip_axis, [1.0, 0.0, 0.0])
            and pl.tip_angle == 0.0
        )
        self._e1 = [float(v) for v in pl.e1]
        self._e2 = [float(v) for v in pl.e2]
        self._n = [float(v) for v in pl.normal]
        self._o = [float(v) for v in pl.origin]
        self._u = [float(v) for v in pl.tip_axis]
        self._axes = all(
            sorted(abs(v) for v in w) == [0.0, 0.0, 1.0] for w in (self._e1, self._e2, self._u)
        )
        self.lower = self.chain.lower
        self.upper = self.chain.upper
        self.full_circle = np.array(self.chain.full_circle, dtype=bool)
        self.solver_cache = {}
        self.derived = {}


def _build_programmatic(chain: Chain) -> pin.Model:
    """Build a chain in the XY plane: revolute joints about +Z, sliders along the link."""
    model = pin.Model()
    model.name = chain.name
    parent = 0
    placement = pin.SE3.Identity()
    frame_parent = 0
    for joint in chain.joints:
        jmodel = pin.JointModelRZ() if joint.is_revolute else pin.JointModelPX()
        jid = model.addJoint(parent, jmodel, placement, joint.name)
        frame_parent = model.addJointFrame(jid, frame_parent)
        model.appendBodyToJoint(jid, pin.Inertia.Zero(), pin.SE3.Identity())
        parent = jid
        placement = pin.SE3(np.eye(3), np.array([joint.length, 0.0, 0.0]))
    model.addFrame(pin.Frame(EE_FRAME, parent, frame_parent, placement, pin.FrameType.OP_FRAME))
    return model
