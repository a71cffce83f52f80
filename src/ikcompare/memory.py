"""Giving freed memory back to the system between the phases of a large run.

glibc's allocator keeps the memory a process frees inside its heap for reuse, and the many
small arrays of a run's chunks (tens of kB each) live there: once the chunks are gathered
into one table, their memory stays with the process, and the next phase's large arrays
(allocated apart, by ``mmap``) do not reuse it. :func:`release_freed_memory` hands the
heap's free pages back (``malloc_trim(0)``); elsewhere than glibc it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
from collections.abc import Callable


def _trim() -> Callable[[int], int] | None:
    """The C library's ``malloc_trim`` (glibc), or None (another C library, or none loadable)."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None)
        trim: Callable[[int], int] = libc.malloc_trim
    except (OSError, AttributeError, TypeError):  # TypeError: no C library by that name
        return None
    return trim


_TRIM = _trim()


def release_freed_memory() -> None:
    """Return the heap's free pages to the system (glibc; a no-op elsewhere)."""
    if _TRIM is not None:
        _TRIM(0)
