"""Adapter for mink: differential IK on MuJoCo, a QP per step through qpsolvers.

The chain's URDF (with ``<mujoco><compiler fusestatic="false"/></mujoco>``, so
the tip stays a body) is loaded by MuJoCo. One step is ``mink.solve_ik(
configuration, [FrameTask("tip", "body", position_cost=1, orientation_cost=0)],
dt=1, solver="daqp", damping=1e-6, limits=[ConfigurationLimit(model)])``,
integrated in place; :mod:`peer_loop` repeats it. mink has no success flag.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.peers.info import PeerInfo, PeerOutcome, PeerSettings
from ikcompare.solvers.peers.loop import DAMPING, QP_SOLVER, pose_error, rotation_z, step_loop

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray


class MinkCore:
    """mink prepared on one chain (a MuJoCo model compiled from the URDF)."""

    def __init__(self, model: ChainModel, settings: PeerSettings) -> None:
        """Compile the chain's URDF in MuJoCo and set up a position-only frame task."""
        import mink
        import mujoco

        from ikcompare.models.urdf_writer import TIP_LINK, chain_urdf

        self._mink = mink
        self.settings = settings
        self.model = mujoco.MjModel.from_xml_string(chain_urdf(model.chain, mujoco=True))
        self.conf = mink.Configuration(self.model)
        self.task = mink.FrameTask(TIP_LINK, "body", position_cost=1.0, orientation_cost=0.0)
        self.pose_task = mink.FrameTask(TIP_LINK, "body", position_cost=1.0, orientation_cost=1.0)
        self.limits = [mink.ConfigurationLimit(self.model)]
        self.tip = TIP_LINK

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """Step mink from ``q0`` until the tip is within ``tol`` of ``target``."""
        mink = self._mink
        goal = np.array([target[0], target[1], 0.0])
        task = self.pose_task if len(target) == 3 else self.task
        rotation = mink.SO3.from_matrix(rotation_z(target))
        task.set_target(mink.SE3.from_rotation_and_translation(rotation, goal))
        conf = self.conf
        conf.update(np.array(q0, dtype=np.float64))

        def error(q: FloatArray) -> float:
            tip = conf.get_transform_frame_to_world(self.tip, "body")
            return pose_error(target, tip.translation(), tip.rotation().as_matrix())

        def step(q: FloatArray) -> FloatArray:
            v = mink.solve_ik(conf, [task], 1.0, QP_SOLVER, damping=DAMPING, limits=self.limits)
            conf.integrate_inplace(v, 1.0)
            return np.array(conf.q, dtype=np.float64)

        return step_loop(self.settings, np.array(conf.q, dtype=np.float64), error, step)


INFO = PeerInfo(
    name="mink",
    library="mink.solve_ik (mink, on MuJoCo), stepped by ikcompare",
    distribution="mink",
    module="mink",
    summary="mink: differential IK on MuJoCo, one QP per step (daqp), stepped to convergence",
    limits="ConfigurationLimit(model) from the URDF ranges (gain 0.95, mink's default); "
    "safety_break off (mink's default: a start outside the limits is pulled in)",
    stop="position error by MuJoCo's FK <= tol [m] (ikcompare's loop around solve_ik)",
    iteration_cap="max_iterations steps of solve_ik; stalled after 10 steps without a 1e-3 "
    "relative decrease",
    failure_signal="none of its own (no success flag); exceptions from the QP solver",
    on_failure="the last iterate",
    differs="damping 1e-6 instead of mink's 1e-12 (as for pink); dt = 1 s with task gain 1; "
    "the URDF carries <mujoco><compiler fusestatic='false'/></mujoco> and small inertias so "
    "that MuJoCo keeps the tip body",
    make=MinkCore,
    target_sizes=(2, 3),
)
