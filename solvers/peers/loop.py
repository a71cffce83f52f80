r"""The stepping loop around a differential-IK library (pink, mink).

Such a library computes one velocity :math:`v` per call, the solution of a QP
over the task and the limits; a step is :math:`q \leftarrow q \oplus v\,dt`.
The adapter repeats it from :math:`q_0` under the stop rule of ikcompare's own
loop (:func:`~ikcompare.solvers.core.stop_rule.error_status`, with the loop's default
stall window and ratio): the position error by the library's own FK within ``tol``
(``converged``), not finite (``non_finite``), ``max_iterations`` steps taken, or a fall
by less than the stall ratio over the stall window (``stalled``). An exception from the
library's solver ends the search with status ``qp_failed``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.result import CONVERGED, QP_FAILED, FloatArray
from ikcompare.solvers.core.stop_rule import error_status
from ikcompare.solvers.peers.info import PeerOutcome, PeerSettings

#: QP backend the differential-IK libraries are asked to use (their READMEs use daqp).
QP_SOLVER = "daqp"
#: Tikhonov damping of their QP: their default, 1e-12, raises NoSolutionFound with daqp on
#: 9–12 % of redundant position-only RRR starts (measured with pink); 1e-6 does not.
DAMPING = 1e-6
#: The stall rule: ikcompare's loop defaults (the error must fall by the ratio over the window).
STALL_WINDOW = LoopOptions().stall_window
STALL_RATIO = LoopOptions().stall_ratio


def step_loop(
    settings: PeerSettings,
    q0: FloatArray,
    error: Callable[[FloatArray], float],
    step: Callable[[FloatArray], FloatArray],
) -> PeerOutcome:
    """Run ``q ← step(q)`` from ``q0`` while ``error(q)`` [m] is above ``settings.tol``."""
    q = np.array(q0, dtype=np.float64)
    history: list[float] = []
    err = error(q)
    cap = settings.max_iterations
    for it in range(cap + 1):
        status = error_status(err, it, cap, history, STALL_WINDOW, STALL_RATIO, settings.tol)
        if status is not None:
            return PeerOutcome(q, status, status == CONVERGED, None, err, it)
        try:
            q = step(q)
        except Exception as exc:  # the library's QP failed or refused: a status, not a crash
            return PeerOutcome(
                q, QP_FAILED, False, None, err, it, extras={"error": type(exc).__name__}
            )
        err = error(q)
    raise AssertionError("unreachable")  # pragma: no cover: the cap test ends the loop
