"""The ``ikcompare`` executable: the command line, interruptible from its first instant.

Only the standard library is imported here, so that a Ctrl-C during the start-up
imports (numpy, Pinocchio: about 0.6 s) ends the process like one during a run: one
line on stderr, exit status 130, no traceback.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Sequence

#: The exit status of an interrupted command (128 + SIGINT).
EXIT_INTERRUPTED = 130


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


def main(argv: Sequence[str] | None = None) -> int:
    """Import the command line and run it; a Ctrl-C at any moment is exit 130."""
    from ikcompare import interrupt

    interrupt.install()
    try:
        from ikcompare.cli.main import main as run

        interrupt.checkpoint()  # a Ctrl-C during the imports that an import swallowed
        code = run(argv)
        return interrupted() if interrupt.received() else code
    except KeyboardInterrupt:
        return interrupted()
    except Exception as exc:  # an import interrupted inside a class body, say
        if caused_by_interrupt(exc):
            return interrupted()
        raise


def run() -> None:
    """The executable: :func:`main`, and after an interrupt an exit that waits for nothing.

    The workers are dead and the debris cleared by then; the interpreter's own exit
    would still join a killed pool's feeder thread, which can block forever on a full
    pipe, so an interrupted process leaves with ``os._exit``.
    """
    code = main()
    if code == EXIT_INTERRUPTED:
        for stream in (sys.stdout, sys.stderr):
            try:
                if stream is not None:
                    stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    run()
