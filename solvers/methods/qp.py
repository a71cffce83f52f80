r"""QP IK under joint limits: one box-constrained QP per iteration.

Each iteration solves the QP of :mod:`qp_problem` (damped least squares with
the joint limits as bounds on :math:`\Delta q`) with the configured backend and
the loop takes :math:`q \leftarrow \Pi(q + \Delta q)`, where :math:`\Pi` clips
box joints to their limits (removing a backend's primal residual, at most its
tolerance) and wraps full-circle joints; with ``defaults = true`` the step is taken
as the backend returned it, so its primal residual shows as a limit violation. A
failed QP ends the start with status ``qp_failed``.

With ``shortcut`` (default) the unconstrained minimiser
:math:`(J^TJ + \lambda^2 I)^{-1}J^Te` — the DLS step — is tried first: the QP is
strictly convex (:math:`\lambda^2 > 0`), so when that step keeps every joint
within its limits it *is* the QP's solution, exactly, and the backend is not
called. For a redundant target the damping keeps the step short: the solver
stays near its start on the self-motion family.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.core.damping import DampingOptions, damping_lam2, damping_lam2_batch
from ikcompare.solvers.core.method import BatchDefaults, IKMethod, MethodEntry
from ikcompare.solvers.core.option_fields import validate
from ikcompare.solvers.core.small_linalg import jt_times, normal
from ikcompare.solvers.methods.dls import dls_step, dls_step_batch
from ikcompare.solvers.qp.box_qp import solve_box_qp
from ikcompare.solvers.qp.box_qp3_batch import solve_box_qp3_batch
from ikcompare.solvers.qp.box_qp_columns import COLUMNS, solve_box_qp_columns
from ikcompare.solvers.qp.exact_backend import ExactBackend
from ikcompare.solvers.qp.problem import build_qp
from ikcompare.solvers.qp.registry import EXACT, INTERFACES, check_backend, make_backend

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.problem import IKProblem, JointBox
    from ikcompare.solvers.core.result import FloatArray


@dataclass(frozen=True)
class QPOptions(DampingOptions):
    """Options of the QP method (with those of :class:`DampingOptions`).

    Attributes:
        backend: The QP solver: ``exact`` (default; the box QP solved exactly by
            enumerating its faces, :mod:`box_qp`), ``osqp``, ``daqp``, or any
            installed qpsolvers backend (``osqp`` by default with
            ``interface = qpsolvers``).
        interface: ``direct`` (our own call: OSQP set up once and warm started,
            DAQP on the dense QP), ``qpsolvers`` (``qpsolvers.solve_problem``) or
            ``auto`` (direct where it exists).
        shortcut: Take the unconstrained minimiser when it satisfies every bound.
        defaults: Use the backend's own default settings instead of the tight ones
            (through qpsolvers) and take its step as it returns it (box joints are not
            clipped afterwards), to show what a user of those defaults gets.
    """

    backend: str = "exact"
    interface: str = field(default="auto", metadata={"choices": INTERFACES})
    shortcut: bool = True
    defaults: bool = False

    @property
    def qp_solver(self) -> str:
        """Which QP solver runs, in words, for a solver's one-line summary (as resolved)."""
        if self.backend == EXACT:
            return "the box QP solved exactly (faces of the box, no QP solver)"
        via = "through qpsolvers" if self.interface == "qpsolvers" else "its own interface"
        own = ", at its own default settings" if self.defaults else ""
        return f"the box QP solved by {self.backend} ({via}{own})"

    def __post_init__(self) -> None:
        """Validate every field (and that the backend is installed)."""
        validate(self, "qp options")
        check_backend(self.backend)
        if self.damping == "none":
            raise SolverError(
                "qp options: damping = 'none' leaves the QP without a unique minimiser; "
                "expected fixed, error or sigma (undamped steps: the dls method, e.g. gn)",
                value=self.damping,
            )


