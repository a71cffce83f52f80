"""A Ctrl-C or a SIGTERM that no library can swallow: a flag beside the KeyboardInterrupt.

The executable installs :func:`on_signal` as the handler of SIGINT (a Ctrl-C) and of
SIGTERM (``kill``, ``timeout``, a CI job cancelled), unless the signal was ignored when it
started (SIGINT for a shell's background job). It records the signal and raises
KeyboardInterrupt as Python's own SIGINT handler does, so that either ends a run the same
way: pools end their workers, temporary folders are removed, the previous report stays.
Should some library catch that exception (an import wrapped in ``except Exception``, say),
:func:`checkpoint`, called between the units of a run (a chunk, a report), raises it again;
a command that returns with the flag set is still interrupted. Standard library only.
"""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType
from typing import Any

#: The exit status of an interrupted command (128 + SIGINT).
EXIT_INTERRUPTED = 128 + signal.SIGINT
#: The exit status of a command ended by SIGTERM (128 + SIGTERM).
EXIT_TERMINATED = 128 + signal.SIGTERM
#: The signals handled, and what the command says when one ends it.
SIGNALS: dict[int, str] = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated"}

_received = 0  # the first signal received (0: none)


def on_signal(signum: int, frame: FrameType | None) -> None:
    """Record the signal (the first one) and raise KeyboardInterrupt."""
    global _received
    _received = _received or signum
    raise KeyboardInterrupt


def _unraisable(info: Any) -> None:
    """``sys.unraisablehook``: no traceback for a Ctrl-C Python could not raise.

    A KeyboardInterrupt raised where nothing can catch it (a weakref callback of the
    import machinery, a ``__del__``) is passed to this hook, which prints a traceback.
    :func:`on_signal` has recorded it, and :func:`checkpoint` raises it again, so it is
    dropped quietly; anything else is printed as Python prints it.
    """
    if info.exc_type is KeyboardInterrupt and _received:
        return
    sys.__unraisablehook__(info)


def install() -> None:
    """Make :func:`on_signal` the handler of SIGINT and SIGTERM where Python's is in place.

    A signal that is ignored, or handled by someone else, is left as it is.
    """
    defaults = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: signal.SIG_DFL}
    for signum, default in defaults.items():
        if signal.getsignal(signum) is default:
            signal.signal(signum, on_signal)
    sys.unraisablehook = _unraisable


def received() -> bool:
    """Whether a Ctrl-C or a SIGTERM arrived (through :func:`on_signal`)."""
    return bool(_received)


def checkpoint() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C arrived, even one that something swallowed."""
    if _received:
        raise KeyboardInterrupt


def interrupted() -> int:
    """Say ``ikcompare: interrupted`` (or ``terminated``) once, return 130 (or 143).

    SIGINT and SIGTERM are ignored from here on: a second one prints no traceback.

    Threads of a pool whose workers were killed may still report a closed pipe while
    the interpreter exits, so the process's own stderr then points at /dev/null (not
    a caller's capture, as in a test).
    """
    signum = _received or signal.SIGINT  # a KeyboardInterrupt from Python's own handler
    if threading_is_main():
        for other in SIGNALS:  # a second Ctrl-C: no traceback
            signal.signal(other, signal.SIG_IGN)
    _end_children()
    print(f"ikcompare: {SIGNALS.get(signum, 'interrupted')}", file=sys.stderr, flush=True)
    if sys.stderr is sys.__stderr__ and sys.stderr is not None:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stderr.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
    return 128 + signum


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
