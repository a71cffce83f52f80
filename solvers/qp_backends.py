"""The QP backends: which exist, how each is reached, and its settings with a reason.

Backend ``exact`` (the default) solves the box QP of up to 6 joints exactly
by enumerating the faces of the box (:mod:`box_qp`): no external solver, and the
one the batched engine runs. The others are per-target backends to compare.

Two interfaces:

* ``direct``: our own call (``exact``), or of the backend's C solver, set up
  once (OSQP, warm started and updated) or called on the dense QP (DAQP);
* ``qpsolvers``: ``qpsolvers.solve_problem`` on any backend it reaches.

``auto`` picks ``direct`` where it exists, else ``qpsolvers``.

OSQP's defaults (eps_abs = eps_rel = 1e-3) are far too loose for IK to 1e-6 m
(a single QP with an active bound was off by 0.2, and pink issue #163 broke a
joint limit by 1.3e-4 rad), so every backend gets tight settings unless its
own defaults are asked for (``defaults = true``, to show the difference).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import qpsolvers

from ikcompare.models.exceptions import UnknownSolverError
from ikcompare.solvers.qp_backend import QPBackend

INTERFACES = ("auto", "direct", "qpsolvers")
#: Backends with a direct interface.
DIRECT = ("exact", "osqp", "daqp")
#: The backend that is ours, not qpsolvers'.
EXACT = "exact"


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


def installed_backends() -> list[str]:
    """``exact`` and the qpsolvers backends installed here (qpsolvers' own list)."""
    return [EXACT, *sorted(qpsolvers.available_solvers)]


def check_backend(name: str) -> str:
    """``name`` if it is an installed backend; else :class:`UnknownSolverError`."""
    if name != EXACT and name not in qpsolvers.available_solvers:
        raise UnknownSolverError(name, installed_backends(), kind="QP backend (installed)")
    return name


def resolve_interface(backend: str, interface: str) -> str:
    """The concrete interface (``direct`` or ``qpsolvers``) of ``backend``."""
    if interface == "auto":
        return "direct" if backend in DIRECT else "qpsolvers"
    if backend == EXACT and interface == "qpsolvers":
        raise UnknownSolverError(
            "exact with interface=qpsolvers", list(DIRECT), kind="QP backend (exact is direct only)"
        )
    if interface == "direct" and backend not in DIRECT:
        raise UnknownSolverError(
            backend, list(DIRECT), kind="QP backend with interface=direct (others: qpsolvers)"
        )
    return interface


def backend_settings(name: str) -> BackendSettings:
    """How backend ``name`` is called through qpsolvers (its defaults if none are declared)."""
    return BACKEND_SETTINGS.get(name, BackendSettings({}, "defaults (none declared)"))


def make_backend(backend: str, interface: str, defaults: bool = False) -> QPBackend:
    """A new backend object (its own warm state) for one solver."""
    check_backend(backend)
    interface = resolve_interface(backend, interface)
    if backend == EXACT:
        from ikcompare.solvers.qp_backend_exact import ExactBackend

        return ExactBackend()
    if interface == "direct" and not defaults:
        if backend == "osqp":
            from ikcompare.solvers.qp_backend_osqp import OsqpBackend

            return OsqpBackend()
        from ikcompare.solvers.qp_backend_daqp import DaqpBackend

        return DaqpBackend()
    from ikcompare.solvers.qp_backend_qpsolvers import QpsolversBackend

    if defaults:
        return QpsolversBackend(backend, BackendSettings({}, "the backend's own defaults"))
    return QpsolversBackend(backend, backend_settings(backend))
