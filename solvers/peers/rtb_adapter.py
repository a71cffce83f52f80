r"""Adapter for roboticstoolbox-python: the C++ Levenberg–Marquardt ``ETS.ik_LM``.

The chain's URDF is parsed by roboticstoolbox (``URDF_file``) into a robot and
its ETS to the tip link. ``ik_LM(Tep, q0, ilimit=max_iterations, slimit=S,
tol=½·tol², mask=[1, 1, 0, 0, 0, 0], joint_limits=True)``: position (x, y; z is 0
for a planar chain), or with ``mask=[1, 1, 0, 0, 0, 1]`` and the rotation
:math:`R_z(\varphi)` a pose target (x, y, φ); the stop test is on :math:`E = \tfrac12 e^T W e`,
so ``tol = ½ tol²`` is :math:`\|e\| \le` tol. With joint limits, a search that
converges outside them is rejected and a new one starts from a random q,
up to ``slimit`` searches: S = 1 is one search (``rtb_ik_LM``), S = 100 is
roboticstoolbox's default (``rtb_ik_LM_restarts``, its own restarts). On
failure the C++ solver returns a random q, not its last iterate. The wall time of the
``ik_LM`` call alone is kept in the result's extras (``LIBRARY_CALL_S``): it is this
peer's latency and time per solve in the reports and in ``bench``, without ikcompare's
Python around it.

**Reproducible.** The C++ solver draws its random restarts and the q it returns on
failure from the C library's ``rand()``, which nothing seeds. Before every call the
adapter seeds it (``srand``) from the call's own inputs (target and start, CRC-32 of
their bytes): the same call gives the same answer in any process, in any order, so a
report's rows are byte-identical for a seed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import io
import math
import struct
import time
import zlib
from typing import TYPE_CHECKING, Any

import numpy as np

from ikcompare.solvers.core.result import CONVERGED, LIBRARY_CALL_S, MAX_ITERATIONS
from ikcompare.solvers.peers.info import LIBRARY_CALL, PeerInfo, PeerOutcome, PeerSettings

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray

#: roboticstoolbox's own default number of searches.
RTB_SLIMIT = 100
MASK = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
#: Pose targets (x, y, φ): the rotation about z counts too.
POSE_MASK = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 1.0])


def _libc() -> Any:
    """The C library (for ``srand``), or None where it cannot be loaded."""
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or None)
    except OSError:  # pragma: no cover - every supported platform has one
        return None


_LIBC = _libc()


def call_seed(target: tuple[float, ...], q0: FloatArray) -> int:
    """The ``srand`` seed of one call: CRC-32 of its target and start (as float64 bytes).

    The bytes are numpy's float64 ``tobytes()`` of target then q0 (native order), packed
    by :mod:`struct` (a few µs less per call than concatenating arrays).
    """
    values = [*map(float, target), *np.asarray(q0, np.float64).tolist()]
    return zlib.crc32(struct.pack(f"={len(values)}d", *values))


class RtbCore:
    """roboticstoolbox's ETS of one chain, with ``slimit`` searches per solve."""

    def __init__(self, model: ChainModel, settings: PeerSettings, slimit: int = 1) -> None:
        """Parse the chain's URDF and build its ETS to the tip link."""
        import roboticstoolbox as rtb
        from roboticstoolbox.models.URDF.URDFRobot import URDF_file

        from ikcompare.models.urdf_writer import TIP_LINK, chain_urdf

        links, name, _ = URDF_file(io.StringIO(chain_urdf(model.chain)))
        self.ets = rtb.Robot(links, name=name).ets(end=TIP_LINK)
        self.settings = settings
        self.slimit = slimit

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """One ``ik_LM`` call from ``q0`` (a pose target: the tip's rotation about z too)."""
        tep = np.eye(4)
        tep[0, 3], tep[1, 3] = float(target[0]), float(target[1])
        pose = len(target) == 3
        if pose:
            c, sn = math.cos(target[2]), math.sin(target[2])
            tep[:2, :2] = [[c, -sn], [sn, c]]
        s = self.settings
        if _LIBC is not None:  # its restarts and its failure q come from rand(): seed it
            _LIBC.srand(call_seed(target, q0))
        start = time.perf_counter()
        sol = self.ets.ik_LM(
            tep,
            q0=np.asarray(q0, dtype=np.float64),
            ilimit=s.max_iterations,
            slimit=self.slimit,
            tol=0.5 * s.tol**2,
            mask=POSE_MASK if pose else MASK,
            joint_limits=True,
        )
        call_s = time.perf_counter() - start
        q = np.array(sol.q, dtype=np.float64)
        ok = bool(sol.success)
        # its residual is E = 1/2 e^T W e: |e| = sqrt(2E), by its own FK (on failure, of the
        # last iterate, not of the random q it returns: then take its own FK of that q)
        err = math.sqrt(2.0 * max(float(sol.residual), 0.0))
        if not ok:
            tip = self.ets.eval(q)
            err = float(math.hypot(tip[0, 3] - tep[0, 3], tip[1, 3] - tep[1, 3]))
            if pose:
                angle = math.atan2(tip[1, 0], tip[0, 0])
                err = max(err, abs(math.remainder(float(target[2]) - angle, 2.0 * math.pi)))
        return PeerOutcome(
            q,
            CONVERGED if ok else MAX_ITERATIONS,
            ok,
            ok,
            err,
            int(sol.iterations),
            max(0, int(sol.searches) - 1),
            {"reason": str(sol.reason), LIBRARY_CALL_S: call_s},
        )


