r"""Planar chains from URDF files.

A URDF chain is the serial path from the model root to a named tip frame. Its
*active* joints (default: every movable joint on that path) are kept; every
other joint is locked (default at 0) with :func:`pinocchio.buildReducedModel`.
The reduced chain is planar when all active joints are revolute with parallel
axes. Then, in the zero configuration :math:`q = 0`:

* the plane normal :math:`n` is the first joint's axis up to sign, and the
  2-D axes :math:`e_1, e_2` are the two world axes least aligned with
  :math:`n`, projected on the plane, with :math:`n = e_1 \times e_2`;
* the origin is the first joint's axis in that plane;
* joint :math:`i` has sign :math:`s_i = \operatorname{sign}(a_i \cdot n)`;
  link :math:`i` is the in-plane vector from joint :math:`i` to the next joint
  (or the tip), of length :math:`l_i` and angle :math:`\alpha_i`, and the
  offsets are :math:`o_1 = \alpha_1`, :math:`o_i = \alpha_i - \alpha_{i-1}`.

Limit rule: a revolute joint whose URDF range is empty (lower = upper, as in
``double_pendulum*.urdf``) would lock the joint; ikcompare warns and uses
[-π, π] instead. Pass explicit limits to override.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

from ikcompare.models.chain import Chain
from ikcompare.models.exceptions import IKCompareWarning, NotPlanarError
from ikcompare.models.frames import EE_FRAME
from ikcompare.models.joint import REVOLUTE, Joint
from ikcompare.models.plane_map import FloatArray, PlaneMap
from ikcompare.models.urdf_model import UrdfSource, continuous_joints, reduce_urdf

#: Largest sine of the angle between two joint axes still called parallel.
PARALLEL_TOL = 1e-9
#: Shortest in-plane link kept [m].
MIN_LINK = 1e-9
EMPTY_RANGE_RULE = (-math.pi, math.pi)


def _plane_axes(normal: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    order = np.argsort(np.abs(normal), kind="stable")
    axes = np.eye(3)
    e1 = axes[order[0]] - (axes[order[0]] @ normal) * normal
    e1 /= np.linalg.norm(e1)
    e2 = axes[order[1]] - (axes[order[1]] @ normal) * normal - (axes[order[1]] @ e1) * e1
    e2 /= np.linalg.norm(e2)
    return e1, e2, np.cross(e1, e2)


def _joint_axes(
    path: str, model: pin.Model, data: pin.Data, names: list[str]
) -> tuple[list[FloatArray], list[FloatArray]]:
    """Each active joint's world axis and point at q = 0; refused unless revolute and parallel."""
    axes, points = [], []
    for jid in range(1, model.njoints):
        jac = pin.getJointJacobian(model, data, jid, pin.WORLD)
        col = model.joints[jid].idx_v
        omega = jac[3:, col]
        if np.linalg.norm(omega) < 0.5:
            linear = jac[:3, col]
            kind = (
                "prismatic"
                if np.linalg.norm(linear) >= 0.5
                else "without a usable axis (a zero axis, e.g. axis xyz='0 0 0')"
            )
            raise NotPlanarError(
                f"URDF {path!r}: joint {model.names[jid]!r} is {kind}; URDF chains "
                "support revolute joints only"
            )
        axes.append(omega / np.linalg.norm(omega))
        points.append(data.oMi[jid].translation.copy())
    normal0 = axes[0]
    for nm, axis in zip(names[1:], axes[1:], strict=True):
        sine = float(np.linalg.norm(np.cross(normal0, axis)))
        if sine > PARALLEL_TOL:
            raise NotPlanarError(
                f"URDF {path!r}: joint {nm!r} axis {np.round(axis, 6).tolist()} is not parallel "
                f"to joint {names[0]!r} axis {np.round(normal0, 6).tolist()} "
                f"(angle {math.degrees(math.asin(min(1.0, sine))):.3g} deg); "
                "the chain is not planar"
            )
    return axes, points


def _links(path: str, names: list[str], pts2: list[FloatArray]) -> tuple[list[float], list[float]]:
    """In-plane link lengths [m] and angles [rad] between consecutive joint points and the tip."""
    lengths, angles = [], []
    for i in range(len(names)):
        vec = pts2[i + 1] - pts2[i]
        length = float(np.hypot(vec[0], vec[1]))
        if length < MIN_LINK:
            raise NotPlanarError(
                f"URDF {path!r}: link after joint {names[i]!r} has in-plane length {length:.3g} m; "
                "expected a positive length (choose a tip frame further out)"
            )
        lengths.append(length)
        angles.append(math.atan2(vec[1], vec[0]))
    return lengths, angles


