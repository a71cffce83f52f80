"""Worker processes that die with their parent, and stop at once when it is interrupted.

A pool's workers are told by the kernel to exit when the process that started
them dies (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so a killed run leaves no
live workers behind. They ignore SIGINT and SIGTERM: a Ctrl-C (sent to the whole process
group by a terminal), or a SIGTERM to the group, interrupts the parent alone, which then
ends them. Used as a context manager (:func:`pool`), a pool left by an exception (a Ctrl-C,
a SIGTERM, an error) kills its workers and waits for them, without waiting for their
tasks, with further SIGINTs and SIGTERMs ignored while it does: one Ctrl-C ends a run
within a fraction of a second, no worker left, no traceback from a second Ctrl-C.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
from concurrent.futures import ProcessPoolExecutor
from typing import Any

PR_SET_PDEATHSIG = 1
#: The signals the parent handles for its workers (:mod:`ikcompare.interrupt`).
HANDLED = {signal.SIGINT, signal.SIGTERM}


def _die_with_parent(parent: int) -> None:
    """Pool initializer: exit on the parent's death (and at once if it already died)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: best effort
            pass
    for signum in HANDLED:  # the parent handles both, and ends us
        signal.signal(signum, signal.SIG_IGN)
    if os.getppid() != parent:  # the parent died before the call above
        os._exit(1)


class Pool(ProcessPoolExecutor):
    """A process pool bound to this process's life (see the module)."""

    def _spawn_process(self) -> None:
        """Start one worker with SIGINT and SIGTERM blocked meanwhile (delivered after).

        A Ctrl-C that lands inside ``os.fork`` runs the handler in an at-fork callback,
        where Python can only print the KeyboardInterrupt as "Exception ignored" with a
        traceback; blocked, it waits until the fork is done and interrupts the run there.
        """
        if threading.current_thread() is not threading.main_thread():
            super()._spawn_process()  # type: ignore[misc]
            return
        old = signal.pthread_sigmask(signal.SIG_BLOCK, HANDLED)
        try:
            super()._spawn_process()  # type: ignore[misc]
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> bool | None:
        """Wait for the tasks on a normal exit; on an exception, end the workers now."""
        if exc_type is None:
            try:
                return super().__exit__(exc_type, exc, tb)
            except BaseException:  # a Ctrl-C while the pool shuts down: end it now
                stop_workers(self)
                raise
        stop_workers(self)
        return None


def stop_workers(executor: ProcessPoolExecutor) -> None:
    """Kill ``executor``'s workers and reap them, with SIGINT and SIGTERM ignored meanwhile.

    The previous handlers are restored afterwards: a Python session that used the API
    keeps its Ctrl-C (the command line ignores both once it is exiting).
    """
    main = threading.current_thread() is threading.main_thread()
    previous = {s: signal.signal(s, signal.SIG_IGN) for s in HANDLED} if main else {}
    try:
        processes = list(getattr(executor, "_processes", {}).values())
        for p in processes:
            if p.is_alive():
                p.kill()
        executor.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            p.join(timeout=5)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def pool(workers: int) -> Pool:
    """A process pool of ``workers`` processes bound to this process's life."""
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    return Pool(
        max_workers=workers, mp_context=ctx, initializer=_die_with_parent, initargs=(os.getpid(),)
    )
