"""Per-backend settings of the QP IK solver, kept as data with a reason.

OSQP's defaults (eps_abs = eps_rel = 1e-3) are far too loose for IK to 1e-6 m
(FACTS.md: a single QP with an active bound was off by 0.2, and pink issue
#163 broke a joint limit by 1.3e-4 rad), so every backend gets tight settings.
"""

from __future__ import annotations

from typing import Any

import qpsolvers

from ikcompare.exceptions import UnknownSolverError

#: Settings passed to ``qpsolvers.solve_problem`` per backend, and why.
BACKEND_SETTINGS: dict[str, dict[str, Any]] = {
    # eps_rel = 0 makes the stopping test absolute; 1e-9 residuals keep the step
    # accurate well below the 1e-6 m IK tolerance. Polishing off: OSQP 1.x prints
    # "Polishing not needed" to stdout from C, and it did not change IK outcomes.
    "osqp": {"eps_abs": 1e-9, "eps_rel": 0.0, "max_iter": 20000, "polishing": False},
    # Interior-point / augmented-Lagrangian backends: tight absolute tolerances.
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 0.0, "tol_feas": 1e-10},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "scs": {"eps_abs": 1e-9, "eps_rel": 0.0},
    # Active-set backends solve the small QP exactly: defaults are fine.
    "daqp": {},
    "quadprog": {},
    "qpalm": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "highs": {},
    "cvxopt": {},
}


def installed_backends() -> list[str]:
    """The qpsolvers backends installed here (qpsolvers' own list)."""
    return sorted(qpsolvers.available_solvers)


def check_backend(name: str) -> str:
    """``name`` if it is an installed qpsolvers backend; else :class:`UnknownSolverError`."""
    if name not in qpsolvers.available_solvers:
        raise UnknownSolverError(name, installed_backends(), kind="QP backend (installed)")
    return name


def backend_settings(name: str) -> dict[str, Any]:
    """The settings used for backend ``name`` (empty if none are declared)."""
    return dict(BACKEND_SETTINGS.get(name, {}))
