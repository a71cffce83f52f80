"""The throughput clock: what a timed call is charged, without other processes' turns.

A run has more processes than cores (its workers, and the main one rendering a report
while the next one solves), so a call's wall time counts the turns another process had on
its core meanwhile: a chunk's wall time doubled whenever it shared one
(``docs/DECISIONS.md``). :func:`on_cpu` measures the CPU time a call took, and
:func:`charged` is what a throughput figure (``timings.csv``, ``bench``'s batch rows)
charges it.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from typing import TypeVar

_R = TypeVar("_R")


def on_cpu(call: Callable[[], _R]) -> tuple[_R, float]:
    """``call()``'s value and the CPU time [s] this process spent in it.

    ``time.process_time``, with the garbage collector paused during the call (as
    ``timeit`` does: a collection of what earlier calls left would land in this one).
    """
    collecting = gc.isenabled()
    gc.disable()
    try:
        began = time.process_time()
        out = call()
        return out, time.process_time() - began
    finally:
        if collecting:
            gc.enable()


def charged(own_s: float, cpu_s: float) -> float:
    """The throughput time [s] of a call: its own time, at most the CPU time it took.

    ``own_s``: the solver's time for the call (``time_s``: the call's wall time, or the
    library call alone that a peer's adapter timed). The CPU time does not count other
    processes' turns on the core (see the module), so a call is charged its CPU time when
    that is less than its own time, else its own time (a peer's library call is less than
    the whole call's CPU time). On an idle machine both are the wall time of a
    single-threaded solve.
    """
    return min(own_s, cpu_s)
