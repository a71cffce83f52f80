"""A Ctrl-C that no library can swallow: a flag beside the KeyboardInterrupt.

The executable installs :func:`on_sigint` as the SIGINT handler (unless SIGINT was
ignored when it started, as for a shell's background job). It records the signal and
raises KeyboardInterrupt as Python's own handler does. Should some library catch that
exception (an import wrapped in ``except Exception``, say), :func:`checkpoint`, called
between the units of a run (a chunk, a report), raises it again; a command that returns
with the flag set is still interrupted. Standard library only.
"""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType
from typing import Any

#: The exit status of an interrupted command (128 + SIGINT).
EXIT_INTERRUPTED = 130

_received = False


def on_sigint(signum: int, frame: FrameType | None) -> None:
    """Record the Ctrl-C and raise KeyboardInterrupt."""
    global _received
    _received = True
    raise KeyboardInterrupt


def _unraisable(info: Any) -> None:
    """``sys.unraisablehook``: no traceback for a Ctrl-C Python could not raise.

    A KeyboardInterrupt raised where nothing can catch it (a weakref callback of the
    import machinery, a ``__del__``) is passed to this hook, which prints a traceback.
    :func:`on_sigint` has recorded it, and :func:`checkpoint` raises it again, so it is
    dropped quietly; anything else is printed as Python prints it.
    """
    if info.exc_type is KeyboardInterrupt and _received:
        return
    sys.__unraisablehook__(info)


def install() -> None:
    """Make :func:`on_sigint` the SIGINT handler, unless SIGINT is ignored or handled."""
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, on_sigint)
        sys.unraisablehook = _unraisable


def received() -> bool:
    """Whether a Ctrl-C arrived (through :func:`on_sigint`)."""
    return _received


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C arrived, even one that something swallowed."""
    if _received:
        raise KeyboardInterrupt


def interrupted() -> int:
    """Say ``ikcompare: interrupted`` once and return 130; SIGINT is ignored from here on.

    Threads of a pool whose workers were killed may still report a closed pipe while
    the interpreter exits, so the process's own stderr then points at /dev/null (not
    a caller's capture, as in a test).
    """
    if threading_is_main():
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C: no traceback
    _end_children()
    print("ikcompare: interrupted", file=sys.stderr, flush=True)
    if sys.stderr is sys.__stderr__ and sys.stderr is not None:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stderr.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
    return EXIT_INTERRUPTED


def _end_children() -> None:
    """Kill and reap any worker process still alive (a pool caught between two states).

    Without this, the interpreter's exit would wait for a pool's idle workers forever.
    """
    if "multiprocessing" not in sys.modules:
        return
    import multiprocessing

    children = multiprocessing.active_children()
    for child in children:
        child.kill()
    for child in children:
        child.join(timeout=5)


def caused_by_interrupt(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is among ``exc``'s causes (e.g. inside ``__set_name__``)."""
    seen: set[int] = set()
    cur: BaseException | None = exc
    while cur is not None and id(cur) not in seen:
        if isinstance(cur, KeyboardInterrupt):
            return True
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return False


def threading_is_main() -> bool:
    """Whether this is the main thread (the only one that may set signal handlers)."""
    import threading

    return threading.current_thread() is threading.main_thread()
