"""The ``ikcompare`` command line (a contract: see DESIGN.md).

Exit codes: 0 done, 1 a check failed (``cases``), 2 bad input (one line on
stderr, no traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ikcompare import __version__
from ikcompare.cli_args import ArgumentError, parse_limits, parse_list
from ikcompare.exceptions import IKCompareError, IKCompareWarning

if TYPE_CHECKING:
    from ikcompare.models import Chain
    from ikcompare.solvers.ik_options import IKOptions

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad usage as one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``ikcompare: error: ...`` and exit 2."""
        self.exit(
            EXIT_BAD_INPUT,
            f"ikcompare: error: {message} (see 'ikcompare {self.prog.split()[-1]} --help')\n",
        )


def _add_chain_args(p: argparse.ArgumentParser, many: bool = False) -> None:
    if many:
        p.add_argument(
            "chains", nargs="*", metavar="CHAIN", help="chains (default: the report set)"
        )
    else:
        p.add_argument("chain", metavar="CHAIN", help="preset, robot name, or .toml / .urdf path")
    p.add_argument("--lengths", help="link lengths [m], e.g. 1,0.7 (overrides the chain's)")
    p.add_argument(
        "--limits", help="joint limits, one lo:hi per joint: --limits=-3.1416:3.1416,0.1:2.6"
    )
    p.add_argument("--tip", help="tip frame of a .urdf chain")


def _add_solver_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("numerical solver options (defaults in brackets)")
    g.add_argument("--tol", type=float, default=1e-6, help="convergence tolerance [m, rad] [1e-6]")
    g.add_argument("--max-iterations", type=int, default=100, help="iterations per start [100]")
    g.add_argument("--damping", default="error", help="fixed | error | sigma [error]")
    g.add_argument(
        "--damping-value", type=float, default=0.05, help="λ0 of fixed/sigma damping [0.05]"
    )
    g.add_argument("--restarts", type=int, default=None, help="random restarts (dls_restarts: 50)")
    g.add_argument(
        "--step-max", type=float, default=math.inf, help="largest joint step [rad] [inf]"
    )
    g.add_argument(
        "--box", action="store_true", help="treat full-circle joints as a box (no wrapping)"
    )
    g.add_argument("--qp-solver", default="osqp", help="qpsolvers backend of qp_qpsolvers [osqp]")
    g.add_argument("--seed", type=int, default=0, help="seed of random restarts and targets [0]")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(prog="ikcompare", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"ikcompare {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sub.add_parser("chains", help="list presets and example-robot-data chains")

    p = sub.add_parser("solve", help="every exact branch, and what each solver does")
    _add_chain_args(p)
    p.add_argument("--target", required=True, help="x,y or x,y,phi [m, m, rad]")
    p.add_argument("--q0", help="initial guess, one value per joint (default: 0 clipped to limits)")
    p.add_argument("--solvers", default="closed_form", help="comma list: closed_form,dls,qp,...")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _add_solver_args(p)

    from ikcompare.cli_commands import add_more_commands

    add_more_commands(sub, _add_chain_args, _add_solver_args)
    return parser


def options_from_args(args: argparse.Namespace) -> IKOptions:
    """IKOptions from the solver flags."""
    from ikcompare.solvers.ik_options import IKOptions
    from ikcompare.solvers.qp_backends import check_backend

    check_backend(args.qp_solver)
    kw: dict[str, Any] = {
        "tol": args.tol,
        "max_iterations": args.max_iterations,
        "damping": args.damping,
        "damping_value": args.damping_value,
        "step_max": args.step_max,
        "wrap_full_circle": not args.box,
        "qp_solver": args.qp_solver,
        "seed": args.seed,
    }
    if args.restarts is not None:
        kw["restarts"] = args.restarts
    return IKOptions(**kw)


def chain_from_args(spec: str, args: argparse.Namespace) -> Chain:
    """The chain named ``spec`` with ``--lengths`` / ``--limits`` applied."""
    from ikcompare.models import load_chain

    chain = load_chain(spec, tip=args.tip)
    if args.lengths:
        chain = chain.with_lengths(parse_list(args.lengths, "--lengths"))
    if args.limits:
        chain = chain.with_limits(parse_limits(args.limits))
    return chain


def cmd_chains(args: argparse.Namespace) -> int:
    """``ikcompare chains``."""
    from ikcompare.models import PRESETS
    from ikcompare.models.robots import ROBOTS

    print("presets:")
    for make in PRESETS.values():
        print(f"  {make().describe()}")
    print("example-robot-data chains:")
    for name, robot in ROBOTS.items():
        print(f"  {name:24s} {robot.summary}")
    return EXIT_OK


def cmd_solve(args: argparse.Namespace) -> int:
    """``ikcompare solve``."""
    import numpy as np

    from ikcompare.solve_report import format_solve, solve_target
    from ikcompare.solvers.registry import CLOSED_FORM, get_solver

    chain = chain_from_args(args.chain, args)
    target = parse_list(args.target, "--target")
    names = [s.strip() for s in args.solvers.split(",") if s.strip()]
    for name in names:
        if name != CLOSED_FORM:
            get_solver(name)
    q0 = None
    if args.q0:
        q0 = np.array(parse_list(args.q0, "--q0"))
    options = options_from_args(args)
    numerical = [n for n in names if n != CLOSED_FORM]
    doc = solve_target(chain, target, numerical, q0, options)
    if args.json:
        print(json.dumps(doc))
    else:
        print(format_solve(doc))
    return EXIT_OK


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
    handlers = {"chains": cmd_chains, "solve": cmd_solve}
    from ikcompare.cli_commands import MORE_HANDLERS

    handlers.update(MORE_HANDLERS)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            code = handlers[args.command](args)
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


__all__ = ["main"]
