"""How ikcompare calls each QP backend through qpsolvers, and why (data with a reason).

OSQP's defaults (eps_abs = eps_rel = 1e-3) are far too loose for IK to 1e-6 m
(a single QP with an active bound was off by 0.2, and pink issue #163 broke a
joint limit by 1.3e-4 rad), so every backend gets tight settings unless its
own defaults are asked for (``defaults = true``, to show the difference). A run
writes each QP solver's settings and reason into ``run.json``
(``config.backend_settings``), from which the reports read them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class BackendSettings:
    r"""How ikcompare calls one backend through qpsolvers, and why.

    Attributes:
        settings: Keyword arguments for ``qpsolvers.solve_problem``.
        reason: Why these settings (shown in ``reports/qp_backends``).
        normalise: Solve for :math:`y = x / s`, :math:`s = \max |c|` (linear term
            and bounds divided by :math:`s`, the same minimiser rescaled), for a
            backend that returns a zero step when the gradient is small.
    """

    settings: dict[str, Any]
    reason: str
    normalise: bool = False


_TIGHT = "absolute tolerances well below the 1e-6 m IK tolerance"
_RESCALED = (
    "interior point: near a limit the multiplier is as small as the gradient, so the "
    "solution stays ~(gap / multiplier) inside the bound and the IK stalls there; the step "
    "is solved in units of max |c| (the same minimiser)"
)

#: Settings passed to ``qpsolvers.solve_problem`` per backend, with the reason.
BACKEND_SETTINGS: dict[str, BackendSettings] = {
    "osqp": BackendSettings(
        {"eps_abs": 1e-9, "eps_rel": 0.0, "max_iter": 20000, "polishing": False},
        "OSQP's defaults (eps 1e-3) leave steps off by up to 0.2 and q outside the box by "
        "~1e-4 rad (pink #163); eps_rel = 0 makes the test absolute; polishing off, as it "
        "prints to stdout from C and did not change IK outcomes",
    ),
    "proxqp": BackendSettings(
        {"eps_abs": 1e-10, "eps_rel": 0.0}, "augmented Lagrangian: " + _TIGHT
    ),
    "clarabel": BackendSettings(
        {},
        _RESCALED + "; at its default tolerances (1e-8): tighter ones (1e-10, 1e-12) made it "
        "report failure on 7-70 % of the QPs",
        normalise=True,
    ),
    "piqp": BackendSettings({"eps_abs": 1e-10, "eps_rel": 0.0}, _RESCALED, normalise=True),
    "scs": BackendSettings({"eps_abs": 1e-9, "eps_rel": 0.0}, _TIGHT + " (not installed here)"),
    "qpalm": BackendSettings({"eps_abs": 1e-10, "eps_rel": 0.0}, _TIGHT + " (not installed here)"),
    "daqp": BackendSettings({}, "active set: solves the small QP exactly at its defaults"),
    "quadprog": BackendSettings({}, "dual active set (Goldfarb-Idnani): exact at its defaults"),
    "cvxopt": BackendSettings({}, "its defaults (not installed here)"),
    "highs": BackendSettings(
        {},
        "HiGHS 1.16 returns a zero step when the linear term is below ~1e-6 (measured: no "
        "tolerance option changes it), so the IK stalls near 1e-6 m; the step is solved "
        "in units of max |c| (the same minimiser)",
        normalise=True,
    ),
}


def backend_settings(name: str) -> BackendSettings:
    """How backend ``name`` is called through qpsolvers (its defaults if none are declared)."""
    return BACKEND_SETTINGS.get(name, BackendSettings({}, "defaults (none declared)"))
