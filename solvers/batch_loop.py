r"""The iteration loop of :mod:`ik_loop`, over arrays of targets (the batched engine).

Same starts, step, ``step_max`` scaling, projection, step acceptance, stall
rule, iteration cap, budget, restarts and statuses as the per-target loop, for
M problems at once with numpy: every iteration evaluates the planar FK and
Jacobian (:class:`PlanarKinematics`) of the working set, the method's batched
step, and removes the problems that stopped. Random restarts use the
sequence of ``default_rng(seed)`` draws, which is the per-target loop's for
every target. Work is cut into blocks of :data:`BLOCK` targets, so memory
stays bounded whatever N is.

Not batched (the per-target loop runs instead): a time limit or a trace.
"""

from __future__ import annotations

import math

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.batch_result import limit_violations
from ikcompare.solvers.ik_method import IKMethod
from ikcompare.solvers.ik_problem import TWO_PI, JointBox
from ikcompare.solvers.ik_result import (
    BUDGET,
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    QP_FAILED,
    STALLED,
    STATUSES,
    FloatArray,
)
from ikcompare.solvers.loop_options import LoopOptions
from ikcompare.solvers.planar_kinematics import PlanarKinematics

#: Targets per block.
BLOCK = 32768

_CODE = {s: i for i, s in enumerate(STATUSES)}
_CONV, _MAXIT, _STALL = _CODE[CONVERGED], _CODE[MAX_ITERATIONS], _CODE[STALLED]
_QPF, _NONF, _BUDGET = _CODE[QP_FAILED], _CODE[NON_FINITE], _CODE[BUDGET]
_STATUS_NAMES = np.array(STATUSES)


class BatchOutput:
    """Arrays of one batched solve (see :class:`BatchResult`)."""

    def __init__(self, n_targets: int, n: int) -> None:
        self.q = np.empty((n_targets, n))
        self.code = np.empty(n_targets, dtype=np.int64)
        self.error = np.empty(n_targets)
        self.iterations = np.zeros(n_targets, dtype=np.int64)
        self.restarts = np.zeros(n_targets, dtype=np.int64)

    def status(self) -> np.ndarray:
        """(N,) status names."""
        return _STATUS_NAMES[self.code]


