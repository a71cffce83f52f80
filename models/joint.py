"""A joint of a planar chain: its type, the link it carries and its limits."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ikcompare.models.exceptions import ChainError

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)

#: A revolute joint whose range spans at least this much is a full circle [rad].
FULL_CIRCLE = 2.0 * math.pi - 1e-12
#: Largest revolute range accepted: 10 turns [rad] (each turn is one more representative).
MAX_REVOLUTE_RANGE = 20.0 * math.pi
#: Largest magnitude of a length or a prismatic limit [m].
MAX_METRES = 1e6


@dataclass(frozen=True)
class Joint:
    """One joint of a planar chain.

    Attributes:
        name: Joint name (unique in its chain).
        type: ``"revolute"`` (about the plane normal) or ``"prismatic"`` (along
            the link carried by the previous revolute joint).
        length: For a revolute joint, the link length from its axis to the
            next joint or the tip [m], > 0 (>= 0 when a prismatic joint follows
            it). For a prismatic joint, a fixed offset of the tip beyond the
            slider [m], >= 0.
        lower: Lower position limit [rad] or [m].
        upper: Upper position limit [rad] or [m], ``lower <= upper``.
    """

    name: str
    type: str
    length: float
    lower: float
    upper: float

    def __post_init__(self) -> None:
        """Validate the joint; raise :class:`ChainError` naming the bad value.

        Any real number is accepted (numpy scalars too) and stored as a float.
        """
        if not isinstance(self.name, str) or not self.name:
            raise ChainError(f"joint name {self.name!r}: expected a non-empty string")
        if self.type not in JOINT_TYPES:
            raise ChainError(
                f"joint {self.name!r}: unknown type {self.type!r}, expected one of "
                f"{', '.join(JOINT_TYPES)}",
                joint=self.name,
                value=self.type,
            )
        for field in ("length", "lower", "upper"):
            value = getattr(self, field)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
                raise ChainError(
                    f"joint {self.name!r}: {field} = {value!r} is not a number",
                    joint=self.name,
                    value=value,
                )
            value = float(value)
            object.__setattr__(self, field, value)
            if not math.isfinite(value):
                raise ChainError(
                    f"joint {self.name!r}: {field} = {value!r} must be a finite number",
                    joint=self.name,
                    value=value,
                )
        if self.length < 0.0:
            raise ChainError(
                f"joint {self.name!r}: length = {self.length!r} m must be positive",
                joint=self.name,
                value=self.length,
            )
        if self.length > MAX_METRES:
            raise ChainError(
                f"joint {self.name!r}: length = {self.length!r} m is out of range; "
                f"expected at most {MAX_METRES:g} m",
                joint=self.name,
                value=self.length,
            )
        if self.type == REVOLUTE and (
            self.upper - self.lower > MAX_REVOLUTE_RANGE
            or max(abs(self.lower), abs(self.upper)) > 2 * MAX_REVOLUTE_RANGE
        ):
            raise ChainError(
                f"joint {self.name!r}: limits [{self.lower!r}, {self.upper!r}] rad span more than "
                f"10 turns or lie beyond ±40π; expected a range of at most 20π rad",
                joint=self.name,
                value=(self.lower, self.upper),
            )
        if self.type == PRISMATIC and max(abs(self.lower), abs(self.upper)) > MAX_METRES:
            raise ChainError(
                f"joint {self.name!r}: limits [{self.lower!r}, {self.upper!r}] m are out of "
                f"range; expected magnitudes of at most {MAX_METRES:g} m",
                joint=self.name,
                value=(self.lower, self.upper),
            )
        if self.lower > self.upper:
            raise ChainError(
                f"joint {self.name!r}: lower limit {self.lower!r} is above upper limit "
                f"{self.upper!r}; expected lower <= upper",
                joint=self.name,
                value=(self.lower, self.upper),
            )

    @property
    def is_revolute(self) -> bool:
        """Whether the joint is revolute."""
        return self.type == REVOLUTE

    @property
    def full_circle(self) -> bool:
        """Whether the joint is a revolute joint whose range spans 2π or more."""
        return self.is_revolute and (self.upper - self.lower) >= FULL_CIRCLE

    def to_dict(self) -> dict[str, object]:
        """JSON-ready description (the ``chain.joints`` entries of ``solve --json``)."""
        return {
            "name": self.name,
            "type": self.type,
            "length": self.length,
            "lower": self.lower,
            "upper": self.upper,
        }
