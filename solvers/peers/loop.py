r"""The stepping loop around a differential-IK library (pink, mink).

Such a library computes one velocity :math:`v` per call, the solution of a QP
over the task and the limits; a step is :math:`q \leftarrow q \oplus v\,dt`.
The adapter repeats it from :math:`q_0` under the stop rule of ikcompare's own
loop (:func:`~ikcompare.solvers.core.stop_rule.error_status`, with the loop's default
stall window and ratio): the task error by the library's own FK within ``tol`` (the
position, and for a pose target the angle about z too: :func:`pose_error`)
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


def rotation_z(target: tuple[float, ...]) -> np.ndarray:
    r"""The tip rotation a target asks for: :math:`R_z(\varphi)` for a pose, else I (3 × 3)."""
    out = np.eye(3)
    if len(target) == 3:
        c, s = np.cos(target[2]), np.sin(target[2])
        out[:2, :2] = [[c, -s], [s, c]]
    return out


def pose_error(target: tuple[float, ...], p: np.ndarray, rotation: np.ndarray) -> float:
    """The task error by the library's own FK: max(position [m], |angle| [rad] for a pose)."""
    err = float(np.hypot(p[0] - target[0], p[1] - target[1]))
    if len(target) == 3:
        angle = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
        err = max(err, abs(float(np.remainder(target[2] - angle + np.pi, 2 * np.pi) - np.pi)))
    return err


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
