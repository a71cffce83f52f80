r"""The stop rule of every iterative solve, named once.

At iteration :math:`k` of a start, with task error :math:`E_k`, the first rule that holds
ends it (later rules in this list win when several hold at once, in every path):

1. :math:`E_k` not finite → ``non_finite``;
2. :math:`E_k \le` ``tol`` → ``converged``;
3. :math:`k =` the cap (``max_iterations`` or what the budget leaves) → ``max_iterations``;
4. :math:`k \ge w` and :math:`E_k > (1 - r)\,E_{k-w}` (``stall_window`` :math:`w`,
   ``stall_ratio`` :math:`r`) → ``stalled``;
5. the time limit has passed → ``time_limit``;
6. the method's step fails (a QP) → ``qp_failed``; its norm is not finite →
   ``non_finite``; its norm is at most :data:`VANISH` → ``stalled``.

The per-target loop (:mod:`~ikcompare.solvers.core.loop`) and the peer loop
(:mod:`~ikcompare.solvers.peers.loop`) apply rules 1–4 through :func:`error_status`; the
batched engine (:mod:`~ikcompare.solvers.batch.loop`) applies them to rows with
:func:`stalled` and the same constants, and the two- and three-joint kernels inline
them (no call in their hot loops). The defaults of ``tol``, the cap, :math:`w` and :math:`r` are
:class:`~ikcompare.solvers.core.loop_options.LoopOptions`'. A property test pins the four
paths to the same statuses and iterations.
"""

from __future__ import annotations

import math
from typing import Any

from ikcompare.solvers.core.result import CONVERGED, MAX_ITERATIONS, NON_FINITE, STALLED

#: A step no longer than this [rad or m] ends the start as ``stalled``.
VANISH = 1e-15


def stalled(err: Any, err_window_ago: Any, ratio: float) -> Any:
    r""":math:`E_k > (1 - r)\,E_{k-w}`: the error fell by less than the ratio (floats or rows)."""
    return err > (1.0 - ratio) * err_window_ago


def error_status(
    err: float, it: int, cap: int, history: list[float], window: int, ratio: float, tol: float
) -> str | None:
    """Rules 1–4 at iteration ``it`` (task error ``err``), or None when none holds.

    ``history`` holds :math:`E_0 … E_{k-1}`; ``err`` is appended to it when the start
    goes on past the cap test (the stall test compares with :math:`E_{k-w}`).
    """
    if not math.isfinite(err):
        return NON_FINITE
    if err <= tol:
        return CONVERGED
    if it == cap:
        return MAX_ITERATIONS
    history.append(err)
    if window and it >= window and stalled(err, history[it - window], ratio):
        return STALLED
    return None
