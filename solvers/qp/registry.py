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

from typing import Any

import qpsolvers

from ikcompare.models.exceptions import UnknownSolverError
from ikcompare.solvers.qp import daqp_backend, exact_backend, osqp_backend
from ikcompare.solvers.qp.backend import BackendEntry, QPBackend
from ikcompare.solvers.qp.qpsolvers_backend import QpsolversBackend
from ikcompare.solvers.qp.settings import BACKEND_SETTINGS, BackendSettings, backend_settings

__all__ = ["BACKEND_SETTINGS", "BackendSettings", "backend_settings"]  # and the names below

INTERFACES = ("auto", "direct", "qpsolvers")
#: The backends with a direct interface, one entry per backend file.
DIRECT_BACKENDS: dict[str, BackendEntry] = {
    b.name: b for b in (exact_backend.BACKEND, osqp_backend.BACKEND, daqp_backend.BACKEND)
}
DIRECT = tuple(DIRECT_BACKENDS)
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


def resolve_interface(backend: str, interface: str, defaults: bool = False) -> str:
    """The concrete interface (``direct`` or ``qpsolvers``) of ``backend``.

    A backend's own defaults are those qpsolvers passes (``defaults`` with ``auto``
    gives ``qpsolvers``); the direct calls and the exact QP have no defaults to use.
    """
    if defaults:
        if backend == EXACT or interface == "direct":
            raise UnknownSolverError(
                f"{backend} with defaults=true and interface={interface}",
                ["a qpsolvers backend with interface=auto or qpsolvers"],
                kind="QP backend (a backend's own defaults are qpsolvers')",
            )
        return "qpsolvers"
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
    """A new backend object (its own warm state) for one solver.

    ``direct``: the backend file's own entry; ``qpsolvers``: ``qpsolvers.solve_problem``
    with ikcompare's settings, or the backend's defaults. An unknown name is an error.
    """
    check_backend(backend)
    interface = resolve_interface(backend, interface, defaults)
    if interface == "direct":
        return DIRECT_BACKENDS[backend].make()
    settings = BackendSettings({}, "the backend's own defaults") if defaults else None
    return QpsolversBackend(backend, settings or backend_settings(backend))


def settings_entry(backend: str, interface: str, defaults: bool) -> dict[str, Any]:
    """What ``run.json`` states of a QP solver's backend: its settings and why."""
    if defaults:
        return {"settings": {}, "reason": "the backend's own defaults, steps taken unclipped"}
    if interface == "direct":
        return {"settings": {}, "reason": DIRECT_BACKENDS[backend].why}
    bs = backend_settings(backend)
    return {"settings": dict(bs.settings), "reason": bs.reason, "rescaled": bs.normalise}
