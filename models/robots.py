"""Planar chains of the robots shipped by ``example-robot-data``, found by name.

example-robot-data 6 ships data only (no Python module); its URDFs are found
with :mod:`importlib.metadata` under ``cmeel.prefix/share/example-robot-data/robots``.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, replace
from pathlib import Path

from ikcompare.models.chain import Chain
from ikcompare.models.exceptions import ChainFileError
from ikcompare.models.urdf_chain import urdf_chain


@dataclass(frozen=True)
class Robot:
    """A planar (sub-)chain of an example-robot-data robot.

    Attributes:
        urdf: URDF path relative to the ``robots`` folder.
        tip: Tip frame.
        active: Joints kept (None: all on the path); the others are locked at 0.
        summary: One line for ``ikcompare chains``.
    """

    urdf: str
    tip: str
    active: tuple[str, ...] | None
    summary: str


ROBOTS: dict[str, Robot] = {
    "asr_twodof": Robot(
        "asr_twodof_description/urdf/TwoDofs.urdf",
        "Tip",
        None,
        "ASR two-DoF planar arm (RR about Z)",
    ),
    "double_pendulum_simple": Robot(
        "double_pendulum_description/urdf/double_pendulum_simple.urdf",
        "link3",
        None,
        "double pendulum (RR about X, plane YZ; URDF limits 0..0 replaced by ±π)",
    ),
    "ur5": Robot(
        "ur_description/urdf/ur5_robot.urdf",
        "wrist_3_link",
        ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint"),
        "UR5 planar 3R sub-chain (shoulder_lift, elbow, wrist_1; others locked at 0)",
    ),
    "ur5_limited": Robot(
        "ur_description/urdf/ur5_joint_limited_robot.urdf",
        "wrist_3_link",
        ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint"),
        "UR5 (joint-limited URDF) planar 3R sub-chain",
    ),
}


def robots_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise ChainFileError(
            "example-robot-data is not installed; install it with 'pip install example-robot-data'"
        ) from exc
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


def robot_chain(name: str, limits: list[tuple[float, float]] | None = None) -> Chain:
    """The planar chain of robot ``name`` (a key of :data:`ROBOTS`), optionally other limits."""
    robot = ROBOTS[name]
    path = robots_dir() / robot.urdf
    chain = urdf_chain(str(path), robot.tip, name=name, active=robot.active, limits=limits)
    # state the source without this machine's install path (reports diff cleanly)
    return replace(chain, source=f"example-robot-data {robot.urdf} (tip {robot.tip})")
