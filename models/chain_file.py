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
import tomllib
from pathlib import Path
from typing import Any

from ikcompare.models.chain import Chain
from ikcompare.models.exceptions import ChainError, ChainFileError
from ikcompare.models.joint import Joint
from ikcompare.models.plane_map import PlaneMap
from ikcompare.models.urdf_chain import urdf_chain


def _limits(value: Any, where: str, path: str) -> tuple[float, float]:
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise ChainFileError(
            f"{path}: {where} limits = {value!r}, expected [lower, upper]", path=path
        )
    return float(value[0]), float(value[1])


def load_chain_file(path: str) -> Chain:
    """Load a chain from a TOML file; raise :class:`ChainFileError` if it is malformed."""
    file = Path(path)
    if not file.is_file():
        raise ChainFileError(f"chain file {path!r} does not exist", path=path)
    try:
        doc = tomllib.loads(file.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ChainFileError(f"chain file {path!r} is not valid TOML: {exc}", path=path) from exc
    name = str(doc.get("name", file.stem))
    if "urdf" in doc:
        if "tip" not in doc:
            raise ChainFileError(f'{path}: a URDF chain needs tip = "FRAME"', path=path)
        urdf = Path(str(doc["urdf"]))
        if not urdf.is_absolute():
            urdf = file.parent / urdf
        limits = None
        if "limits" in doc:
            limits = [_limits(v, f"joint {i + 1}", path) for i, v in enumerate(doc["limits"])]
        active = tuple(doc["active"]) if "active" in doc else None
        return urdf_chain(str(urdf), str(doc["tip"]), name=name, active=active, limits=limits)
    joints_doc = doc.get("joint")
    if not isinstance(joints_doc, list) or not joints_doc:
        raise ChainFileError(
            f'{path}: expected [[joint]] tables (type, length, limits) or urdf = "..."',
            path=path,
        )
    joints = []
    for i, jd in enumerate(joints_doc):
        if not isinstance(jd, dict):
            raise ChainFileError(f"{path}: joint {i + 1} is not a table", path=path)
        unknown = set(jd) - {"name", "type", "length", "limits"}
        if unknown:
            raise ChainFileError(
                f"{path}: joint {i + 1} has unknown keys {sorted(unknown)}; "
                "expected name, type, length, limits",
                path=path,
            )
        jtype = jd.get("type", "revolute")
        default = (-math.pi, math.pi) if jtype == "revolute" else (0.0, 2.0)
        lo, hi = _limits(jd["limits"], f"joint {i + 1}", path) if "limits" in jd else default
        length = jd.get("length", 0.0 if jtype == "prismatic" else None)
        if length is None:
            raise ChainFileError(f"{path}: joint {i + 1} needs a length [m]", path=path)
        try:
            joints.append(Joint(str(jd.get("name", f"joint{i + 1}")), jtype, length, lo, hi))
        except ChainError as exc:
            raise ChainError(f"{path}: {exc}", joint=exc.joint, value=exc.value) from exc
    return Chain(name=name, joints=tuple(joints), plane=PlaneMap.xy(len(joints)), source=str(path))
