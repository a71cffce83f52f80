r"""Adapter for TRAC-IK (``pytracik``): the IK most MoveIt users run, on pose targets.

The chain's URDF (XY plane, revolute joints about z) is passed to
``pytracik.TRAC_IK(base, tip, urdf, timeout, eps, solve_type)``. A pose target
:math:`(x, y, \varphi)` is the tip pose :math:`(x, y, 0)` with orientation
:math:`R_z(\varphi)`, the quaternion :math:`(0, 0, \sin\frac\varphi2, \cos\frac\varphi2)`;
``pytracik.ik`` returns ``[flag, q…]`` (flag > 0: found within ``eps``). TRAC-IK runs
KDL's Newton solver and an SQP solver in two threads until one succeeds or the timeout
passes; its error is measured by its own FK. It takes pose targets only (the binding
has no per-axis tolerance) and reports no iterations.

**Not reproducible.** Its threads race and stop on wall time: the same call can return
another q in another run (measured: 4 of 30 RRR pose solves differ between two runs). So
it is not in the committed reports, whose rows must repeat bit for bit
(:attr:`PeerInfo.reproducible`); name it to run it (``solve``, ``path``, ``report
--solvers``).
"""

from __future__ import annotations

import functools
import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ikcompare.solvers.core.result import CONVERGED, LIBRARY_CALL_S, TIME_LIMIT
from ikcompare.solvers.peers.info import LIBRARY_CALL, PeerInfo, PeerOutcome, PeerSettings

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray

#: TRAC-IK's time budget per solve [s] (its own default).
TIMEOUT_S = 0.005


def eps(tol: float) -> float:
    r"""TRAC-IK's ``eps`` for ikcompare's ``tol``: :math:`\mathrm{tol}/\sqrt 2`.

    TRAC-IK bounds each component of its pose error by ``eps``; the verdict bounds
    :math:`\max(\|(\Delta x, \Delta y)\|, |\Delta\varphi|)` by ``tol``. With ``eps = tol``
    a claimed success could lie up to :math:`\sqrt 2\,\mathrm{tol}` off (seen: 1.06e-6
    against 1e-6, on a loaded machine); with ``tol/√2`` its claim holds under the verdict.
    """
    return tol / math.sqrt(2.0)


class TracIkCore:
    """TRAC-IK prepared on one chain."""

    def __init__(self, model: ChainModel, settings: PeerSettings, solve_type: str) -> None:
        """Parse the chain's URDF into a TRAC-IK solver."""
        import pytracik

        from ikcompare.models.urdf_writer import TIP_LINK, chain_urdf

        kind = {"speed": pytracik.SolveType.Speed, "distance": pytracik.SolveType.Distance}
        self._ik, self._fk = pytracik.ik, pytracik.fk
        self.solver = pytracik.TRAC_IK(
            "base_link", TIP_LINK, chain_urdf(model.chain), TIMEOUT_S, eps(settings.tol),
            kind[solve_type],
        )  # fmt: skip

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """One ``pytracik.ik`` call from ``q0`` towards the pose ``target``."""
        x, y, phi = (float(v) for v in target)
        start = np.asarray(q0, dtype=np.float64)
        qz, qw = math.sin(0.5 * phi), math.cos(0.5 * phi)
        began = time.perf_counter()
        out = self._ik(self.solver, start, x, y, 0.0, 0.0, 0.0, qz, qw)
        call_s = time.perf_counter() - began
        ok = float(out[0]) > 0.0
        q = np.array(out[1:], dtype=np.float64) if ok else np.asarray(q0, dtype=np.float64)
        tip = self._fk(self.solver, q)
        angle = math.remainder(phi - math.atan2(tip[1, 0], tip[0, 0]), 2.0 * math.pi)
        err = max(math.hypot(tip[0, 3] - x, tip[1, 3] - y), abs(angle))
        return PeerOutcome(
            q, CONVERGED if ok else TIME_LIMIT, ok, ok, err, 0, extras={LIBRARY_CALL_S: call_s}
        )


def _core(solve_type: str, model: Any, settings: Any) -> TracIkCore:
    return TracIkCore(model, settings, solve_type)


def _info(name: str, solve_type: str) -> PeerInfo:
    return PeerInfo(
        name=name,
        library=f"TRAC-IK through pytracik (C++; KDL and SQP in two threads, {solve_type})",
        distribution="pytracik",
        module="pytracik",
        summary=f"TRAC-IK (solve type {solve_type}), pose targets only; not reproducible",
        limits="the URDF limits, inside TRAC-IK's solvers",
        stop="eps = tol/sqrt(2), bounding each component of its pose error, so that "
        f"|(dx, dy)| <= tol [m] and |dphi| <= tol [rad]; timeout {TIMEOUT_S * 1e3:g} ms",
        iteration_cap=f"the timeout ({TIMEOUT_S * 1e3:g} ms per solve); no iteration count",
        failure_signal="flag <= 0 (no solution within the timeout)",
        on_failure="nothing: the adapter reports q0 (status time_limit)",
        differs="max_iterations does not apply (TRAC-IK stops on time); its threads race, "
        "so a call can return another q in another run: left out of the committed reports",
        make=functools.partial(_core, solve_type),
        target_sizes=(3,),
        reproducible=False,
        timed=LIBRARY_CALL,
    )


INFO = _info("trac_ik", "speed")
INFO_DISTANCE = _info("trac_ik_distance", "distance")
