"""The registry of numerical solvers: name → (entry point, option overrides, summary).

Every entry point has the same signature ``solve(model, target, q0, options,
name) -> IKResult`` (the fast QP path also takes a reusable OSQP context).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ikcompare.exceptions import UnknownSolverError
from ikcompare.solvers import dls, qp, qp_fast
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.ik_result import FloatArray, IKResult

if TYPE_CHECKING:
    from ikcompare.models import ChainModel

CLOSED_FORM = "closed_form"


@dataclass(frozen=True)
class SolverSpec:
    """A registered numerical solver variant.

    Attributes:
        name: Registered name.
        entry: Entry point (``dls.solve``, ``qp.solve`` or ``qp_fast.solve``).
        overrides: Options this variant fixes (they win over user options).
        summary: One line for help texts and reports.
        uses_context: Whether the entry point takes an OSQP context.
    """

    name: str
    entry: Callable[..., IKResult]
    overrides: dict[str, Any] = field(default_factory=dict)
    summary: str = ""
    uses_context: bool = False


SOLVERS: dict[str, SolverSpec] = {
    spec.name: spec
    for spec in (
        SolverSpec("dls", dls.solve, {}, "DLS, error-dependent damping, projected onto the limits"),
        SolverSpec(
            "dls_fixed", dls.solve, {"damping": "fixed"}, "DLS, fixed damping λ = 0.05, projected"
        ),
        SolverSpec(
            "dls_restarts",
            dls.solve,
            {"restarts": 50, "restart_iterations": 2000},
            "DLS with up to 50 seeded random restarts (2000 iterations in all)",
        ),
        SolverSpec(
            "dls_nolimits",
            dls.solve,
            {"respect_limits": False},
            "DLS that ignores the joint limits (limit-unaware)",
        ),
        SolverSpec(
            "dls_midrange",
            dls.solve,
            {"secondary": "mid_range", "secondary_gain": 0.3},
            "DLS with a null-space pull to mid-range (redundant targets; Liégeois 1977)",
        ),
        SolverSpec(
            "dls_box",
            dls.solve,
            {"wrap_full_circle": False},
            "DLS, projected, full-circle joints kept in their box (no wrapping across ±π)",
        ),
        SolverSpec(
            "qp",
            qp_fast.solve,
            {},
            "QP IK, OSQP fast path (set up once, updated; unconstrained-minimiser shortcut)",
            uses_context=True,
        ),
        SolverSpec(
            "qp_osqp",
            qp_fast.solve,
            {"qp_shortcut": False},
            "QP IK, OSQP fast path, OSQP on every iteration",
            uses_context=True,
        ),
        SolverSpec(
            "qp_box",
            qp_fast.solve,
            {"wrap_full_circle": False},
            "QP IK fast path, full-circle joints kept in their box (no wrapping across ±π)",
            uses_context=True,
        ),
        SolverSpec(
            "qp_qpsolvers",
            qp.solve,
            {},
            "QP IK through qpsolvers.solve_problem (backend: --qp-solver, default osqp)",
        ),
    )
}

DEFAULT_SOLVERS = ("dls", "dls_restarts", "dls_nolimits", "qp", "qp_qpsolvers")


def solver_names() -> list[str]:
    """Every registered numerical solver name."""
    return list(SOLVERS)


def get_solver(name: str) -> SolverSpec:
    """The spec of solver ``name``; :class:`UnknownSolverError` lists the choices."""
    if name not in SOLVERS:
        raise UnknownSolverError(name, [CLOSED_FORM, *SOLVERS])
    return SOLVERS[name]


def run_solver(
    name: str,
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: IKOptions | None = None,
    context: qp_fast.OsqpContext | None = None,
) -> IKResult:
    """Run solver ``name`` with ``options`` (its variant overrides applied)."""
    spec = get_solver(name)
    opt = (options or IKOptions()).with_(**spec.overrides)
    if spec.uses_context:
        return spec.entry(model, target, q0, opt, name=name, context=context)
    return spec.entry(model, target, q0, opt, name=name)
