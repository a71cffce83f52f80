"""The result type of the closed-form solvers: every exact branch of a target.

Target classes (DESIGN.md): ``feasible`` (some branch has a representative
within limits), ``limit_blocked`` (reachable, none within limits),
``unreachable`` (outside the workspace), ``singular`` (infinitely many
solutions). ``boundary`` flags coincident branches.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

if TYPE_CHECKING:
    from ikcompare.solvers.rrr_family import FamilyBranch

FEASIBLE = "feasible"
LIMIT_BLOCKED = "limit_blocked"
UNREACHABLE = "unreachable"
SINGULAR = "singular"
TARGET_CLASSES = (FEASIBLE, LIMIT_BLOCKED, UNREACHABLE, SINGULAR)


@dataclass(slots=True)
class Branch:
    """One exact IK solution branch.

    Attributes:
        label: Branch label (``elbow_down``, ``elbow_up``, ``straight``,
            ``folded``, ``forward``, ``reverse``).
        q: Model joint coordinates [rad] or [m]: the legal representative
            nearest the principal values, or the principal values (angles in
            [-π, π]) when none is legal.
        within_limits: Whether some representative respects every joint limit.
        fk_error: Distance of Pinocchio's FK of ``q`` from the target (position
            [m], plus the wrapped angle error [rad] for pose targets); NaN if not verified.
        representatives: Every legal representative (joint-wise modulo 2π).
    """

    label: str
    q: FloatArray
    within_limits: bool
    fk_error: float = float("nan")
    representatives: tuple[FloatArray, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """JSON-ready entry of ``branches`` in ``solve --json``."""
        return {
            "label": self.label,
            "q": [float(v) for v in self.q],
            "within_limits": self.within_limits,
            "fk_error": float(self.fk_error),
            "representatives": [[float(v) for v in r] for r in self.representatives],
        }


@dataclass(slots=True)
class Branches:
    """Every exact solution of one target.

    Attributes:
        target: The target, (x, y) [m] or (x, y, φ) [m, m, rad].
        target_class: One of :data:`TARGET_CLASSES`.
        boundary: Whether branches coincide (workspace boundary).
        branches: The branches, in or out of limits.
        note: Extra statement (e.g. the free joint of a singular target).
        family: For a redundant (RRR position-only) target, the solution family.
    """

    target: tuple[float, ...]
    target_class: str
    boundary: bool
    branches: tuple[Branch, ...]
    note: str = ""
    family: tuple[FamilyBranch, ...] | None = field(default=None)

    @property
    def legal(self) -> list[Branch]:
        """Branches with a representative within limits."""
        return [b for b in self.branches if b.within_limits]

    @property
    def labels(self) -> list[str]:
        """Labels of every branch."""
        return [b.label for b in self.branches]

    def branch(self, label: str) -> Branch:
        """The branch labelled ``label`` (KeyError if absent)."""
        for b in self.branches:
            if b.label == label:
                return b
        raise KeyError(label)
