"""The ``ikcompare`` executable: the command line, interruptible from its first instant.

Only the standard library is imported here, so that a Ctrl-C during the start-up
imports (numpy, Pinocchio: about 0.6 s) ends the process like one during a run: one
line on stderr, exit status 130, no traceback. A SIGTERM does the same, with exit 143.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from ikcompare import interrupt
from ikcompare.interrupt import (
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    caused_by_interrupt,
    interrupted,
)


def main(argv: Sequence[str] | None = None) -> int:
    """Import the command line and run it; a Ctrl-C at any moment is exit 130 (SIGTERM 143)."""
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
    if code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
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
