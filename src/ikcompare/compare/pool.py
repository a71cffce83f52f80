"""Worker processes that die with their parent.

A pool's workers are told by the kernel to exit when the process that started
them dies (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so a killed run leaves no
live workers behind. Elsewhere the pool is a plain ``ProcessPoolExecutor``.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from concurrent.futures import ProcessPoolExecutor

PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """Pool initializer: exit on the parent's death (and at once if it already died)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: best effort
            pass
    if os.getppid() != parent:  # the parent died before the call above
        os._exit(1)


def pool(workers: int) -> ProcessPoolExecutor:
    """A process pool of ``workers`` processes bound to this process's life."""
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_die_with_parent, initargs=(os.getpid(),)
    )
