"""A prepared solver: a resolved config on a built model, ready for many solves.

.. code-block:: python

    model = load_chain("rr_limited").build()
    solver = make_solver(model, "qp[backend=daqp]")
    for target, q0 in work:
        result = solver.solve(target, q0)
    batch = solver.solve_batch(targets, q0s)  # arrays: (N, 2) and (N, n)

A :class:`Solver` resolves its config once and owns its method's warm state
(an OSQP problem kept set up, for instance); one solver is one sequence of
solves. :meth:`Solver.solve_batch` solves N targets in one call: in the
batched engine (:mod:`batch_loop`) where the method has a batched step and
the loop options allow it, else one target after another.
:func:`run_solver` is the one-call form: it keeps one solver per
(spec, options) on the model, so a loop of calls takes the same fast path.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ikcompare.models.exceptions import SolverError
from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.batch.loop import Handed, PerTarget, run_batch
from ikcompare.solvers.batch.result import (
    BatchResult,
    batch_inputs,
    limit_violations,
    solve_each,
)
from ikcompare.solvers.config.resolve import SolverConfig, resolve
from ikcompare.solvers.core.kinematics import planar_kinematics
from ikcompare.solvers.core.loop import run
from ikcompare.solvers.core.method import BatchStepper
from ikcompare.solvers.core.problem import IKProblem, JointBox, Kinematics, pinocchio_kinematics
from ikcompare.solvers.core.result import (
    CONVERGED,
    GENERAL,
    KERNEL,
    STATUS_CODES,
    STATUSES,
    FloatArray,
    IKResult,
)
from ikcompare.solvers.core.targets import angle_in_range, plain_values, target_sizes
from ikcompare.solvers.methods import three_joint_kernel, two_joint_kernel
from ikcompare.solvers.methods.kernel_starts import Kernel, Resume, Start
from ikcompare.solvers.methods.registry import METHODS
from ikcompare.solvers.peers.config import PeerConfig
from ikcompare.solvers.peers.solver import PeerSolver
from ikcompare.solvers.solver_protocol import AnySolver

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


#: Largest number of solvers :func:`run_solver` keeps per model.
_CACHE_SIZE = 64


class Solver:
    """A numerical IK solver prepared on one model.

    Attributes:
        model: The built chain model.
        config: The resolved config.
    """

    def __init__(self, model: ChainModel, config: SolverConfig) -> None:
        """Prepare ``config`` on ``model`` (limits, the method and its backend)."""
        from ikcompare.models import ChainModel

        if not isinstance(model, ChainModel):
            raise SolverError(
                f"model = {type(model).__name__}: expected a ChainModel (chain.build())"
            )
        if not isinstance(config, SolverConfig):
            raise SolverError(
                f"config = {config!r}: expected a SolverConfig (resolve(spec)); or call "
                "make_solver(model, spec)",
                value=config,
            )
        self.model = model
        self.target_sizes = target_sizes(model.chain.topology)
        self.config = config
        self.method = METHODS[config.method].make(config.options, model, config.loop)
        self._limits = JointBox(model, config.loop.wrap_full_circle)
        planar = planar_kinematics(model) if config.loop.kinematics == "planar" else None
        self._kin: Kinematics = (
            planar.fk_jacobian_lists if planar is not None else pinocchio_kinematics(model)
        )
        #: The kernel's ``solve(target, q0)`` (plain floats), or None: the general loop only.
        self._kernel: Callable[[Sequence[float], tuple[float, ...]], IKResult] | None = None
        #: The target lengths the kernel solves (the rest: the general loop).
        self._kernel_sizes: tuple[int, ...] = ()
        self._joints = model.chain.n
        self._resume: Resume | None = None
        self._start: Start | None = None
        opts, loop = config.options, config.loop
        backend = getattr(self.method, "backend", None)  # a QP method's: its warm state
        kernel: Kernel | None = None
        if planar is not None and two_joint_kernel.applies(planar, opts, loop):
            kernel = two_joint_kernel.make_kernel(
                planar, self._limits, opts, loop, config.spec, backend
            )
            self._kernel_sizes = (2,)
        if planar is not None and three_joint_kernel.applies(planar, opts, loop):
            kernel = three_joint_kernel.make_kernel(
                planar, self._limits, opts, loop, config.spec, backend
            )
            self._kernel_sizes = three_joint_kernel.target_sizes(opts)
        if kernel is not None:
            self._kernel, self._resume, self._start = kernel.solve, kernel.resume, kernel.start
        self._per_target = PerTarget(self._tail, self._finish if kernel is not None else None)
        #: A batch of targets the kernel does not solve: whole rows to :meth:`solve`.
        self._per_target_general = PerTarget(functools.partial(self._tail, general=True), None)

    @property
    def path(self) -> str:
        """Which path :meth:`solve` runs for plain float position targets (:meth:`path_for`)."""
        return self.path_for(2)

    def path_for(self, size: int) -> str:
        """Which path :meth:`solve` runs for plain float targets of ``size`` values.

        Every result records the path that ran it: ``IKResult.extras["path"]``.

        ``kernel``: the plain-float loop of an RR, RP or RRR chain
        (:mod:`two_joint_kernel`, :mod:`three_joint_kernel`), bit for bit the general
        loop's arithmetic; ``general``: :func:`ik_loop.run` (every other option, and
        ``sigma`` damping's pose targets on three joints).
        """
        return KERNEL if size in self._kernel_sizes else GENERAL

    @property
    def spec(self) -> str:
        """The spec string as given."""
        return self.config.spec

    def solve(self, target: Sequence[float], q0: Sequence[float] | FloatArray) -> IKResult:
        """Solve IK for ``target`` from ``q0``.

        Args:
            target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
            q0: Initial guess [rad] or [m], one value per joint.

        Returns:
            The solver's own result; non-convergence is a status, not an exception.

        Raises:
            TargetError, SolverError: the target or ``q0`` is malformed.
        """
        kernel = self._kernel
        if kernel is not None:  # plain floats of the kernel's sizes: its loop, no checks
            t, q = plain_values(target), plain_values(q0)
            if (
                t is not None
                and q is not None
                and len(t) in self._kernel_sizes
                and len(q) == self._joints
                and math.isfinite(sum(t) + sum(q))
                and angle_in_range(t)
            ):
                if len(q) == 3:  # float(): a float32 or an int taken as the double it is
                    return kernel(t, (float(q[0]), float(q[1]), float(q[2])))
                return kernel((float(t[0]), float(t[1])), (float(q[0]), float(q[1])))
        problem = IKProblem(self.model, self._limits, target, q0, self._kin)
        return run(problem, self.method, self.config.loop, self.config.spec)

    @property
    def batch_reason(self) -> str:
        """Why this solver cannot run batched, or "" when it can."""
        return self.config.batch_reason

    def _tail(
        self, targets: FloatArray, q0: FloatArray, handed: Handed, general: bool = False
    ) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray, np.ndarray]:
        """The per-target solves of a batch's last problems (``batch.loop.LAST``, ``TAIL``).

        A problem handed over after its first start is taken up where it was, by the
        kernel's ``resume`` (the general path has none, nor has ``general``: it solves from
        ``q0`` again).
        """
        k = targets.shape[0]
        q = np.empty((k, q0.shape[1]))
        code = np.empty(k, dtype=np.int64)
        err = np.empty(k)
        its = np.empty(k, dtype=np.int64)
        rest = np.empty(k, dtype=np.int64)
        resume = None if general else self._resume
        names = STATUSES
        for i, (t, g) in enumerate(zip(targets.tolist(), q0.tolist(), strict=True)):
            if resume is None or handed.first[i]:
                r = self.solve(t, g)
                q[i], code[i], err[i], its[i], rest[i] = (
                    r.q,
                    STATUS_CODES[r.status],
                    r.error,
                    r.iterations,
                    r.restarts,
                )
                continue
            best = (
                float(handed.best_error[i]),
                tuple(handed.best_q[i].tolist()),
                names[int(handed.best_code[i])],
            )
            qe, status, e, total, restarts = resume(
                t, tuple(handed.start[i].tolist()), int(handed.total[i]),
                int(handed.restarts[i]), int(handed.crossings[i]), int(handed.used[i]), best,
            )  # fmt: skip
            q[i], code[i], err[i], its[i], rest[i] = qe, STATUS_CODES[status], e, total, restarts
        return q, code, err, its, rest

    def _finish(
        self,
        targets: FloatArray,
        q: FloatArray,
        caps: np.ndarray,
        it: int,
        history: FloatArray,
        mu: FloatArray | None,
    ) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]:
        """The rest of each problem's start, by the kernel (a batch's last problems).

        From the iterate ``q`` it reached at iteration ``it``, with the errors of its last
        iterations (``history``, the stall window's) and LM's μ (see ``batch.loop.Finish``).
        """
        start = self._start
        assert start is not None
        k = targets.shape[0]
        q_out = np.empty((k, q.shape[1]))
        code = np.empty(k, dtype=np.int64)
        err = np.empty(k)
        its = np.empty(k, dtype=np.int64)
        pad = [0.0] * (it - history.shape[1])  # iterations the stall test no longer reads
        mus = [None] * k if mu is None else mu.tolist()
        rows = zip(targets.tolist(), q.tolist(), caps.tolist(), history.tolist(), mus, strict=True)
        for i, (t, g, cap, past, m) in enumerate(rows):
            qe, status, err[i], its[i] = start(t, tuple(g), cap, (it, pad + past, m))
            q_out[i], code[i] = qe, STATUS_CODES[status]
        return q_out, code, err, its

    def solve_batch(
        self,
        targets: Sequence[Sequence[float]] | FloatArray,
        q0: Sequence[Sequence[float]] | FloatArray,
        mode: str = "auto",
    ) -> BatchResult:
        """Solve IK for N targets, each from its own initial guess.

        Args:
            targets: (N, 2) positions (x, y) [m] or (N, 3) poses (x, y, φ) [m, m, rad].
            q0: (N, n) initial guesses, or one (n,) guess for every target.
            mode: ``batch`` (the batched engine; an error if this solver has
                none), ``scalar`` (one :meth:`solve` per target) or ``auto``
                (batched where possible).

        Returns:
            Arrays, row i the result of target i; ``mode`` says which path ran.

        Raises:
            TargetError, SolverError: malformed targets, guesses or mode.
        """
        t, q = batch_inputs(self.model, self.target_sizes, targets, q0, mode)
        reason = self.batch_reason
        if mode == "batch" and reason:
            raise SolverError(f"solver {self.spec!r} cannot run batched: {reason}", value=mode)
        method = self.method
        if mode == "scalar" or reason or not isinstance(method, BatchStepper):
            return solve_each(self, t, q)
        start = time.perf_counter()
        kin = planar_kinematics(self.model)
        per_target = (
            self._per_target if t.shape[1] in self._kernel_sizes else self._per_target_general
        )
        out = run_batch(kin, self._limits, method, self.config.loop, t, q, per_target)
        viol = limit_violations(out.q, self.model.lower, self.model.upper)
        status = out.status()
        limited = self.method.limited
        claimed = (status == CONVERGED) & ((viol <= LIMIT_TOL) | (not limited))
        return BatchResult(
            self.spec,
            "batch",
            out.q,
            status,
            claimed,
            out.error,
            out.iterations,
            out.restarts,
            viol,
            time.perf_counter() - start,
        )


def make_solver(model: ChainModel, spec: str, common: Mapping[str, Any] | None = None) -> AnySolver:
    """A solver for ``spec`` (``NAME[key=value,...]``) with ``common`` options on ``model``.

    A ``peer:NAME`` spec gives a :class:`~ikcompare.solvers.peers.solver.PeerSolver`
    (another IK library behind the same interface).
    """
    return build_solver(model, resolve(spec, common))


def build_solver(model: ChainModel, config: SolverConfig | PeerConfig) -> AnySolver:
    """The solver of a resolved ``config`` on ``model`` (a report resolves each spec once)."""
    if isinstance(config, PeerConfig):
        return PeerSolver(model, config)
    return Solver(model, config)


def run_solver(
    spec: str,
    model: ChainModel,
    target: Sequence[float],
    q0: Sequence[float] | FloatArray,
    options: Mapping[str, Any] | None = None,
) -> IKResult:
    """Solve once with ``spec``; repeated calls reuse one prepared solver per model."""
    from ikcompare.models import ChainModel

    if not isinstance(model, ChainModel):
        raise SolverError(
            f"model = {type(model).__name__}: expected a ChainModel (chain.build())", value=None
        )
    if options is not None and not isinstance(options, Mapping):
        raise SolverError(
            f"options = {options!r}: expected a mapping of option names to values", value=options
        )
    if not isinstance(spec, str):
        raise SolverError(f"spec = {spec!r}: expected a solver spec string NAME[key=value,...]")
    key = (spec, tuple(sorted((options or {}).items())))
    cache = model.solver_cache
    solver: AnySolver | None = cache.get(key)
    if solver is None:
        solver = make_solver(model, spec, options)
        if len(cache) >= _CACHE_SIZE:
            cache.pop(next(iter(cache)))
        cache[key] = solver
    return solver.solve(target, q0)