class QPMethod(IKMethod):
    """The QP step under :class:`QPOptions`; owns its backend's warm state."""

    def __init__(self, options: QPOptions, model: ChainModel, step_max: float) -> None:
        """A QP method with a fresh backend object."""
        self.options = options
        self.step_max = step_max
        self.backend = make_backend(options.backend, options.interface, options.defaults)
        if isinstance(self.backend, ExactBackend):  # as the batched step: after a shortcut
            self.backend.skip_free = options.shortcut  # failed, the free face is not tried
        self.backend_name = self.backend.name
        # at the backend's own defaults, its step is taken as returned: q may leave the box
        self.clips = not options.defaults

    def step(
        self, problem: IKProblem, q: list[float], e: list[float], jac: list[list[float]], err: float
    ) -> list[float] | None:
        """The QP's minimiser (the shortcut's when it holds)."""
        lam2 = damping_lam2(self.options, e, jac)
        limits = problem.limits
        if self.options.shortcut:
            x = dls_step(e, jac, lam2)
            if _inside(limits.lo, limits.hi, limits.circ, self.step_max, q, x):
                return x
        return self.backend.solve(build_qp(limits, q, e, jac, lam2, self.step_max))


class ExactQPMethod(BatchDefaults, QPMethod):
    """:class:`QPMethod` with the ``exact`` backend: the only QP method with a batched step.

    Every box QP of the batch is solved exactly (:mod:`~ikcompare.solvers.qp.box_qp`);
    the other backends solve one QP per call and run per target.
    """

    def batch_step(
        self,
        limits: JointBox,
        q: FloatArray,
        e: FloatArray,
        jac: FloatArray,
        err: FloatArray,
        q0: FloatArray,
    ) -> tuple[FloatArray, np.ndarray]:
        """:meth:`step` for M iterates, the QPs solved exactly.

        Two or three joints and at most :data:`~ikcompare.solvers.qp.box_qp_columns.COLUMNS`
        QPs: column by column as the per-target path does (:mod:`box_qp_columns`); more QPs
        of three joints: the per-target path's guessed faces on whole columns
        (:mod:`box_qp3_batch`, the same bits); of two: every face of every QP at once
        (:mod:`box_qp`).
        """
        lam2 = damping_lam2_batch(self.options, e, jac)
        m = q.shape[1]
        step_max = self.step_max
        lo, hi, circle = limits.lower[:, None], limits.upper[:, None], limits.circle[:, None]
        if self.options.shortcut:
            dq = dls_step_batch(e, jac, lam2)
            new = q + dq
            ok = np.all((np.abs(dq) <= step_max) & (circle | ((new >= lo) & (new <= hi))), axis=0)
        else:
            dq = np.empty_like(q)
            ok = np.zeros(m, dtype=bool)
        rest = np.nonzero(~ok)[0]
        if rest.size:
            jr = jac[:, :, rest]
            qr = q[:, rest]
            lb = np.where(circle, -step_max, np.maximum(lo - qr, -step_max))
            ub = np.where(circle, step_max, np.minimum(hi - qr, step_max))
            P, c = normal(jr, lam2[rest]), -jt_times(jr, e[:, rest])
            if rest.size <= COLUMNS.get(len(c), 0):
                box = solve_box_qp_columns
            else:  # three variables: the guessed faces on whole columns; else every face
                box = solve_box_qp3_batch if len(c) == 3 else solve_box_qp
            dq[:, rest] = box(P, c, lb, ub, skip_free=self.options.shortcut)
        failed = ~np.all(np.isfinite(dq), axis=0)
        return dq, failed


def batches(options: QPOptions) -> bool:
    """Whether a QP configuration has a batched step: the ``exact`` backend only."""
    return bool(options.backend == EXACT)


def _inside(
    lower: list[float],
    upper: list[float],
    circle: list[bool],
    step_max: float,
    q: list[float],
    dq: list[float],
) -> bool:
    """Whether ``q + dq`` respects every box limit and ``|dq| <= step_max``."""
    for v, dv, lo, hi, circ in zip(q, dq, lower, upper, circle, strict=True):
        if abs(dv) > step_max:
            return False
        if not circ and not (lo <= v + dv <= hi):
            return False
    return True


#: This method's registry entry (gathered by :mod:`~ikcompare.solvers.methods.registry`).
METHOD = MethodEntry(
    "qp",
    QPOptions,
    lambda o, m, loop: (ExactQPMethod if batches(o) else QPMethod)(o, m, loop.step_max),
    "QP IK: damped least squares with the joint limits as bounds",
    batches,
)
