"""Validation of IK targets: (x, y) [m] or (x, y, φ) [m, m, rad], finite numbers."""

from __future__ import annotations

import math
from typing import Any

from ikcompare.models.exceptions import TargetError


def check_target(target: Any) -> tuple[float, ...]:
    """The target as a tuple of 2 or 3 finite floats; raise :class:`TargetError` otherwise."""
    try:
        values = tuple(map(float, target))
    except (TypeError, ValueError) as exc:
        raise TargetError(
            f"target {target!r} is not a sequence of numbers; expected x,y or x,y,phi",
            value=target,
        ) from exc
    if len(values) not in (2, 3):
        raise TargetError(
            f"target {list(values)} has {len(values)} values; expected 2 (x, y) or 3 (x, y, phi)",
            value=values,
        )
    if all(map(math.isfinite, values)):
        return values
    for name, v in zip(("x", "y", "phi"), values, strict=False):
        if not math.isfinite(v):
            raise TargetError(
                f"target {name} = {v!r} must be a finite number (got target {list(values)})",
                value=values,
            )
    return values
