"""One dense map's data in columns (written by :mod:`map_io`, drawn by the report)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ikcompare.models.arrays import FloatArray


@dataclass
class MapData:
    """One dense map, in columns (a row per cell, in ``iy``-major order).

    Attributes:
        kind: ``success``, ``basin``, ``starts`` or ``probability``.
        ix, iy: Cell indices (``starts``, ``probability``: start index, target index).
        u, v: Cell coordinates: target (x, y) [m], initial (q1, q2), or (target id, start).
        fixed: Other per-cell columns (target class and legal branches of a success map).
        outcomes: Per solver spec, one outcome per cell ("" where not computed).
        target: The basin map's target id and values, or None.
        legal: The basin target's legal branches.
    """

    kind: str
    ix: np.ndarray
    iy: np.ndarray
    u: FloatArray
    v: FloatArray
    fixed: dict[str, list[str]]
    outcomes: dict[str, list[str]]
    target: tuple[int, tuple[float, ...]] | None = None
    legal: str = ""
