"""IK solvers: the closed form (ground truth) and the numerical solvers it judges."""

from ikcompare.solvers.branches import (
    FEASIBLE,
    LIMIT_BLOCKED,
    SINGULAR,
    TARGET_CLASSES,
    UNREACHABLE,
    Branch,
    Branches,
)

__all__ = [
    "FEASIBLE",
    "LIMIT_BLOCKED",
    "SINGULAR",
    "TARGET_CLASSES",
    "UNREACHABLE",
    "Branch",
    "Branches",
]