def _joint_limits(
    path: str, model: pin.Model, names: list[str], given: bool, notes: list[str]
) -> list[tuple[float, float]]:
    """Each joint's limits from the URDF, by the limit rule (a note for each rule applied)."""
    out = []
    for i, nm in enumerate(names):
        lo = float(model.lowerPositionLimit[i])
        hi = float(model.upperPositionLimit[i])
        if not given and not lo < hi:
            msg = (
                f"URDF {Path(path).name}: joint {nm!r} has an empty range [{lo:g}, {hi:g}]; "
                f"using [{EMPTY_RANGE_RULE[0]:.6g}, {EMPTY_RANGE_RULE[1]:.6g}] instead "
                "(override with --limits)"
            )
            warnings.warn(msg, IKCompareWarning, stacklevel=3)
            notes.append(msg)
            lo, hi = EMPTY_RANGE_RULE
        if not given and (
            not (math.isfinite(lo) and math.isfinite(hi)) or abs(lo) > 1e6 or abs(hi) > 1e6
        ):
            msg = (
                f"URDF {Path(path).name}: joint {nm!r} has limits [{lo:g}, {hi:g}] beyond "
                f"±1e6 rad (no real limit); using [{EMPTY_RANGE_RULE[0]:.6g}, "
                f"{EMPTY_RANGE_RULE[1]:.6g}], a full circle, instead (override with --limits)"
            )
            warnings.warn(msg, IKCompareWarning, stacklevel=3)
            notes.append(msg)
            lo, hi = EMPTY_RANGE_RULE
        elif given:
            lo, hi = EMPTY_RANGE_RULE  # replaced by the given limits
        out.append((lo, hi))
    return out


def urdf_chain(
    path: str,
    tip: str,
    name: str | None = None,
    active: tuple[str, ...] | None = None,
    locked: tuple[tuple[str, float], ...] = (),
    limits: list[tuple[float, float]] | None = None,
) -> Chain:
    """Derive the planar chain of a URDF (see the module docstring for the rules).

    Raises:
        ChainFileError: the file is missing or malformed, or the tip frame is unknown.
        NotPlanarError: the chain is not a planar RR or RRR chain.
    """
    src = UrdfSource(str(path), tip, active, tuple(locked))
    model, names = reduce_urdf(src)
    if len(names) not in (2, 3):
        raise NotPlanarError(
            f"URDF {path!r}: {len(names)} active joint{'' if len(names) == 1 else 's'} "
            f"{names}; a closed form exists for 2 or 3 revolute joints (choose them with "
            "active joints)"
        )
    data = model.createData()
    pin.computeJointJacobians(model, data, np.zeros(model.nq))
    pin.updateFramePlacements(model, data)
    axes, points = _joint_axes(path, model, data, names)
    e1, e2, normal = _plane_axes(axes[0])
    origin = points[0]
    ee = data.oMf[model.getFrameId(EE_FRAME)]
    pts2 = [np.array([e1 @ (p - origin), e2 @ (p - origin)]) for p in [*points, ee.translation]]
    lengths, angles = _links(path, names, pts2)
    offsets = [angles[0]] + [angles[i] - angles[i - 1] for i in range(1, len(angles))]
    offsets = [math.remainder(o, 2 * math.pi) for o in offsets]
    signs = [1.0 if a @ normal > 0 else -1.0 for a in axes]
    notes: list[str] = [
        f"URDF {Path(path).name}: joint {nm!r} is continuous: read as a full-circle "
        "revolute joint [-π, π] (one coordinate, wrapped; judged modulo 2π)"
        for nm in continuous_joints(str(path))
        if nm in names
    ]
    ranges = _joint_limits(path, model, names, limits is not None, notes)
    joints = [
        Joint(nm, REVOLUTE, lengths[i], lo, hi)
        for i, (nm, (lo, hi)) in enumerate(zip(names, ranges, strict=True))
    ]
    plane = PlaneMap(
        origin=origin,
        e1=e1,
        e2=e2,
        normal=normal,
        signs=tuple(signs),
        offsets=tuple(offsets),
        tip_axis=ee.rotation.T @ e1,
        tip_angle=angles[-1],
        description=(
            f"plane through {np.round(origin, 6).tolist()} "
            f"with normal {np.round(normal, 6).tolist()}; "
            f"2-D x = {np.round(e1, 6).tolist()}, y = {np.round(e2, 6).tolist()} (world)"
        ),
    )
    chain = Chain(
        name=name or Path(path).stem,
        joints=tuple(joints),
        plane=plane,
        source=str(path),
        urdf=src,
        notes=tuple(notes),
    )
    if limits is not None:
        chain = chain.with_limits(limits)
    return chain
