"""Options of the numerical IK solvers, with their documented defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ikcompare.exceptions import SolverError

DAMPING_SCHEMES = ("fixed", "error", "sigma")
SECONDARY_OBJECTIVES = ("none", "mid_range", "initial")


@dataclass(frozen=True)
class IKOptions:
    r"""Options shared by DLS and QP IK.

    Attributes:
        tol: Convergence tolerance on the task error, position [m] and angle [rad].
        max_iterations: Iteration cap of one start.
        damping: Damping scheme: ``fixed`` (:math:`\lambda^2 = \lambda_0^2`),
            ``error`` (Sugihara 2011, :math:`\lambda^2 = \tfrac12\|e\|^2 + \bar w`)
            or ``sigma`` (Nakamura & Hanafusa 1986, :math:`\lambda^2 =
            \lambda_0^2 (1 - (\sigma_{min}/\epsilon)^2)` when :math:`\sigma_{min} < \epsilon`).
        damping_value: :math:`\lambda_0` [m] for ``fixed`` and ``sigma``.
        damping_bias: :math:`\bar w` [m²] of ``error`` damping.
        sigma_threshold: :math:`\epsilon` [m] of ``sigma`` damping.
        step_max: Largest joint step per iteration [rad] or [m] (inf: no bound).
        respect_limits: DLS: project onto the limits after each step (False:
            ignore the limits, as a limit-unaware solver does). QP: always respected.
        wrap_full_circle: Treat a revolute joint whose range spans 2π or more
            as a circle (wrap it into [lower, lower + 2π)) instead of a box.
        restarts: Random restarts inside the limits after a failed start.
        restart_iterations: Iteration budget over all starts (0: no budget).
        seed: Seed of the restart generator.
        stall_window: Iterations without a relative error decrease of
            ``stall_ratio`` after which a start is ``stalled``.
        stall_ratio: See ``stall_window``.
        qp_solver: qpsolvers backend of ``qp_qpsolvers``.
        qp_shortcut: Fast-path QP: take the unconstrained minimiser when it
            satisfies every bound (it is then the exact QP solution).
        secondary: DLS on a redundant task (more joints than task rows): a
            secondary objective in the null space, ``none``, ``mid_range``
            (pull towards the middle of the joint ranges, Liégeois 1977) or
            ``initial`` (stay near the initial guess).
        secondary_gain: Gain :math:`k` of the secondary step
            :math:`(I - J^+ J)\,k\,(q_{ref} - q)`.
        trace: Record the task error after every iteration.
    """

    tol: float = 1e-6
    max_iterations: int = 100
    damping: str = "error"
    damping_value: float = 0.05
    damping_bias: float = 1e-6
    sigma_threshold: float = 0.05
    step_max: float = math.inf
    respect_limits: bool = True
    wrap_full_circle: bool = True
    restarts: int = 0
    restart_iterations: int = 0
    seed: int = 0
    stall_window: int = 10
    stall_ratio: float = 1e-3
    qp_solver: str = "osqp"
    qp_shortcut: bool = True
    secondary: str = "none"
    secondary_gain: float = 0.1
    trace: bool = False

    def __post_init__(self) -> None:
        """Validate; raise :class:`SolverError` naming the bad option."""
        if self.damping not in DAMPING_SCHEMES:
            raise SolverError(
                f"damping = {self.damping!r}: expected one of {', '.join(DAMPING_SCHEMES)}",
                value=self.damping,
            )
        if self.secondary not in SECONDARY_OBJECTIVES:
            raise SolverError(
                f"secondary = {self.secondary!r}: expected one of "
                f"{', '.join(SECONDARY_OBJECTIVES)}",
                value=self.secondary,
            )
        for name in (
            "tol",
            "secondary_gain",
            "damping_value",
            "damping_bias",
            "sigma_threshold",
            "step_max",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v >= 0.0 and not math.isnan(v)):
                raise SolverError(f"{name} = {v!r}: expected a number >= 0", value=v)
        if self.tol <= 0.0:
            raise SolverError(f"tol = {self.tol!r}: expected a number > 0", value=self.tol)
        for name in ("max_iterations", "restarts", "restart_iterations", "stall_window"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise SolverError(f"{name} = {v!r}: expected an integer >= 0", value=v)
        if self.max_iterations < 1:
            raise SolverError(f"max_iterations = {self.max_iterations!r}: expected >= 1")

    def with_(self, **changes: object) -> IKOptions:
        """Copy with some fields changed (unknown names raise :class:`SolverError`)."""
        names = {f.name for f in fields(self)}
        for key in changes:
            if key not in names:
                raise SolverError(
                    f"unknown solver option {key!r}: expected one of {', '.join(sorted(names))}"
                )
        return replace(self, **changes)  # type: ignore[arg-type]
