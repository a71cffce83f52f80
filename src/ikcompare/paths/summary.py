r"""Per solver along a path: completion, flips (avoidable or forced), jumps, travel, latency.

* ``completion``: the share of steps solved (verified); ``first_failure_s``: the arc
  length of the first failed step [m] (None: none failed).
* ``flips``: branch changes between successive successes. A flip between successes at
  steps :math:`i < j` is **forced** when the transitions :math:`i … j-1` meet a switch
  window of the exact track (:mod:`~ikcompare.paths.exact_track`) not yet used by an
  earlier flip, up to the number of switches the track needs; every other flip is
  **avoidable** (a legal track with fewer changes existed there).
* ``max_jump`` against the exact track's ``exact_max_jump``, and ``jumps``: the jumps
  above the threshold [rad or m] (default :data:`JUMP`).
* ``travel``: the sum of the jumps between successive successes, and
  ``travel_ratio`` = travel / the exact least travel (None when that is 0 or unknown,
  or the solver missed a step: then the two do not cover the same path).
* ``latency_us_p50``: the median time of one step's call [µs].
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ikcompare.paths.exact_track import ExactTrack
from ikcompare.paths.tracking import PathStep

#: A joint jump above this [rad or m] counts as a jump.
JUMP = 0.5


def classify_flips(steps: Sequence[PathStep], exact: ExactTrack) -> tuple[int, int]:
    """``(avoidable, forced)`` flips of one solver (see the module)."""
    used = [False] * len(exact.windows)
    forced = avoidable = 0
    prev: int | None = None
    for st in steps:
        if not st.success:
            continue
        if st.flip and prev is not None:
            hit = None
            if forced < exact.switches:
                for w, (a, b) in enumerate(exact.windows):
                    if not used[w] and a <= st.step - 1 and b >= prev:
                        hit = w
                        break
            if hit is None:
                avoidable += 1
            else:
                used[hit] = True
                forced += 1
        prev = st.step
    return avoidable, forced


def solver_summary(
    steps: Sequence[PathStep], exact: ExactTrack, jump_threshold: float = JUMP
) -> dict[str, Any]:
    """The per-solver figures of the module, for one solver's steps."""
    ok = [st for st in steps if st.success]
    failed = [st for st in steps if not st.success]
    jumps = [st.jump for st in ok if st.jump is not None]
    avoidable, forced = classify_flips(steps, exact)
    travel = float(sum(jumps))
    complete = len(ok) == len(steps)
    return {
        "solver": steps[0].solver if steps else "",
        "steps": len(steps),
        "completion": len(ok) / len(steps) if steps else 0.0,
        "first_failure_s": failed[0].s if failed else None,
        "flips": sum(st.flip for st in ok),
        "flips_avoidable": avoidable,
        "flips_forced": forced,
        "max_jump": max(jumps) if jumps else 0.0,
        "exact_max_jump": exact.max_jump,
        "jumps": sum(j > jump_threshold for j in jumps),
        "travel": travel,
        "travel_ratio": (
            travel / exact.least_travel if complete and exact.least_travel > 0.0 else None
        ),
        "latency_us_p50": float(np.median([st.time_us for st in steps])) if steps else None,
    }
