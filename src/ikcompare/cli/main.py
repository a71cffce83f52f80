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
from ikcompare.cli import bench_cmd, cases_cmd, chains_cmd, report_cmd, solve_cmd
from ikcompare.cli.values import ArgumentError
from ikcompare.models.exceptions import IKCompareError, IKCompareWarning

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2

#: Every command: name → module with ``add_parser(sub)`` and ``run(args) -> int``.
COMMANDS: dict[str, ModuleType] = {
    "chains": chains_cmd,
    "solve": solve_cmd,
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


#: Options whose values may start with a minus sign (negative numbers).
NUMERIC_OPTIONS = ("--target", "--q0", "--lengths", "--limits")
_NEGATIVE = re.compile(r"^-(\d|\.\d|pi)")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--target -1,0.2`` → ``--target=-1,0.2`` (argparse would read -1,0.2 as an option)."""
    out: list[str] = []
    items = list(argv)
    i = 0
    while i < len(items):
        a = items[i]
        if a in NUMERIC_OPTIONS and i + 1 < len(items) and _NEGATIVE.match(items[i + 1]):
            out.append(f"{a}={items[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
    handler: Callable[[argparse.Namespace], int] = COMMANDS[args.command].run
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            code = handler(args)
        for w in caught:
            if issubclass(w.category, IKCompareWarning):
                print(f"ikcompare: warning: {w.message}", file=sys.stderr)
        return code
    except (IKCompareError, ArgumentError) as exc:
        print(f"ikcompare: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a folder that cannot be written, a file that cannot be read
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"ikcompare: error: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("ikcompare: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # a bug: still one line, but say so
        if os.environ.get("IKCOMPARE_DEBUG"):
            raise
        print(
            f"ikcompare: internal error ({type(exc).__name__}: {exc}); "
            "rerun with IKCOMPARE_DEBUG=1 for a traceback and please report it",
            file=sys.stderr,
        )
        return 3
