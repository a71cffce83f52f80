"""Jobs run in processes forked from this one: side by side, or one beside this process.

A job is a function of no arguments. The processes are forked (Linux), so they inherit
the jobs and whatever the jobs close over (a report's tables, a million rows of them):
nothing is pickled but a job's index and what it returns. They are a
:func:`~ikcompare.pool.pool`: they die with this process, and a Ctrl-C or an error ends
them at once. Where there is no ``fork``, or one worker is asked for, a job runs in this
process instead, with the same result.

- :func:`run_all` runs independent jobs on up to ``workers`` processes and returns their
  results in order (a report's figures: matplotlib is about 1 s of CPU per map figure).
- :func:`beside` starts one job in a process of its own and lets this one go on (a
  report's results file is written while its summary and figures are made).
"""

from __future__ import annotations

import multiprocessing
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import TypeVar, cast

from ikcompare.pool import pool

T = TypeVar("T")

#: The jobs being started (inherited by the forked processes; empty once they are forked).
_JOBS: list[Callable[[], object]] = []


def _run(k: int) -> object:
    """Worker: run job ``k`` of the inherited jobs."""
    return _JOBS[k]()


def can_fork() -> bool:
    """Whether a worker can inherit its jobs (a forked process on Linux)."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def run_all(jobs: Sequence[Callable[[], T]], workers: int = 1) -> list[T]:
    """Every job's result, in order, computed by up to ``workers`` forked processes."""
    n = min(workers, len(jobs))
    if n <= 1 or not can_fork() or _JOBS:  # _JOBS: inside a worker (no nested pools)
        return [job() for job in jobs]
    _JOBS.extend(jobs)
    try:
        with pool(n) as executor:
            return list(executor.map(_run, range(len(jobs))))  # type: ignore[arg-type]
    finally:
        _JOBS.clear()


@contextmanager
def beside(job: Callable[[], T], fork: bool = True) -> Iterator[Callable[[], T]]:
    """Start ``job`` in a forked process; the block gets ``wait``, which returns its result.

    ``wait()`` blocks until the job is done and raises what it raised. Leaving the block
    without calling it waits too; leaving it by an exception (a Ctrl-C, an error) kills
    the process instead, so that nothing it does outlives the block. With ``fork`` false,
    or without ``fork``, ``wait()`` runs the job in this process.
    """
    if not fork or not can_fork() or _JOBS:
        done: list[T] = []

        def run_here() -> T:
            if not done:
                done.append(job())
            return done[0]

        yield run_here
        run_here()
        return
    _JOBS.append(job)
    try:
        with pool(1) as executor:
            future = executor.submit(_run, 0)  # a fork context forks its worker here
            _JOBS.clear()

            def wait() -> T:
                return cast(T, future.result())

            yield wait
            wait()
    finally:
        _JOBS.clear()
