"""IK solvers: the closed form (ground truth) and the numerical solvers it judges.

* :func:`closed_form.solve` → :data:`Solutions` (``Branches | Family``);
* :func:`make_solver` (a spec string → a prepared :class:`Solver`) and
  :func:`run_solver` (one call) → :class:`IKResult`.
"""

from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import (
    FEASIBLE,
    LIMIT_BLOCKED,
    SINGULAR,
    TARGET_CLASSES,
    UNREACHABLE,
    Branch,
    Branches,
    Family,
    FamilyBranch,
    Solutions,
)
from ikcompare.solvers.config.resolve import CLOSED_FORM, SolverConfig, resolve, solver_names
from ikcompare.solvers.core.result import STATUSES, IKResult
from ikcompare.solvers.solver import Solver, make_solver, run_solver

__all__ = [
    "CLOSED_FORM",
    "FEASIBLE",
    "LIMIT_BLOCKED",
    "SINGULAR",
    "STATUSES",
    "TARGET_CLASSES",
    "UNREACHABLE",
    "Branch",
    "Branches",
    "Family",
    "FamilyBranch",
    "IKResult",
    "Solutions",
    "Solver",
    "SolverConfig",
    "closed_form",
    "make_solver",
    "resolve",
    "run_solver",
    "solver_names",
]
