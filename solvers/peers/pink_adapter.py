"""Adapter for pink (``pin-pink``): differential IK on Pinocchio, a QP per step through qpsolvers.

One step is ``pink.solve_ik(configuration, [FrameTask("tip", position_cost=1,
orientation_cost=0)], dt=1, solver="daqp", damping=1e-6)`` with pink's default
limits (the model's configuration limit, gain 0.5, and its velocity limit),
integrated in place; :mod:`peer_loop` repeats it. pink has no success flag and
no loop of its own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.peers.info import PeerInfo, PeerOutcome, PeerSettings
from ikcompare.solvers.peers.loop import DAMPING, QP_SOLVER, pose_error, rotation_z, step_loop

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray


class PinkCore:
    """pink prepared on one chain (its own Pinocchio model, built from the URDF)."""

    def __init__(self, model: ChainModel, settings: PeerSettings) -> None:
        """Build pink's model from the chain's URDF and a position-only frame task."""
        import pink
        import pinocchio as pin

        from ikcompare.models.urdf_writer import TIP_LINK, chain_urdf

        self._pin = pin
        self._pink = pink
        self.settings = settings
        self.model = pin.buildModelFromXML(chain_urdf(model.chain))
        self.data = self.model.createData()
        self.task = pink.tasks.FrameTask(TIP_LINK, position_cost=1.0, orientation_cost=0.0)
        self.pose_task = pink.tasks.FrameTask(TIP_LINK, position_cost=1.0, orientation_cost=1.0)
        self.tip = TIP_LINK

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """Step pink from ``q0`` until the tip is within ``tol`` of ``target``."""
        pin, pink = self._pin, self._pink
        goal = np.array([target[0], target[1], 0.0])
        task = self.pose_task if len(target) == 3 else self.task
        task.set_target(pin.SE3(rotation_z(target), goal))
        conf = pink.Configuration(self.model, self.data, np.array(q0, dtype=np.float64))

        def error(q: FloatArray) -> float:
            tip = conf.get_transform_frame_to_world(self.tip)
            return pose_error(target, tip.translation, tip.rotation)

        def step(q: FloatArray) -> FloatArray:
            v = pink.solve_ik(conf, [task], 1.0, solver=QP_SOLVER, damping=DAMPING)
            conf.integrate_inplace(v, 1.0)
            return np.array(conf.q, dtype=np.float64)

        return step_loop(self.settings, conf.q, error, step)


INFO = PeerInfo(
    name="pink",
    library="pink.solve_ik (pin-pink), stepped by ikcompare",
    distribution="pin-pink",
    module="pink",
    summary="pink: differential IK on Pinocchio, one QP per step (daqp), stepped to convergence",
    limits="pink's default limits from the URDF: ConfigurationLimit (gain 0.5) and the "
    "velocity limit (10 rad/s, dt = 1 s); safety_break on (a start outside the limits raises)",
    stop="position error by pink's FK <= tol [m] (ikcompare's loop around solve_ik)",
    iteration_cap="max_iterations steps of solve_ik; stalled after 10 steps without a 1e-3 "
    "relative decrease",
    failure_signal="none of its own (no success flag); exceptions NoSolutionFound, "
    "NotWithinConfigurationLimits",
    on_failure="the last iterate",
    differs="damping 1e-6 instead of pink's 1e-12 (with daqp, 1e-12 raises NoSolutionFound "
    "on 9-12 % of redundant position-only starts); dt = 1 s with task gain 1, so one step "
    "is a full damped Gauss-Newton step",
    make=PinkCore,
    target_sizes=(2, 3),
)
