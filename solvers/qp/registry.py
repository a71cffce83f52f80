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

import qpsolvers

from ikcompare.models.exceptions import UnknownSolverError
from ikcompare.solvers.qp.backend import QPBackend
from ikcompare.solvers.qp.settings import BACKEND_SETTINGS, BackendSettings, backend_settings

__all__ = ["BACKEND_SETTINGS", "BackendSettings", "backend_settings"]  # and the names below

INTERFACES = ("auto", "direct", "qpsolvers")
#: Backends with a direct interface.
DIRECT = ("exact", "osqp", "daqp")
#: The backend that is ours, not qpsolvers'.
EXACT = "exact"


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


def make_backend(backend: str, interface: str, defaults: bool = False) -> QPBackend:
    """A new backend object (its own warm state) for one solver."""
    check_backend(backend)
    interface = resolve_interface(backend, interface)
    if backend == EXACT:
        from ikcompare.solvers.qp.exact_backend import ExactBackend

        return ExactBackend()
    if interface == "direct" and not defaults:
        if backend == "osqp":
            from ikcompare.solvers.qp.osqp_backend import OsqpBackend

            return OsqpBackend()
        from ikcompare.solvers.qp.daqp_backend import DaqpBackend

        return DaqpBackend()
    from ikcompare.solvers.qp.qpsolvers_backend import QpsolversBackend

    if defaults:
        return QpsolversBackend(backend, BackendSettings({}, "the backend's own defaults"))
    return QpsolversBackend(backend, backend_settings(backend))
