"""Subcommands beyond ``chains`` and ``solve``: ``report``, ``cases``, ``bench``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from ikcompare.cli_args import ArgumentError

MORE_HANDLERS: dict[str, Callable[[argparse.Namespace], int]] = {}


def add_more_commands(
    sub: Any, add_chain_args: Callable[..., None], add_solver_args: Callable[..., None]
) -> None:
    """Register the parsers of the further subcommands."""
    p = sub.add_parser("report", help="comparison reports (default: the committed set)")
    add_chain_args(p, many=True)
    p.add_argument(
        "--targets",
        type=int,
        default=None,
        help="targets per set (reachable-within-limits and disc) [200]",
    )
    p.add_argument("--out", default="reports", help="output folder [reports]")
    p.add_argument("--solvers", default=None, help="comma list of numerical solvers")
    p.add_argument("--pose", action="store_true", help="pose targets (x, y, phi) for RRR chains")
    p.add_argument("--workers", type=int, default=None, help="processes [all cores]")
    p.add_argument("--grid", type=int, default=None, help="side of the map grid [25]")
    add_solver_args(p)

    p = sub.add_parser("cases", help="joint-limit case suite; exit 1 on a failed case")
    p.add_argument("file", nargs="?", metavar="FILE.toml", help="case file")
    p.add_argument("--builtin", action="store_true", help="run the built-in suite")
    p.add_argument("--json", action="store_true", help="print the outcomes as JSON")

    p = sub.add_parser("bench", help="per-solver speed table (a benchmark, not a test)")
    add_chain_args(p, many=True)
    p.add_argument("--targets", type=int, default=1000, help="targets per chain [1000]")
    add_solver_args(p)


def _positive(value: int, flag: str) -> int:
    if value < 1:
        raise ArgumentError(f"{flag} = {value}: expected a positive integer")
    return value


def cmd_bench(args: argparse.Namespace) -> int:
    """``ikcompare bench``."""
    from ikcompare.bench import DEFAULT_CHAINS, run_bench
    from ikcompare.cli import chain_from_args, options_from_args

    _positive(args.targets, "--targets")
    chains = [chain_from_args(c, args) for c in (args.chains or DEFAULT_CHAINS)]
    print(run_bench(chains, args.targets, args.seed, options_from_args(args), sys.argv[1:]))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    """``ikcompare report``."""
    import dataclasses
    import time
    from pathlib import Path

    from ikcompare.cli import chain_from_args, options_from_args
    from ikcompare.compare import RunSpec, run
    from ikcompare.report import index, write_atomic, write_report
    from ikcompare.report_set import BASE_SOLVERS, default_specs
    from ikcompare.solvers.registry import get_solver

    options = options_from_args(args)
    solvers = None
    if args.solvers:
        solvers = tuple(
            s.strip() for s in args.solvers.split(",") if s.strip() and s != "closed_form"
        )
        for s in solvers:
            get_solver(s)
    if args.workers is not None:
        _positive(args.workers, "--workers")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)  # fail before any work if it cannot be made
    if args.chains:
        specs = []
        for name in args.chains:
            chain = chain_from_args(name, args)
            specs.append(
                RunSpec(
                    name=Path(name).stem if "/" in name else name,
                    chain=chain,
                    solvers=solvers or BASE_SOLVERS,
                    pose=args.pose,
                    seed=args.seed,
                    options=options,
                )
            )
    else:
        specs = default_specs(args.seed, options)
        if solvers:
            specs = [dataclasses.replace(s, solvers=solvers) for s in specs]
    changes: dict[str, Any] = {}
    if args.targets is not None:
        _positive(args.targets, "--targets")
        changes.update(n_legal=args.targets, n_disc=args.targets)
    if args.grid is not None:
        changes.update(grid=args.grid, basin_grid=args.grid)
    if args.seed:
        changes["seed"] = args.seed
    specs = [dataclasses.replace(s, **changes) for s in specs]
    started = time.perf_counter()
    entries = []
    for spec in specs:
        print(f"report {spec.name}: {spec.title or spec.chain.describe()}", file=sys.stderr)
        output = run(spec, workers=args.workers)
        folder = write_report(spec, output, out / spec.name, sys.argv[1:])
        summary = _read_summary(folder)
        entries.append((spec.name, spec.title or spec.chain.describe(), summary))
        print(f"  wrote {folder} in {output.wall_s:.1f} s", file=sys.stderr)
    if not args.chains:
        write_atomic(out / "README.md", index(out, entries))
    print(f"{len(specs)} report(s) in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    return 0


def _read_summary(folder: object) -> dict[str, Any]:
    import json
    from pathlib import Path

    data: dict[str, Any] = json.loads((Path(str(folder)) / "summary.json").read_text())
    return data


def cmd_cases(args: argparse.Namespace) -> int:
    """``ikcompare cases``."""
    import json

    from ikcompare.cases import builtin_cases, format_results, load_cases, run_case

    if not args.file and not args.builtin:
        raise ArgumentError("cases: give a FILE.toml or --builtin")
    cases = (builtin_cases() if args.builtin else []) + (load_cases(args.file) if args.file else [])
    results = [run_case(c) for c in cases]
    if args.json:
        print(json.dumps([r.to_dict() for r in results]))
    else:
        print(format_results(results))
    return 0 if all(r.passed for r in results) else 1


MORE_HANDLERS["bench"] = cmd_bench
MORE_HANDLERS["cases"] = cmd_cases
MORE_HANDLERS["report"] = cmd_report
