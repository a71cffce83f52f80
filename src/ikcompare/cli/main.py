"""The ``ikcompare`` command line (a contract: ``docs/CLI.md``).

Exit codes: 0 done, 1 a check failed (``cases``), 2 bad input (one line on
stderr naming the value and what was expected, no traceback).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings
from collections.abc import Callable, Sequence
from types import ModuleType

from ikcompare import __version__
from ikcompare.cli import bench_cmd, cases_cmd, chains_cmd, path_cmd, report_cmd, solve_cmd
from ikcompare.cli.values import ArgumentError
from ikcompare.interrupt import caused_by_interrupt, checkpoint, interrupted
from ikcompare.models.exceptions import IKCompareError, IKCompareWarning

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2

#: Every command: name → module with ``add_parser(sub)`` and ``run(args) -> int``.
COMMANDS: dict[str, ModuleType] = {
    "chains": chains_cmd,
    "solve": solve_cmd,
    "path": path_cmd,
    "report": report_cmd,
    "cases": cases_cmd,
    "bench": bench_cmd,
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad usage as one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``ikcompare: error: ...`` and exit 2."""
        words = self.prog.split()
        where = f"ikcompare {words[-1]} --help" if len(words) > 1 else "ikcompare --help"
        self.exit(EXIT_BAD_INPUT, f"ikcompare: error: {message} (see '{where}')\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command."""
    parser = _Parser(
        prog="ikcompare",
        description="Optimisation-based IK against the exact answer, on planar chains.",
        epilog="Definitions and contracts: docs/ (DEFINITIONS.md, CLI.md, JSON.md, CASES.md).",
    )
    parser.add_argument("--version", action="version", version=f"ikcompare {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in COMMANDS.values():
        module.add_parser(sub)
    return parser


_NEGATIVE = re.compile(r"^-(\d|\.\d|pi)")


def value_options(parser: argparse.ArgumentParser) -> set[str]:
    """Every option string, of every command, that takes a value."""
    found: set[str] = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found |= value_options(sub)
        elif action.option_strings and action.nargs != 0:
            found.update(action.option_strings)
    return found


def join_negative_values(argv: Sequence[str], options: set[str]) -> list[str]:
    """``--world -1,0.2,0`` → ``--world=-1,0.2,0``, for every option in ``options``.

    argparse would read a value that starts with a minus sign (and is not a bare
    number) as an option; joined with ``=``, any option takes a negative number.
    """
    out: list[str] = []
    items = list(argv)
    i = 0
    while i < len(items):
        a = items[i]
        if a in options and i + 1 < len(items) and _NEGATIVE.match(items[i + 1].lower()):
            out.append(f"{a}={items[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush raises nothing."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no real file descriptor (a test's capture)
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    try:
        parser = build_parser()
        words = sys.argv[1:] if argv is None else argv
        args = parser.parse_args(join_negative_values(words, value_options(parser)))
        handler: Callable[[argparse.Namespace], int] = COMMANDS[args.command].run
        checkpoint()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            code = handler(args)
        for w in caught:
            if issubclass(w.category, IKCompareWarning):
                print(f"ikcompare: warning: {w.message}", file=sys.stderr)
        sys.stdout.flush()  # a closed stdout shows here, not at interpreter exit
        return code
    except BrokenPipeError:  # stdout closed early (`ikcompare chains | head -1`): done
        _silence_stdout()
        return EXIT_OK
    except (IKCompareError, ArgumentError) as exc:
        print(f"ikcompare: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a folder that cannot be written, a file that cannot be read
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"ikcompare: error: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:  # pools have ended their workers and cleared their debris
        return interrupted()
    except Exception as exc:  # a bug: still one line, but say so
        if caused_by_interrupt(exc):  # a Ctrl-C wrapped by the interpreter (an import)
            return interrupted()
        if os.environ.get("IKCOMPARE_DEBUG"):
            raise
        print(
            f"ikcompare: internal error ({type(exc).__name__}: {exc}); "
            "rerun with IKCOMPARE_DEBUG=1 for a traceback and please report it",
            file=sys.stderr,
        )
        return 3
