"""Any QP backend that qpsolvers reaches, through ``qpsolvers.solve_problem``.

The backend's settings come from :data:`~ikcompare.solvers.qp_backends.BACKEND_SETTINGS`
(tight, with reasons), or its own defaults when asked for (to show why we
tighten). qpsolvers rebuilds the problem on every call: this is the slow, general
path. Nothing a backend prints reaches stdout; a backend error is a failed QP.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import qpsolvers

from ikcompare.models.quiet import silenced
from ikcompare.solvers.ik_result import FloatArray
from ikcompare.solvers.qp_backend import QPBackend
from ikcompare.solvers.qp_problem import QPStep


def _finite_bounds(v: FloatArray, sign: float) -> FloatArray:
    """Backends disagree on infinite bounds: use a large finite number."""
    return np.where(np.isfinite(v), v, sign * 1e20)


class QpsolversBackend(QPBackend):
    """``qpsolvers.solve_problem`` with one backend and its settings."""

    def __init__(self, backend: str, settings: dict[str, Any]) -> None:
        """Use qpsolvers backend ``backend`` with ``settings``."""
        self.backend = backend
        self.settings = dict(settings)
        self.name = f"{backend} (qpsolvers)"

    def solve(self, qp: QPStep) -> list[float] | None:
        """Solve through qpsolvers; None if the backend found nothing or raised."""
        P, c, lb, ub = qp.arrays()
        prob = qpsolvers.Problem(P, c, lb=_finite_bounds(lb, -1.0), ub=_finite_bounds(ub, 1.0))
        with warnings.catch_warnings(), silenced("stdout"):
            warnings.simplefilter("ignore")
            try:
                sol = qpsolvers.solve_problem(prob, solver=self.backend, **self.settings)
            except Exception:  # a backend error is a failed QP, recorded as a status
                return None
        if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
            return None
        return [float(v) for v in sol.x]
