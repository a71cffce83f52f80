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

**The tail.** A block pays numpy's per-call overhead on every iteration, however
few of its problems still iterate: two problems that run to the iteration cap
would keep a block of thousands going for a thousand more iterations. When at
most :data:`TAIL` problems of a start still iterate, the per-target solver given as
``tail`` (:class:`PerTarget`) finishes that start for them, one problem after
another, from the iterate each has reached (with the errors the stall test reads and
LM's μ: :meth:`BatchStepper.batch_state`), and they go on to their next start in the
block with the others. When at
most :data:`LAST` problems of the block are left (a multi-start solve's last ones),
they leave the block: the per-target solver takes each up at the start it is at,
with the counts and the best result of the starts before (:class:`Handed`), so no
start is paid twice. On the general path (no per-target start of its own), the
problems left in a start leave the block whole and are solved again from their
initial guesses. The per-target path gives the batched path's answer bit for bit
(tested), so the rows do not change; only the time does.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.batch.result import limit_violations
from ikcompare.solvers.core.crossing import PIN_TOL, descent_columns, pick_columns
from ikcompare.solvers.core.kinematics import PlanarKinematics
from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.method import BatchStepper
from ikcompare.solvers.core.problem import TWO_PI, JointBox
from ikcompare.solvers.core.result import (
    BUDGET,
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    QP_FAILED,
    STALLED,
    STATUS_CODES,
    STATUSES,
    FloatArray,
)
from ikcompare.solvers.core.small_linalg import dot_rows
from ikcompare.solvers.core.stop_rule import VANISH, stalled
from ikcompare.solvers.core.task_space import TASK_SPACES

#: Targets per block.
BLOCK = 32768
#: At most this many problems still iterating in a start: the per-target solver
#: (``tail``) finishes their start, from where each is. Measured (``docs/DECISIONS.md``):
#: 48 was the fastest of 16, 32, 48, 64, 96, 128 and 256 on 20,000 RRR targets from
#: random starts at a cap of 1000 iterations, and alike with 16 at the default cap.
TAIL = 48
#: At most this many problems of a block left (between two starts): they leave the block,
#: each taken up per target at the start it is at (where the kernel can resume). Measured
#: on the default reports' chunks and maps against 16, 48 and 384 (``docs/DECISIONS.md``).
LAST = 128
#: Code of a problem handed to the per-target solver (not a status).
_HANDED = -2


class Handed:
    """The state of ``k`` problems handed to the tail, at the start each was in.

    Attributes:
        first: (k,) bool: handed in its first start (solved again from ``q0``).
        start: (k, n) where that start began.
        total, restarts, crossings, used: (k,) int: iterations, restarts and limit
            crossings of the starts before it, and the crossing bits they spent.
        best_q, best_error, best_code: the best start before it (q (k, n), error,
            status code), in the per-target loop's sense.
    """

    def __init__(
        self,
        rows: np.ndarray,
        first: np.ndarray,
        st: _Rows,
        best: tuple[FloatArray, FloatArray, np.ndarray],
    ) -> None:
        """The state of the block's columns ``rows`` (``best``: ``(q (n, m), error, code)``)."""
        self.first = first[rows]
        self.start = st.start[:, rows].T
        self.total, self.restarts = st.total[rows], st.restarts[rows]
        self.crossings, self.used = st.crossings[rows], st.used[rows]
        self.best_q, self.best_error = best[0][:, rows].T, best[1][rows]
        self.best_code = best[2][rows]


#: ``rows(targets (k, r), q0 (k, n), handed)`` → ``(q (k, n), status codes, errors,
#: iterations, restarts)``: the per-target solves of ``k`` problems (see :class:`Handed`).
Tail = Callable[
    [FloatArray, FloatArray, Handed],
    tuple[FloatArray, np.ndarray, FloatArray, np.ndarray, np.ndarray],
]
#: ``start(targets (k, r), q (k, n), caps (k,), it, history (k, w), mu (k,) or None)`` →
#: ``(q (k, n), status codes, errors, iterations)``: the rest of one start of ``k``
#: problems per target, from the iterates ``q`` they reached at iteration ``it``, with the
#: errors of their last ``w`` iterations (the stall window's) and LM's μ.
Finish = Callable[
    [FloatArray, FloatArray, np.ndarray, int, FloatArray, FloatArray | None],
    tuple[FloatArray, np.ndarray, FloatArray, np.ndarray],
]


@dataclass(frozen=True)
class PerTarget:
    """The per-target solver a block hands its last problems to (see the module).

    Attributes:
        rows: Solves problems whole, or takes them up at a later start.
        start: Finishes one start of problems (the kernels' own start); None where
            there is none (the general path), and problems then leave whole.
    """

    rows: Tail
    start: Finish | None = None


_CODE = STATUS_CODES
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
    r"""Task errors (r, M), Jacobians (r, n, M) and :math:`\|e\|_{task}` (M,) at ``q`` (n, M).

    ``targets`` (r, M); the batch axis is last throughout the engine.
    """
    rows = targets.shape[0]
    fk, jac = kin.fk_jacobian_t(q, rows)
    e = targets - fk
    err = np.sqrt(e[0] * e[0] + e[1] * e[1])  # the per-target loop's arithmetic, bit for bit
    if TASK_SPACES[rows].has_angle:
        d = e[2]
        e[2] = d - TWO_PI * np.round(d / TWO_PI)
        err = np.maximum(err, np.abs(e[2]))
    return e, jac, err


def run_batch(
    kin: PlanarKinematics,
    limits: JointBox,
    method: BatchStepper,
    loop: LoopOptions,
    targets: FloatArray,
    q0: FloatArray,
    tail: PerTarget | None = None,
) -> BatchOutput:
    """Solve every row of ``targets`` (N, r) from ``q0`` (N, n); never raises on failure.

    ``tail``: the per-target solver that finishes a block's last problems (see the module).
    """
    out = BatchOutput(targets.shape[0], q0.shape[1])
    for s in range(0, targets.shape[0], BLOCK):
        e = min(targets.shape[0], s + BLOCK)
        t = np.ascontiguousarray(targets[s:e].T)
        q = np.ascontiguousarray(q0[s:e].T)
        _run_block(kin, limits, method, loop, t, q, out, s, tail)
    return out


def _run_block(
    kin: PlanarKinematics,
    limits: JointBox,
    method: BatchStepper,
    loop: LoopOptions,
    targets: FloatArray,
    q0: FloatArray,
    out: BatchOutput,
    offset: int,
    tail: PerTarget | None,
) -> None:
    m = targets.shape[1]
    limited = method.limited
    start = limits.project_columns(q0) if limited else q0.copy()
    best_q = start.copy()
    best_err = np.full(m, np.inf)
    best_code = np.full(m, _MAXIT)
    total = np.zeros(m, dtype=np.int64)
    restarts = np.zeros(m, dtype=np.int64)
    crossings = np.zeros(m, dtype=np.int64)
    used = np.zeros(m, dtype=np.int64)
    done = np.zeros(m, dtype=bool)
    handed = np.zeros(m, dtype=bool)
    handed_first = np.zeros(m, dtype=bool)
    draws = _Draws(limits, loop.seed)
    n_cross = loop.crossings if limited and any(limits.crossable) else 0
    lim_lo, lim_hi = limits.lower, limits.upper
    first = True
    resumes = tail is not None and tail.start is not None
    while True:
        idx = np.nonzero(~done)[0]
        if idx.size == 0:
            break
        if resumes and idx.size <= LAST:  # the block's last problems: per target, from here
            handed[idx] = done[idx] = True
            handed_first[idx] = first
            break
        cap = np.full(idx.size, loop.max_iterations, dtype=np.int64)
        if loop.budget:
            cap = np.minimum(cap, loop.budget - total[idx])
        method.batch_begin(idx.size)
        q, code, err, its = _batch_start(
            kin, limits, method, loop, targets[:, idx], start[:, idx], q0[:, idx], cap,
            (TAIL, tail.start) if tail is not None else None,
        )  # fmt: skip
        gone_tail = code == _HANDED
        if gone_tail.any():
            handed[idx[gone_tail]] = done[idx[gone_tail]] = True
            handed_first[idx[gone_tail]] = first
            keep = ~gone_tail
            idx, q, code, err, its = idx[keep], q[:, keep], code[keep], err[keep], its[keep]
        total[idx] += its
        inside = limit_violations(q.T, lim_lo, lim_hi) <= LIMIT_TOL
        ok = (code == _CONV) & (inside if limited else True)
        better = ok | (err < best_err[idx]) | first
        first = False
        sel = idx[better]
        best_q[:, sel] = q[:, better]
        best_err[sel] = err[better]
        best_code[sel] = code[better]
        done[idx[ok]] = True
        state = _Rows(start, total, restarts, crossings, used, done, best_code)
        start = _next_starts(kin, limits, loop, targets, state, idx, q, code, ok, n_cross, draws)
    sl = slice(offset, offset + m)
    out.q[sl] = best_q.T
    out.code[sl] = best_code
    out.error[sl] = best_err
    out.iterations[sl] = total
    out.restarts[sl] = restarts
    if tail is not None and handed.any():
        rows = np.flatnonzero(handed)
        at = offset + rows
        state = _Rows(start, total, restarts, crossings, used, done, best_code)
        given = Handed(rows, handed_first, state, (best_q, best_err, best_code))
        tq, tcode, terr, tits, trest = tail.rows(targets[:, rows].T, q0[:, rows].T, given)
        out.q[at], out.code[at], out.error[at] = tq, tcode, terr
        out.iterations[at], out.restarts[at] = tits, trest


class _Rows:
    """A block's per-row state between starts (arrays aligned with the block's columns)."""

    def __init__(
        self,
        start: FloatArray,
        total: np.ndarray,
        restarts: np.ndarray,
        crossings: np.ndarray,
        used: np.ndarray,
        done: np.ndarray,
        best_code: np.ndarray,
    ) -> None:
        self.start, self.total, self.restarts, self.crossings = start, total, restarts, crossings
        self.used, self.done, self.best_code = used, done, best_code


def _next_starts(
    kin: PlanarKinematics,
    limits: JointBox,
    loop: LoopOptions,
    targets: FloatArray,
    st: _Rows,
    idx: np.ndarray,
    q: FloatArray,
    code: np.ndarray,
    ok: np.ndarray,
    n_cross: int,
    draws: _Draws,
) -> FloatArray:
    """Each failed row's next start, in the per-target loop's order (the new ``start``).

    A limit crossing where one applies (:mod:`crossing`), else the row's next random
    restart (its k-th: draw k), else the row is done; a row whose budget is spent is
    done, ``budget_exhausted`` if another start would have followed.
    """
    joint = np.full(idx.size, -1, dtype=np.int64)
    may = ~ok & ((code == _STALL) | (code == _MAXIT)) & (st.crossings[idx] < n_cross)
    if may.any():
        e, jac, _ = residual(kin, targets[:, idx[may]], q[:, may])
        j, bits = pick_columns(
            q[:, may], descent_columns(e, jac), limits.lo, limits.hi, limits.crossable,
            st.used[idx[may]],
        )  # fmt: skip
        joint[may] = j
        st.used[idx[may]] |= np.where(j >= 0, bits, 0)
    cross = joint >= 0
    if loop.budget:
        spent = ~ok & (st.total[idx] >= loop.budget)
        gone = idx[spent]
        more = cross[spent] | (st.restarts[gone] < loop.restarts)  # another start would follow
        bc = st.best_code
        bc[gone] = np.where(more & (bc[gone] != _CONV), _BUDGET, bc[gone])
        st.done[gone] = True
        cross &= ~spent
    start = st.start.copy()
    rows = idx[cross]
    if rows.size:
        st.crossings[rows] += 1
        moved = q[:, cross].copy()
        at = joint[cross]
        cols = np.arange(rows.size)
        on_lo = np.abs(moved[at, cols] - limits.lower[at]) <= PIN_TOL
        moved[at, cols] = np.where(on_lo, limits.upper[at], limits.lower[at])
        start[:, rows] = moved
    rest = idx[~cross & ~st.done[idx]]
    again = rest[st.restarts[rest] < loop.restarts]
    st.done[rest[st.restarts[rest] >= loop.restarts]] = True
    for k in np.unique(st.restarts[again]):  # the k-th restart of each row: draw k
        these = again[st.restarts[again] == k]
        start[:, these] = draws.get(int(k))[:, None]
    st.restarts[again] += 1
    return start


class _Draws:
    """The restarts' random legal starts, ``default_rng(seed)``'s draws in order, kept."""

    def __init__(self, limits: JointBox, seed: int) -> None:
        self.limits, self.seed = limits, seed
        self.rng: np.random.Generator | None = None
        self.draws: list[FloatArray] = []

    def get(self, k: int) -> FloatArray:
        """Draw ``k`` (0-based)."""
        while len(self.draws) <= k:
            if self.rng is None:
                self.rng = np.random.default_rng(self.seed)
            self.draws.append(self.limits.random_legal(self.rng))
        return self.draws[k]


#: The working set is compacted when fewer than this share of its columns still iterate.
COMPACT = 0.6


def _batch_start(
    kin: PlanarKinematics,
    limits: JointBox,
    method: BatchStepper,
    loop: LoopOptions,
    targets: FloatArray,
    q: FloatArray,
    q0: FloatArray,
    cap: np.ndarray,
    tail: tuple[int, Finish | None] | None = None,
) -> tuple[FloatArray, np.ndarray, FloatArray, np.ndarray]:
    """One start of every problem; ``(q (n, M), status code, error, iterations)``.

    ``q0`` is each problem's initial guess (the method's reference, e.g. of a
    null-space objective); ``q`` where this start begins. A problem that stops
    is recorded at once and no longer counts; its column leaves the arrays at
    the next compaction (when fewer than :data:`COMPACT` of them still iterate).
    ``tail = (at, finish)``: when at most ``at`` problems still iterate, ``finish``
    runs the rest of their start per target, or (None) they stop with the code
    ``_HANDED`` (for the per-target solver; see the module).
    """
    tail_at, finish = tail if tail is not None else (-1, None)
    m = targets.shape[1]
    q_out = np.empty_like(q)
    code_out = np.empty(m, dtype=np.int64)
    err_out = np.empty(m)
    its_out = np.empty(m, dtype=np.int64)
    if m == 0:
        return q_out, code_out, err_out, its_out
    e, jac, err = residual(kin, targets, q)
    hist = np.empty((loop.stall_window + 1, m))
    w = _Working(np.arange(m), q, e, jac, err, targets, q0, cap, hist)
    alive = np.ones(m, dtype=bool)
    it, cap_min = 0, int(cap.min())
    with np.errstate(all="ignore"):  # columns that stopped may overflow; they are ignored
        while True:
            ending = _error_ending(w, alive, it, cap_min, loop)
            if ending.any():
                stop = _error_stops(w, ending, it, loop.tol)
                alive = w.record(stop, it, alive, q_out, code_out, err_out, its_out)
                if not alive.any():
                    break
            dq, failed = method.batch_step(limits, w.q, w.e, w.jac, w.err, w.q0)
            norm = np.sqrt(dot_rows(dq, dq))  # the per-target loop's sum, in order
            ending = alive & ~((norm > VANISH) & (norm < math.inf))
            if failed is not None and failed.any():
                ending |= alive & failed
            if ending.any():
                stop = np.full(w.ids.size, -1, dtype=np.int64)
                stop[ending] = _STALL
                stop[ending & ~np.isfinite(norm)] = _NONF
                if failed is not None:
                    stop[ending & failed] = _QPF
                alive = w.record(stop, it, alive, q_out, code_out, err_out, its_out)
                if not alive.any():
                    break
            left = int(alive.sum())
            if left <= tail_at:
                state = (it, loop.stall_window, method.batch_state())
                _leave(w, alive, state, finish, (q_out, code_out, err_out, its_out))
                break
            if left < COMPACT * alive.size:
                w, dq, norm = w.select(alive, method), dq[:, alive], norm[alive]
                alive = np.ones(w.ids.size, dtype=bool)
                cap_min = int(w.cap.min())
            q_new = _step(w.q, dq, norm, loop.step_max)
            if method.limited:
                q_new = limits.project_columns(q_new)
            e_new, jac_new, err_new = residual(kin, w.targets, q_new)
            acc = method.batch_accept(w.e, e_new)
            if acc is None or acc.all():
                w.q, w.e, w.jac, w.err = q_new, e_new, jac_new, err_new
            else:
                w.q = np.where(acc, q_new, w.q)
                w.e = np.where(acc, e_new, w.e)
                w.jac = np.where(acc, jac_new, w.jac)
                w.err = np.where(acc, err_new, w.err)
            it += 1
    return q_out, code_out, err_out, its_out


def _leave(
    w: _Working,
    alive: np.ndarray,
    state: tuple[int, int, FloatArray | None],
    finish: Finish | None,
    out: tuple[FloatArray, np.ndarray, FloatArray, np.ndarray],
) -> None:
    """The ``alive`` columns leave the start, finished per target or handed over.

    ``state = (it, window, mu)``: the iteration they are at, the stall window and the
    method's per-column state (LM's μ, or None). ``finish`` takes their start up at the
    iterate each has reached, with the errors of its last ``window`` iterations (the
    stall test's); without one, they are recorded as ``_HANDED``.
    """
    q_out, code_out, err_out, its_out = out
    it, window, mu = state
    if finish is None:
        w.record(np.where(alive, _HANDED, -1), it, alive, q_out, code_out, err_out, its_out)
        return
    ids = w.ids[alive]
    back = min(it, window)  # the ring's rows of iterations it - back ... it - 1, in order
    history = w.hist[[j % (window + 1) for j in range(it - back, it)]][:, alive].T
    got = finish(w.targets[:, alive].T, w.q[:, alive].T, w.cap[alive], it, history,
                 None if mu is None else mu[alive])  # fmt: skip
    fq, fcode, ferr, fits = got
    q_out[:, ids] = fq.T
    code_out[ids], err_out[ids], its_out[ids] = fcode, ferr, fits


def _error_ending(
    w: _Working, alive: np.ndarray, it: int, cap_min: int, loop: LoopOptions
) -> np.ndarray:
    """Which live columns stop at iteration ``it`` by rules 1-4 on the error.

    :func:`_error_stops` gives their codes. The error goes into the stall window's
    history first. ``cap_min``: the smallest cap of the working set (no column can
    reach its cap before it).
    """
    window = loop.stall_window
    if window:
        w.hist[it % (window + 1)] = w.err
    going = (w.err > loop.tol) & (w.err < math.inf)
    if window and it >= window:
        going &= ~stalled(w.err, w.hist[(it - window) % (window + 1)], loop.stall_ratio)
    if it >= cap_min:
        going &= w.cap != it
    ending: np.ndarray = np.greater(alive, going)  # alive and not going, in one call
    return ending


def _error_stops(w: _Working, ending: np.ndarray, it: int, tol: float) -> np.ndarray:
    """The stop codes of the columns in ``ending`` at iteration ``it`` (-1 elsewhere).

    The per-target loop's priorities: non-finite, else converged, else the iteration
    cap, else stalled (``ending`` holds exactly the columns one of them applies to).
    """
    stop = np.full(w.ids.size, -1, dtype=np.int64)
    stop[ending] = _STALL
    stop[ending & (w.cap == it)] = _MAXIT
    stop[ending & (w.err <= tol)] = _CONV
    stop[ending & ~np.isfinite(w.err)] = _NONF
    return stop


def _step(q: FloatArray, dq: FloatArray, norm: FloatArray, step_max: float) -> FloatArray:
    """``q + dq``, each step scaled down to ``step_max`` when longer (as the per-target loop)."""
    if math.isfinite(step_max):
        scale = np.where(norm > step_max, step_max / norm, 1.0)
        out: FloatArray = q + scale * dq
        return out
    return q + dq


class _Working:
    """The columns of one start still in the arrays (aligned with ``ids``)."""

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

    def record(
        self,
        stop: np.ndarray,
        it: int,
        alive: np.ndarray,
        q_out: FloatArray,
        code_out: np.ndarray,
        err_out: FloatArray,
        its_out: np.ndarray,
    ) -> np.ndarray:
        """Record the columns with a stop code (not ``-1``); the new ``alive`` mask."""
        ended = stop != -1
        if not ended.any():
            return alive
        gone = self.ids[ended]
        q_out[:, gone] = self.q[:, ended]
        code_out[gone] = stop[ended]
        err_out[gone] = self.err[ended]
        its_out[gone] = it
        return alive & ~ended

    def select(self, keep: np.ndarray, method: BatchStepper) -> _Working:
        """The working set without the columns where ``keep`` is false."""
        method.batch_select(keep)
        return _Working(
            self.ids[keep],
            self.q[:, keep],
            self.e[:, keep],
            self.jac[..., keep],
            self.err[keep],
            self.targets[:, keep],
            self.q0[:, keep],
            self.cap[keep],
            self.hist[:, keep],
        )
