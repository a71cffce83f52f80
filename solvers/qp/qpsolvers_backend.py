"""Any QP backend that qpsolvers reaches, through ``qpsolvers.solve_problem``.

The backend's settings come from :data:`~ikcompare.solvers.qp.registry.BACKEND_SETTINGS`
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
from ikcompare.solvers.qp.backend import QPBackend
from ikcompare.solvers.qp.problem import QPStep
from ikcompare.solvers.qp.settings import BackendSettings


class QpsolversBackend(QPBackend):
    """``qpsolvers.solve_problem`` with one backend and its settings."""

    def __init__(self, backend: str, settings: BackendSettings) -> None:
        """Use qpsolvers backend ``backend`` as ``settings`` say."""
        self.backend = backend
        self.settings: dict[str, Any] = dict(settings.settings)
        self.normalise = settings.normalise
        self.name = f"{backend} (qpsolvers)"

    def solve(self, qp: QPStep) -> list[float] | None:
        """Solve through qpsolvers; None if the backend found nothing or raised.

        Infinite bounds (a wrapped joint) are passed as ``inf``: every installed
        backend accepts them, and PIQP fails on a large finite stand-in (1e20).
        """
        P, c, lb, ub = qp.arrays()
        scale = 1.0
        if self.normalise:  # solve for y = x / s with s = max |c|: the same minimiser, rescaled
            scale = float(np.max(np.abs(c))) or 1.0
            c, lb, ub = c / scale, lb / scale, ub / scale
        prob = qpsolvers.Problem(P, c, lb=lb, ub=ub)
        with warnings.catch_warnings(), silenced("stdout"):
            warnings.simplefilter("ignore")
            try:
                sol = qpsolvers.solve_problem(prob, solver=self.backend, **self.settings)
            except Exception:  # a backend error is a failed QP, recorded as a status
                return None
        if not sol.found or sol.x is None or not np.all(np.isfinite(sol.x)):
            return None
        return [float(v) * scale for v in sol.x]
