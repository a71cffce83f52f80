"""Reading a URDF into the reduced Pinocchio model of one serial chain.

The path from the model root to the tip frame; its *active* joints kept, every other
joint locked (:func:`pinocchio.buildReducedModel`); continuous joints read as
revolute joints; the ``ikcompare_tip`` frame added at the tip. Used both to derive a
planar chain (:mod:`urdf_chain`) and to build a URDF chain's model (:mod:`chain_model`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import pinocchio as pin

from ikcompare.models.exceptions import ChainFileError, NotPlanarError
from ikcompare.models.frames import EE_FRAME
from ikcompare.models.quiet import silenced

__all__ = ["UrdfSource", "continuous_joints", "load_urdf_model"]


@dataclass(frozen=True)
class UrdfSource:
    """What to load from a URDF file.

    Attributes:
        path: The URDF file.
        tip: Name of the tip frame.
        active: Names of the joints kept; None for every movable joint on the path.
        locked: Values [rad] or [m] of locked joints, as ``(name, value)`` pairs (default 0).
    """

    path: str
    tip: str
    active: tuple[str, ...] | None = None
    locked: tuple[tuple[str, float], ...] = ()


def continuous_joints(path: str) -> list[str]:
    """The names of the URDF's ``continuous`` joints."""
    try:
        root = ElementTree.fromstring(Path(path).read_bytes())
    except (ElementTree.ParseError, OSError):
        return []
    return [j.get("name", "") for j in root.iter("joint") if j.get("type") == "continuous"]


def _as_revolute(data: bytes) -> str:
    """The URDF text with every ``continuous`` joint written as a revolute joint on [-π, π].

    Pinocchio models a continuous joint with nq = 2 (cos, sin); a revolute joint whose
    range is a full circle is the same joint with one coordinate, wrapped by the
    solvers and judged modulo 2π by the verdict.
    """
    root = ElementTree.fromstring(data)
    for joint in root.iter("joint"):
        if joint.get("type") != "continuous":
            continue
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = ElementTree.SubElement(joint, "limit", {"effort": "0", "velocity": "0"})
        limit.set("lower", repr(-math.pi))
        limit.set("upper", repr(math.pi))
    return ElementTree.tostring(root, encoding="unicode")


def _read_urdf(path: str) -> pin.Model:
    file = Path(path)
    if not file.is_file():
        raise ChainFileError(f"URDF file {path!r} does not exist", path=path)
    try:
        with silenced("stderr"):
            if continuous_joints(path):
                return pin.buildModelFromXML(_as_revolute(file.read_bytes()))
            return pin.buildModelFromUrdf(str(file))
    except (ValueError, RuntimeError, ElementTree.ParseError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ChainFileError(f"URDF file {path!r} is not a valid URDF: {first}", path=path) from exc


def _path_joints(model: pin.Model, tip_frame: int) -> list[int]:
    jid = model.frames[tip_frame].parentJoint
    path = []
    while jid > 0:
        path.append(jid)
        jid = model.parents[jid]
    return path[::-1]


def reduce_urdf(src: UrdfSource) -> tuple[pin.Model, list[str]]:
    """The reduced model (active joints only) with its tip frame; and the active names."""
    full = _read_urdf(src.path)
    if not full.existFrame(src.tip):
        frames = [
            f.name for f in full.frames if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
        ]
        raise ChainFileError(
            f"URDF {src.path!r} has no frame {src.tip!r}; expected one of {', '.join(frames)}",
            path=src.path,
        )
    tip_id = full.getFrameId(src.tip)
    on_path = [full.names[j] for j in _path_joints(full, tip_id)]
    active = list(src.active) if src.active is not None else on_path
    for name in active:
        if name not in on_path:
            raise ChainFileError(
                f"URDF {src.path!r}: joint {name!r} is not on the path to {src.tip!r}; "
                f"expected some of {', '.join(on_path)}",
                path=src.path,
            )
        jm = full.joints[full.getJointId(name)]
        if jm.nq != 1:
            raise NotPlanarError(
                f"URDF {src.path!r}: joint {name!r} ({jm.shortname()}) has nq = {jm.nq}; "
                "only 1-DoF revolute joints are supported (continuous joints are not)"
            )
    locked_values = dict(src.locked)
    for name in locked_values:
        if not full.existJointName(name):
            raise ChainFileError(f"URDF {src.path!r}: no joint {name!r} to lock", path=src.path)
    q_ref = pin.neutral(full)
    lock_ids = []
    for jid in range(1, full.njoints):
        name = full.names[jid]
        if name in active:
            continue
        lock_ids.append(jid)
        if name in locked_values:
            jm = full.joints[jid]
            if jm.nq != 1:
                raise ChainFileError(f"URDF {src.path!r}: cannot lock {name!r} (nq = {jm.nq})")
            q_ref[jm.idx_q] = float(locked_values[name])
    model = pin.buildReducedModel(full, lock_ids, q_ref) if lock_ids else full
    tip = model.frames[model.getFrameId(src.tip)]
    if model.existFrame(EE_FRAME):
        raise ChainFileError(
            f"URDF {src.path!r} already has a frame {EE_FRAME!r}, the name ikcompare gives "
            "its tip frame; rename it",
            path=src.path,
        )
    model.addFrame(
        pin.Frame(
            EE_FRAME,
            tip.parentJoint,
            model.getFrameId(src.tip),
            tip.placement,
            pin.FrameType.OP_FRAME,
        )
    )
    names = [model.names[j] for j in range(1, model.njoints)]
    return model, names


def load_urdf_model(src: UrdfSource) -> pin.Model:
    """Load the reduced Pinocchio model of a URDF chain, with its ``ikcompare_tip`` frame."""
    return reduce_urdf(src)[0]
