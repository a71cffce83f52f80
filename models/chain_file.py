"""Chain files in TOML.

.. code-block:: toml

    name = "my_rr"          # optional, default: the file stem
    [[joint]]
    type = "revolute"       # or "prismatic"
    length = 1.0            # [m]
    limits = [-3.1416, 3.1416]
    [[joint]]
    type = "revolute"
    length = 0.7
    limits = [0.1, 2.6]

A URDF chain can be described too: ``urdf = "arm.urdf"`` (relative to the
file), ``tip = "tool"``, optional ``active = [...]`` and ``limits = [[lo, hi], ...]``.
"""

from __future__ import annotations

import math
from pathlib import Path

from ikcompare.models.chain import Chain
from ikcompare.models.exceptions import ChainError, ChainFileError
from ikcompare.models.joint import Joint
from ikcompare.models.plane_map import PlaneMap
from ikcompare.models.toml_fields import Fields, parse_toml
from ikcompare.models.urdf_chain import urdf_chain

#: Keys of a chain file, and of one of its joints.
KEYS = ("name", "joint", "urdf", "tip", "active", "limits")
JOINT_KEYS = ("name", "type", "length", "limits")


def load_chain_file(path: str) -> Chain:
    """Load a chain from a TOML file; raise :class:`ChainFileError` if it is malformed.

    Every key is typed and an unknown key (a typo such as ``lenghts``) is an error.
    """
    file = Path(path)
    if not file.is_file():
        raise ChainFileError(f"chain file {path!r} does not exist", path=path)
    doc = parse_toml(file.read_bytes(), path, ChainFileError, "chain file")
    top = Fields(doc, f"chain file {path!r}", ChainFileError)
    top.allow(KEYS)
    name = top.label("name", default=file.stem)
    if top.has("urdf"):
        if top.has("joint"):
            raise ChainFileError(f"{path}: give [[joint]] tables or urdf = ..., not both")
        tip = top.string("tip")
        urdf = Path(top.string("urdf"))
        if not urdf.is_absolute():
            urdf = file.parent / urdf
        limits = top.pairs("limits")
        active = top.strings("active")
        return urdf_chain(
            str(urdf), tip, name=name, active=active, limits=list(limits) if limits else None
        )
    for key in ("tip", "active", "limits"):
        if top.has(key):
            raise ChainFileError(
                f"{path}: {key} belongs to a URDF chain (urdf = ...); a [[joint]] chain sets "
                "limits per joint"
            )
    joints_doc = doc.get("joint")
    if not isinstance(joints_doc, list) or not joints_doc:
        raise ChainFileError(
            f'{path}: expected [[joint]] tables (type, length, limits) or urdf = "..."',
            path=path,
        )
    joints = []
    for i, jd in enumerate(joints_doc):
        f = Fields(jd, f"{path}: joint {i + 1}", ChainFileError)
        f.allow(JOINT_KEYS)
        jtype = f.string("type", default="revolute", choices=("revolute", "prismatic"))
        default = (-math.pi, math.pi) if jtype == "revolute" else (0.0, 2.0)
        limits = f.pair("limits")
        lo, hi = limits if limits is not None else default
        length = f.number("length")
        if length is None:
            if jtype != "prismatic":
                raise ChainFileError(f"{path}: joint {i + 1} needs a length [m]", path=path)
            length = 0.0
        try:
            joints.append(Joint(f.label("name", default=f"joint{i + 1}"), jtype, length, lo, hi))
        except ChainError as exc:
            raise ChainError(f"{path}: {exc}", joint=exc.joint, value=exc.value) from exc
    return Chain(name=name, joints=tuple(joints), plane=PlaneMap.xy(len(joints)), source=str(path))
