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

The per-target loop (:mod:`~ikcompare.solvers.core.loop`), the batched engine
(:mod:`~ikcompare.solvers.batch.loop`) and the two-joint kernel apply it with these
constants and this predicate; a property test pins the paths to the same statuses and
iterations, bit for bit.
"""

from __future__ import annotations

from typing import Any

#: A step no longer than this [rad or m] ends the start as ``stalled``.
VANISH = 1e-15


def stalled(err: Any, err_window_ago: Any, ratio: float) -> Any:
    r""":math:`E_k > (1 - r)\,E_{k-w}`: the error fell by less than the ratio (floats or rows)."""
    return err > (1.0 - ratio) * err_window_ago
