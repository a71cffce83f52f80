"""Adapter for IKPy: ``Chain.inverse_kinematics`` with its defaults (SciPy least squares).

The chain is loaded from its URDF with the base link and the tip link masked
out (fixed); IKPy's vectors include those fixed links, so the adapter pads
``q0`` and drops them from the answer. IKPy solves with
``scipy.optimize.least_squares`` (TRF), the URDF limits as bounds and a
finite-difference Jacobian, from ``q0`` moved 1e-3 inside the bounds. It has no
success flag and does not report its iterations: the adapter's claim is its
stop test on IKPy's own FK, and the iterations are IKPy's FK evaluations.
"""

from __future__ import annotations

import io
import time
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ikcompare.solvers.core.result import CONVERGED, LIBRARY_CALL_S, STALLED
from ikcompare.solvers.peers.info import LIBRARY_CALL, PeerInfo, PeerOutcome, PeerSettings

if TYPE_CHECKING:
    from ikcompare.models import ChainModel
    from ikcompare.solvers.core.result import FloatArray


class IkpyCore:
    """IKPy prepared on one chain."""

    def __init__(self, model: ChainModel, settings: PeerSettings) -> None:
        """Load the chain's URDF into an ``ikpy.chain.Chain`` (fixed links masked)."""
        import ikpy.chain

        from ikcompare.models.urdf_writer import chain_urdf

        n = model.nq
        self.settings = settings
        self.n = n
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # IKPy warns about the fixed links it was told of
            self.chain = ikpy.chain.Chain.from_urdf_file(
                io.StringIO(chain_urdf(model.chain)),
                base_elements=["base_link"],
                active_links_mask=[False] + [True] * n + [False],
            )
        self.calls = 0
        fk = self.chain.forward_kinematics

        def counted(*args: Any, **kwargs: Any) -> Any:
            self.calls += 1
            return fk(*args, **kwargs)

        self.chain.forward_kinematics = counted  # counts IKPy's evaluations

    def solve(self, target: tuple[float, ...], q0: FloatArray) -> PeerOutcome:
        """One ``inverse_kinematics`` call from ``q0`` (IKPy's defaults)."""
        goal = [float(target[0]), float(target[1]), 0.0]
        full = np.concatenate([[0.0], np.asarray(q0, dtype=np.float64), [0.0]])
        self.calls = 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "initial position outside the bounds: clipped"
            began = time.perf_counter()
            out = self.chain.inverse_kinematics(goal, initial_position=full)
            call_s = time.perf_counter() - began
        calls = self.calls
        q = np.array(out[1 : 1 + self.n], dtype=np.float64)
        p = self.chain.forward_kinematics(out)[:3, 3]
        err = float(np.hypot(p[0] - goal[0], p[1] - goal[1]))
        ok = err <= self.settings.tol
        return PeerOutcome(
            q, CONVERGED if ok else STALLED, ok, None, err, calls, extras={LIBRARY_CALL_S: call_s}
        )


INFO = PeerInfo(
    name="ikpy",
    library="ikpy.chain.Chain.inverse_kinematics (IKPy)",
    distribution="ikpy",
    module="ikpy",
    summary="IKPy: scipy least_squares (TRF) with finite differences, the URDF limits as bounds",
    limits="the URDF limits as least_squares bounds; the start moved 1e-3 inside them",
    stop="IKPy's defaults: SciPy's ftol = xtol = gtol = 1e-8 on the cost (no position "
    "tolerance); the adapter then calls it converged when IKPy's FK error <= tol [m]",
    iteration_cap="SciPy's default max_nfev (IKPy's max_iter is ignored; optimizer_budget "
    "left unset); iterations reported are IKPy's FK evaluations, finite differences included",
    failure_signal="none (no success flag, no status)",
    on_failure="SciPy's last iterate",
    differs="run with IKPy's defaults; position only (no orientation_mode)",
    make=IkpyCore,
    timed=LIBRARY_CALL,
)
