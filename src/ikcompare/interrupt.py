"""A Ctrl-C that no library can swallow: a flag beside the KeyboardInterrupt.

The executable installs :func:`on_sigint` as the SIGINT handler (unless SIGINT was
ignored when it started, as for a shell's background job). It records the signal and
raises KeyboardInterrupt as Python's own handler does. Should some library catch that
exception (an import wrapped in ``except Exception``, say), :func:`checkpoint`, called
between the units of a run (a chunk, a report), raises it again; a command that returns
with the flag set is still interrupted. Standard library only.
"""

from __future__ import annotations

import signal
from types import FrameType

_received = False


def on_sigint(signum: int, frame: FrameType | None) -> None:
    """Record the Ctrl-C and raise KeyboardInterrupt."""
    global _received
    _received = True
    raise KeyboardInterrupt


def install() -> None:
    """Make :func:`on_sigint` the SIGINT handler, unless SIGINT is ignored or handled."""
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, on_sigint)


def received() -> bool:
    """Whether a Ctrl-C arrived (through :func:`on_sigint`)."""
    return _received


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C arrived, even one that something swallowed."""
    if _received:
        raise KeyboardInterrupt
