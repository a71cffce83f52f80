"""Validation of IK targets: (x, y) [m] or (x, y, φ) [m, m, rad], finite numbers."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ikcompare.models.exceptions import TargetError

#: Largest number of targets of one batched call (memory is bounded by blocks).
MAX_BATCH = 10_000_000


def check_target(target: Any) -> tuple[float, ...]:
    """The target as a tuple of 2 or 3 finite floats; raise :class:`TargetError` otherwise."""
    if isinstance(target, str | bytes):  # "12" is not the target (1, 2)
        raise TargetError(
            f"target {target!r} is a string; expected a sequence of numbers x,y or x,y,phi",
            value=target,
        )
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


def check_targets(targets: Any) -> np.ndarray:
    """Targets as an (N, 2) or (N, 3) float array of finite values; :class:`TargetError` else."""
    try:
        arr = np.asarray(targets, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TargetError(
            "targets are not an array of numbers; expected N rows of x,y or x,y,phi",
            value=None,
        ) from exc
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise TargetError(
            f"targets have shape {arr.shape}; expected (N, 2) for x,y or (N, 3) for x,y,phi",
            value=arr.shape,
        )
    if arr.shape[0] > MAX_BATCH:
        raise TargetError(f"{arr.shape[0]} targets; expected at most {MAX_BATCH}", value=arr.shape)
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(v[0]) for v in np.nonzero(bad))
        raise TargetError(
            f"target {i} {('x', 'y', 'phi')[j]} = {arr[i, j]!r} must be a finite number",
            value=arr[i].tolist(),
        )
    return arr