def _rtb_core(slimit: int, model: Any, settings: Any) -> RtbCore:
    """An :class:`RtbCore` of ``slimit`` searches (``PeerInfo.make``)."""
    return RtbCore(model, settings, slimit)


def _info(name: str, slimit: int, summary: str) -> PeerInfo:
    return PeerInfo(
        name=name,
        library="roboticstoolbox ETS.ik_LM (C++)",
        distribution="roboticstoolbox-python",
        module="roboticstoolbox",
        summary=summary,
        limits="joint_limits=True: the URDF limits; a search converging outside them is "
        "rejected (angles wrapped first), never projected during the search",
        stop="E = 1/2 e^T W e <= 1/2 tol^2 with mask [1, 1, 0, 0, 0, 0] (|e| <= tol [m]), "
        "[1, 1, 0, 0, 0, 1] on pose targets (the rotation about z too); method 'chan', k = 1 "
        "(roboticstoolbox's defaults)",
        iteration_cap=f"ilimit = max_iterations per search, slimit = {slimit} search"
        + ("es" if slimit > 1 else ""),
        failure_signal="IKSolution.success = False (and a reason)",
        on_failure="a random q (its last random restart), not the last iterate; rand() is "
        "seeded from the call's target and start, so that q is reproducible",
        differs=(
            "ilimit = max_iterations (100) instead of roboticstoolbox's 30, as every solver "
            "here; slimit = 1 for a one-start comparison; the C library's rand() seeded before "
            "every call (reproducible rows)"
            if slimit == 1
            else "ilimit = max_iterations (100) instead of roboticstoolbox's 30; slimit left "
            "at its default 100 (its own random restarts, drawn from rand(), seeded before "
            "every call from its target and start: reproducible rows)"
        ),
        make=functools.partial(_rtb_core, slimit),  # picklable: configs go to workers
        target_sizes=(2, 3),
        timed=LIBRARY_CALL,
    )


INFO = _info("rtb_ik_LM", 1, "roboticstoolbox ik_LM (C++ LM, Chan's rule), one search")
INFO_RESTARTS = _info(
    "rtb_ik_LM_restarts",
    RTB_SLIMIT,
    "roboticstoolbox ik_LM with its own random restarts (up to 100 searches)",
)
