r"""The stepping loop around a differential-IK library (pink, mink).

Such a library computes one velocity :math:`v` per call, the solution of a QP
over the task and the limits; a step is :math:`q \leftarrow q \oplus v\,dt`.
The adapter repeats it from :math:`q_0` until the position error by the
library's own FK is within ``tol`` (``converged``), ``max_iterations`` steps
were taken, or the error fell by less than a factor :math:`1 - 10^{-3}` over 10
steps (``stalled``): the stop rules of ikcompare's own loop. An exception from
the library's solver ends the search with status ``qp_failed``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ikcompare.solvers.core.result import CONVERGED, MAX_ITERATIONS, QP_FAILED, STALLED, FloatArray
from ikcompare.solvers.peers.info import PeerOutcome, PeerSettings

#: QP backend the differential-IK libraries are asked to use (their READMEs use daqp).
QP_SOLVER = "daqp"
#: Tikhonov damping of their QP: their default, 1e-12, raises NoSolutionFound with daqp on
#: 9–12 % of redundant position-only RRR starts (measured with pink); 1e-6 does not.
DAMPING = 1e-6
#: Stall rule of the loop: the error must fall by ``STALL_RATIO`` over ``STALL_WINDOW`` steps.
STALL_WINDOW = 10
STALL_RATIO = 1e-3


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
    for it in range(settings.max_iterations + 1):
        if err <= settings.tol:
            return PeerOutcome(q, CONVERGED, True, None, err, it)
        if it == settings.max_iterations:
            break
        history.append(err)
        if it >= STALL_WINDOW and err > (1.0 - STALL_RATIO) * history[it - STALL_WINDOW]:
            return PeerOutcome(q, STALLED, False, None, err, it)
        try:
            q = step(q)
        except Exception as exc:  # the library's QP failed or refused: a status, not a crash
            return PeerOutcome(
                q, QP_FAILED, False, None, err, it, extras={"error": type(exc).__name__}
            )
        err = error(q)
        if not math.isfinite(err):
            break
    return PeerOutcome(q, MAX_ITERATIONS, False, None, err, settings.max_iterations)