def residual(
    kin: PlanarKinematics, targets: FloatArray, q: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""Task errors ``e`` (M, r), Jacobians (M, r, n) and :math:`\|e\|_{task}` (M,) at ``q``."""
    fk, jac = kin.fk_jacobian(q)
    rows = targets.shape[1]
    e = targets - fk[:, :rows]
    err = np.hypot(e[:, 0], e[:, 1])
    if rows == 3:
        d = e[:, 2]
        e[:, 2] = d - TWO_PI * np.round(d / TWO_PI)
        err = np.maximum(err, np.abs(e[:, 2]))
    return e, jac[:, :rows], err


def project(limits: JointBox, q: FloatArray) -> FloatArray:
    """Clip box joints to their limits; wrap full-circle joints into [l, l + 2π)."""
    lo, hi = limits.lower, limits.upper
    out: FloatArray = np.where(
        limits.circle, lo + np.remainder(q - lo, TWO_PI), np.minimum(np.maximum(q, lo), hi)
    )
    return out


def run_batch(
    kin: PlanarKinematics,
    limits: JointBox,
    method: IKMethod,
    loop: LoopOptions,
    targets: FloatArray,
    q0: FloatArray,
) -> BatchOutput:
    """Solve every row of ``targets`` (N, r) from ``q0`` (N, n); never raises on failure."""
    out = BatchOutput(targets.shape[0], q0.shape[1])
    for s in range(0, targets.shape[0], BLOCK):
        e = min(targets.shape[0], s + BLOCK)
        _run_block(kin, limits, method, loop, targets[s:e], q0[s:e], out, s)
    return out


def _run_block(
    kin: PlanarKinematics,
    limits: JointBox,
    method: IKMethod,
    loop: LoopOptions,
    targets: FloatArray,
    q0: FloatArray,
    out: BatchOutput,
    offset: int,
) -> None:
    m = targets.shape[0]
    limited = method.limited
    start = project(limits, q0) if limited else q0.copy()
    best_q = start.copy()
    best_err = np.full(m, np.inf)
    best_code = np.full(m, _MAXIT)
    total = np.zeros(m, dtype=np.int64)
    restarts = np.zeros(m, dtype=np.int64)
    done = np.zeros(m, dtype=bool)
    rng: np.random.Generator | None = None
    for attempt in range(loop.restarts + 1):
        idx = np.nonzero(~done)[0]
        if idx.size == 0:
            break
        cap = np.full(idx.size, loop.max_iterations, dtype=np.int64)
        if loop.budget:
            cap = np.minimum(cap, loop.budget - total[idx])
        method.batch_begin(idx.size)
        q, code, err, its = _batch_start(
            kin, limits, method, loop, targets[idx], start[idx], q0[idx], cap
        )
        total[idx] += its
        inside = limit_violations(q, limits.lower, limits.upper) <= LIMIT_TOL
        ok = (code == _CONV) & (inside if limited else True)
        better = ok | (err < best_err[idx]) | (attempt == 0)
        sel = idx[better]
        best_q[sel] = q[better]
        best_err[sel] = err[better]
        best_code[sel] = code[better]
        done[idx[ok]] = True
        if loop.budget:
            spent = ~ok & (total[idx] >= loop.budget)
            gone = idx[spent]
            if attempt < loop.restarts:
                best_code[gone] = np.where(best_code[gone] == _CONV, _CONV, _BUDGET)
            done[gone] = True
        if attempt < loop.restarts:
            left = idx[~done[idx]]
            restarts[left] += 1
            if rng is None:
                rng = np.random.default_rng(loop.seed)
            start = start.copy()
            start[left] = limits.random_legal(rng)
    sl = slice(offset, offset + m)
    out.q[sl] = best_q
    out.code[sl] = best_code
    out.error[sl] = best_err
    out.iterations[sl] = total
    out.restarts[sl] = restarts


def _batch_start(
    kin: PlanarKinematics,
    limits: JointBox,
    method: IKMethod,
    loop: LoopOptions,
    targets: FloatArray,
    q: FloatArray,
    q0: FloatArray,
    cap: np.ndarray,
) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]:
    """One start of every problem; ``(q, status code, error, iterations)`` per problem.

    ``q0`` is each problem's initial guess (the method's reference, e.g. of a
    null-space objective); ``q`` where this start begins.
    """
    m = targets.shape[0]
    q_out = np.empty_like(q)
    code_out = np.empty(m, dtype=np.int64)
    err_out = np.empty(m)
    its_out = np.empty(m, dtype=np.int64)
    window, ratio, tol, step_max = loop.stall_window, loop.stall_ratio, loop.tol, loop.step_max
    slots = window + 1
    hist = np.empty((m, slots))
    e, jac, err = residual(kin, targets, q)
    work = _Working(np.arange(m), q, e, jac, err, targets, q0, cap, hist)
    it = 0
    while True:
        w = work
        stop = np.full(w.ids.size, -1, dtype=np.int64)
        if window:  # priorities as in the per-target loop: later assignments win
            w.hist[:, it % slots] = w.err
            if it >= window:
                stop[w.err > (1.0 - ratio) * w.hist[:, (it - window) % slots]] = _STALL
        stop[w.cap == it] = _MAXIT
        stop[w.err <= tol] = _CONV
        stop[~np.isfinite(w.err)] = _NONF
        work = w.finish(stop, it, method, q_out, code_out, err_out, its_out)
        if work.ids.size == 0:
            break
        w = work
        dq, failed = method.batch_step(limits, w.q, w.e, w.jac, w.err, w.q0)
        norm = np.sqrt(np.einsum("ij,ij->i", dq, dq))
        stop = np.full(w.ids.size, -1, dtype=np.int64)
        stop[norm <= 1e-15] = _STALL
        stop[~np.isfinite(norm)] = _NONF
        stop[failed] = _QPF
        keep = stop < 0
        work = w.finish(stop, it, method, q_out, code_out, err_out, its_out)
        if work.ids.size == 0:
            break
        w = work
        if not keep.all():
            dq, norm = dq[keep], norm[keep]
        if math.isfinite(step_max):
            with np.errstate(divide="ignore", invalid="ignore"):
                scale = np.where(norm > step_max, step_max / norm, 1.0)
            q_new = w.q + scale[:, None] * dq
        else:
            q_new = w.q + dq
        if method.limited:
            q_new = project(limits, q_new)
        e_new, jac_new, err_new = residual(kin, w.targets, q_new)
        acc = method.batch_accept(w.err, err_new)
        if acc.all():
            w.q, w.e, w.jac, w.err = q_new, e_new, jac_new, err_new
        else:
            w.q = np.where(acc[:, None], q_new, w.q)
            w.e = np.where(acc[:, None], e_new, w.e)
            w.jac = np.where(acc[:, None, None], jac_new, w.jac)
            w.err = np.where(acc, err_new, w.err)
        it += 1
    return q_out, code_out, err_out, its_out


class _Working:
    """The problems of one start still iterating (rows aligned with ``ids``)."""

    def __init__(
        self,
        ids: np.ndarray,
        q: FloatArray,
        e: FloatArray,
        jac: FloatArray,
        err: FloatArray,
        targets: FloatArray,
        q0: FloatArray,
        cap: np.ndarray,
        hist: FloatArray,
    ) -> None:
        self.ids, self.q, self.e, self.jac, self.err = ids, q, e, jac, err
        self.targets, self.q0, self.cap, self.hist = targets, q0, cap, hist

    def finish(
        self,
        stop: np.ndarray,
        it: int,
        method: IKMethod,
        q_out: FloatArray,
        code_out: np.ndarray,
        err_out: FloatArray,
        its_out: np.ndarray,
    ) -> _Working:
        """Record the problems with a stop code (``>= 0``); the working set without them."""
        ended = stop >= 0
        if not ended.any():
            return self
        gone = self.ids[ended]
        q_out[gone] = self.q[ended]
        code_out[gone] = stop[ended]
        err_out[gone] = self.err[ended]
        its_out[gone] = it
        k = ~ended
        method.batch_select(k)
        return _Working(
            self.ids[k],
            self.q[k],
            self.e[k],
            self.jac[k],
            self.err[k],
            self.targets[k],
            self.q0[k],
            self.cap[k],
            self.hist[k],
        )
