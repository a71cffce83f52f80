"""A report's figures, drawn side by side in processes forked from the one rendering it.

Each figure is a job: a function of no arguments that draws one or more PNGs from the
report's files and returns their names. The jobs are independent (each writes its own
files), so up to ``workers`` processes draw them. The processes are forked (Linux), so they
inherit the jobs and the tables they close over: nothing is pickled but the job's index
and the names that come back. A PNG is the same bytes whichever process drew it, and the
names come back in the jobs' order.

Drawing is most of the time of rendering a report (matplotlib: about 1 s of CPU per map
figure here). The processes are a :func:`~ikcompare.pool.pool`: they die with the
renderer, and a Ctrl-C or an error ends them at once. Where there is no ``fork``, or one
worker is asked for, the jobs run one after the other in this process.
"""

from __future__ import annotations

import multiprocessing
import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

from ikcompare.pool import pool

T = TypeVar("T")

#: The jobs of the drawing in progress (inherited by the forked workers).
_JOBS: list[Callable[[], object]] = []


def _draw(k: int) -> object:
    """Worker: draw job ``k`` of the inherited jobs."""
    return _JOBS[k]()


def can_fork() -> bool:
    """Whether the workers can inherit the jobs (a forked process on Linux)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def draw_all(jobs: Sequence[Callable[[], T]], workers: int = 1) -> list[T]:
    """Every job's result, in order, drawn by up to ``workers`` forked processes."""
    n = min(workers, len(jobs))
    if n <= 1 or not can_fork() or _JOBS:  # _JOBS: already drawing (no nested pools)
        return [job() for job in jobs]
    _JOBS.extend(jobs)
    try:
        with pool(n) as executor:
            return list(executor.map(_draw, range(len(jobs))))  # type: ignore[arg-type]
    finally:
        _JOBS.clear()
