"""``ikcompare cases``: the joint-limit case suite; exit 1 on a failed case."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ikcompare.cli.common import add_solver_args, common_from_args, tolerances_from_args
from ikcompare.cli.values import ArgumentError


def add_parser(sub: Any) -> None:
    """Register ``cases``."""
    p = sub.add_parser("cases", help="joint-limit case suite; exit 1 on a failed case")
    p.add_argument("file", nargs="?", metavar="FILE.toml", help="case file (docs/CASES.md)")
    p.add_argument("--builtin", action="store_true", help="run the built-in suite")
    p.add_argument("--json", action="store_true", help="print the outcomes as JSON")
    p.add_argument("--scalar", action="store_true", help="solve per target, never batched")
    p.add_argument(
        "--deg",
        action="store_true",
        help="the case files' angles in degrees: revolute limits, the target's phi, revolute q0",
    )
    add_solver_args(p)


def run(args: argparse.Namespace) -> int:
    """Check every case; 0 if all pass, 1 otherwise."""
    from ikcompare.cases import builtin_cases, format_results, load_cases, prepare_case, run_case

    if not args.file and not args.builtin:
        raise ArgumentError("cases: give a FILE.toml or --builtin")
    cases = (builtin_cases() if args.builtin else []) + (load_cases(args.file) if args.file else [])
    common = common_from_args(args)
    tolerances = tolerances_from_args(args)
    from ikcompare.solvers.config.resolve import PRESETS, resolve
    from ikcompare.solvers.core.spec import parse_spec

    # the flags on each preset the cases use: a bad flag names the flag, not a case
    for name in sorted({parse_spec(n).name for c in cases for n in c.solvers} & set(PRESETS)):
        resolve(name, common)
    # every case set up before any runs: a bad flag or case is exit 2, not a failed case
    ready = [prepare_case(c, common, args.scalar, deg=args.deg) for c in cases]
    results = [run_case(c, tolerances=tolerances) for c in ready]
    if args.json:
        print(json.dumps([r.to_dict() for r in results]))
    else:
        print(format_results(results))
    return 0 if all(r.passed for r in results) else 1
