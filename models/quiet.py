"""Keep C libraries' chatter out of the tool's output.

OSQP 1.x prints "Polishing not needed" from C to stdout and urdfdom prints
parse errors to stderr, bypassing ``sys.stdout``. :func:`silenced` redirects
the process-level file descriptor to ``/dev/null`` for the duration of a block.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def silenced(stream: str = "stdout") -> Iterator[None]:
    """Redirect file descriptor 1 (``stdout``) or 2 (``stderr``) to ``/dev/null``."""
    fd = 1 if stream == "stdout" else 2
    pystream = sys.stdout if fd == 1 else sys.stderr
    with contextlib.suppress(Exception):
        pystream.flush()
    try:
        saved = os.dup(fd)
    except OSError:  # no such descriptor (e.g. embedded interpreters)
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        with contextlib.suppress(Exception):
            pystream.flush()
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)
