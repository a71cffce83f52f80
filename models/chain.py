r"""A validated planar chain: the joints, their links and limits, and its plane.

Supported joint sequences (topologies) are those with a closed form:

* ``RP``: a revolute joint then a slider along the rotated link,
  :math:`(x, y) = (a + d + b)(\cos\theta, \sin\theta)` with :math:`a` the
  revolute joint's length and :math:`b` the prismatic joint's offset [m];
* ``RR``: two revolute joints, links :math:`l_1, l_2` [m];
* ``RRR``: three revolute joints, links :math:`l_1, l_2, l_3` [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.exceptions import ChainError
from ikcompare.models.joint import PRISMATIC, REVOLUTE, Joint
from ikcompare.models.plane_map import FloatArray, PlaneMap

if TYPE_CHECKING:
    from ikcompare.models.chain_model import ChainModel
    from ikcompare.models.urdf_model import UrdfSource

TOPOLOGIES = ("RP", "RR", "RRR")


@dataclass(frozen=True)
class CompiledChain:
    """A chain's numbers as plain Python lists (see :attr:`Chain.compiled`)."""

    topology: str
    lengths: list[float]
    lower: list[float]
    upper: list[float]
    revolute: list[bool]
    signs: list[float]
    offsets: list[float]


@dataclass(frozen=True)
class Chain:
    """A planar serial chain with a closed-form IK.

    Attributes:
        name: Chain name (preset name, robot name or file stem).
        joints: The joints from base to tip.
        plane: The plane of the chain and the model ↔ standard coordinate map.
        source: Where the chain came from (``preset``, a TOML path, a URDF path).
        urdf: For URDF chains, what to load; None for programmatic chains.
        notes: Warnings raised while building the chain (e.g. a limit rule applied).
    """

    name: str
    joints: tuple[Joint, ...]
    plane: PlaneMap = field(default_factory=PlaneMap)
    source: str = "preset"
    urdf: UrdfSource | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        """Validate the joint sequence and lengths; raise :class:`ChainError`."""
        if not isinstance(self.joints, tuple):
            object.__setattr__(self, "joints", tuple(self.joints))
        topo = self.topology
        if topo not in TOPOLOGIES:
            raise ChainError(
                f"chain {self.name!r}: unsupported joint sequence {topo!r}; "
                f"expected one of {', '.join(TOPOLOGIES)} (R = revolute, P = prismatic)",
                value=topo,
            )
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ChainError(f"chain {self.name!r}: joint names {names} are not unique")
        for i, joint in enumerate(self.joints):
            followed_by_slider = i + 1 < len(self.joints) and self.joints[i + 1].type == PRISMATIC
            if joint.is_revolute and not followed_by_slider and joint.length <= 0.0:
                raise ChainError(
                    f"joint {joint.name!r}: length = {joint.length!r} m must be positive",
                    joint=joint.name,
                    value=joint.length,
                )
        if not self.plane.signs:
            object.__setattr__(self, "plane", PlaneMap.xy(len(self.joints)))
        if len(self.plane.signs) != len(self.joints):
            raise ChainError(f"chain {self.name!r}: plane map has the wrong number of joints")

    # -- shape -----------------------------------------------------------------
    @property
    def topology(self) -> str:
        """Joint sequence, e.g. ``"RR"``."""
        return "".join("R" if j.type == REVOLUTE else "P" for j in self.joints)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def revolute(self) -> tuple[bool, ...]:
        """Per joint, whether it is revolute."""
        return tuple(j.is_revolute for j in self.joints)

    @property
    def lengths(self) -> FloatArray:
        """Link lengths (prismatic: tip offset) [m]."""
        return np.array([j.length for j in self.joints])

    @property
    def lower(self) -> FloatArray:
        """Lower position limits [rad] or [m]."""
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> FloatArray:
        """Upper position limits [rad] or [m]."""
        return np.array([j.upper for j in self.joints])

    @property
    def full_circle(self) -> tuple[bool, ...]:
        """Per joint, whether its limit range spans 2π or more."""
        return tuple(j.full_circle for j in self.joints)

    @property
    def reach(self) -> float:
        """Largest distance of the tip from the base over the joint limits [m]."""
        if self.topology == "RP":
            a, b = self.joints[0].length, self.joints[1].length
            return max(abs(a + b + self.joints[1].lower), abs(a + b + self.joints[1].upper))
        return float(sum(j.length for j in self.joints))

    @cached_property
    def compiled(self) -> CompiledChain:
        """The chain's numbers as Python floats, for the scalar closed form's hot path."""
        return CompiledChain(
            topology=self.topology,
            lengths=[j.length for j in self.joints],
            lower=[j.lower for j in self.joints],
            upper=[j.upper for j in self.joints],
            revolute=[j.is_revolute for j in self.joints],
            signs=list(self.plane.signs),
            offsets=list(self.plane.offsets),
        )

    # -- variants --------------------------------------------------------------
    def with_lengths(self, lengths: list[float] | tuple[float, ...]) -> Chain:
        """Copy with new link lengths [m] (one per joint)."""
        if self.urdf is not None:
            raise ChainError(
                f"chain {self.name!r}: lengths of a URDF chain come from its URDF; "
                "--lengths applies to presets and chain files only",
                value=list(lengths),
            )
        if isinstance(lengths, str | bytes) or not all(
            isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
            for v in lengths
        ):
            raise ChainError(
                f"chain {self.name!r}: lengths {lengths!r}: expected {self.n} numbers [m]",
                value=lengths,
            )
        if len(lengths) != self.n:
            raise ChainError(
                f"chain {self.name!r}: {len(lengths)} lengths given {list(lengths)}, "
                f"expected {self.n} (one per joint)",
                value=list(lengths),
            )
        joints = tuple(
            Joint(j.name, j.type, float(v), j.lower, j.upper)
            for j, v in zip(self.joints, lengths, strict=True)
        )
        return replace(self, joints=joints)

    def with_limits(self, limits: list[tuple[float, float]]) -> Chain:
        """Copy with new limits, one ``(lower, upper)`` per joint [rad] or [m]."""
        if not isinstance(limits, (list, tuple)) or not all(
            isinstance(p, (list, tuple, np.ndarray)) and len(p) == 2 for p in limits
        ):
            raise ChainError(
                f"chain {self.name!r}: limits = {limits!r}: expected one (lower, upper) pair "
                "per joint",
                value=limits,
            )
        if len(limits) != self.n:
            raise ChainError(
                f"chain {self.name!r}: {len(limits)} limits given, expected {self.n} "
                "(one lo:hi per joint, in order)",
                value=list(limits),
            )
        joints = tuple(
            Joint(j.name, j.type, j.length, lo, hi)
            for j, (lo, hi) in zip(self.joints, limits, strict=True)
        )
        return replace(self, joints=joints)

    # -- models ----------------------------------------------------------------
    @cached_property
    def key(self) -> tuple[object, ...]:
        """The chain's value as a hashable tuple: equal for equal chains (caches key on it).

        Name, source, URDF source, joints (type, length, limits) and the plane map; two
        chains with one key build the same model. Computed once per chain (it is frozen).
        """
        pl = self.plane
        plane = (
            *pl.origin.tolist(), *pl.e1.tolist(), *pl.e2.tolist(), *pl.normal.tolist(),
            pl.signs, pl.offsets, *pl.tip_axis.tolist(), pl.tip_angle,
        )  # fmt: skip
        joints = tuple((j.name, j.type, j.length, j.lower, j.upper) for j in self.joints)
        return (self.name, self.source, self.urdf, joints, plane)

    def build(self) -> ChainModel:
        """Build the Pinocchio model of the chain, with an ``ikcompare_tip`` frame at the tip."""
        from ikcompare.models.chain_model import ChainModel

        return ChainModel.from_chain(self)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready description (the ``chain`` entry of ``solve --json``)."""
        return {
            "name": self.name,
            "topology": self.topology,
            "source": self.source,
            "plane": self.plane.description,
            "joints": [j.to_dict() for j in self.joints],
        }

    def describe(self) -> str:
        """One line: name, topology, lengths and limits."""
        parts = []
        for j in self.joints:
            unit = "rad" if j.is_revolute else "m"
            parts.append(
                f"{j.name}({j.type[0].upper()}, l={j.length:g} m, "
                f"[{j.lower:g}, {j.upper:g}] {unit})"
            )
        return f"{self.name} [{self.topology}] " + " ".join(parts)


def make_chain(
    name: str,
    types: str,
    lengths: list[float],
    limits: list[tuple[float, float]] | None = None,
) -> Chain:
    """Build a programmatic chain in the XY plane.

    Args:
        name: Chain name.
        types: Joint sequence, e.g. ``"RR"``.
        lengths: One length per joint [m].
        limits: One ``(lower, upper)`` per joint; default ±π for revolute joints
            and [0, 2] m for prismatic joints.
    """
    if not isinstance(name, str) or not name:
        raise ChainError(f"chain name {name!r}: expected a non-empty string", value=name)
    if not isinstance(types, str):
        raise ChainError(f"chain {name!r}: joint sequence {types!r}: expected e.g. 'RR'")
    if isinstance(lengths, (str, bytes)) or not hasattr(lengths, "__len__"):
        raise ChainError(
            f"chain {name!r}: lengths = {lengths!r}: expected a list of numbers [m]",
            value=lengths,
        )
    if len(types) != len(lengths):
        raise ChainError(
            f"chain {name!r}: {len(lengths)} lengths for joint sequence {types!r}",
            value=lengths,
        )
    if limits is None:
        limits = [(-math.pi, math.pi) if t == "R" else (0.0, 2.0) for t in types]
    if len(limits) != len(types):
        raise ChainError(f"chain {name!r}: {len(limits)} limits for joint sequence {types!r}")
    joints = []
    for i, (t, length, (lo, hi)) in enumerate(zip(types, lengths, limits, strict=True)):
        if t not in "RP":
            raise ChainError(f"chain {name!r}: joint type {t!r} is not R or P", value=t)
        joints.append(Joint(f"joint{i + 1}", REVOLUTE if t == "R" else PRISMATIC, length, lo, hi))
    return Chain(name=name, joints=tuple(joints), plane=PlaneMap.xy(len(joints)))
