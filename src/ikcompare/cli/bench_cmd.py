"""``ikcompare bench``: the per-solver speed table (a benchmark, never a test)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ikcompare.cli.common import (
    add_chain_args,
    add_solver_args,
    chain_from_args,
    common_from_args,
    positive,
    seed_from_args,
    solver_specs,
    tolerances_from_args,
)


def add_parser(sub: Any) -> None:
    """Register ``bench``."""
    from ikcompare.bench import BENCH_SOLVERS, DEFAULT_CHAINS

    p = sub.add_parser("bench", help="per-solver speed table (a benchmark, not a test)")
    add_chain_args(p, many=True)
    p.add_argument(
        "--targets", type=int, default=100_000, help="targets of the batch rows per chain [100000]"
    )
    p.add_argument(
        "--scalar-targets",
        type=int,
        default=1000,
        help="targets of the per-target rows (the first ones) [1000]",
    )
    p.add_argument(
        "--solvers",
        help=f"comma list of solver specs [{','.join(BENCH_SOLVERS)}, and every installed "
        "peer:NAME]",
    )
    p.add_argument(
        "--pose",
        action="store_true",
        help="pose targets (x, y, phi) for RRR chains; position-only solvers are left out",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (docs/JSON.md)")
    p.epilog = f"default chains: {', '.join(DEFAULT_CHAINS)}"
    add_solver_args(p)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark; print the tables or the JSON object."""
    from ikcompare.bench import (
        DEFAULT_CHAINS,
        MAX_SCALAR_TARGETS,
        MAX_TARGETS,
        bench_json,
        bench_solvers,
        run_bench,
    )

    positive(args.targets, "--targets", MAX_TARGETS)
    positive(args.scalar_targets, "--scalar-targets", MAX_SCALAR_TARGETS)
    common = common_from_args(args)
    if args.solvers is None:
        solvers = list(bench_solvers())
    else:
        _, solvers = solver_specs(args.solvers, common)
    chains = [chain_from_args(c, args) for c in (args.chains or DEFAULT_CHAINS)]
    seed = seed_from_args(args)
    tol = tolerances_from_args(args)
    results = run_bench(
        chains, args.targets, seed, solvers, common, tol, args.scalar_targets, pose=args.pose
    )
    if args.json:
        print(json.dumps(bench_json(results)))
    else:
        from ikcompare.bench import format_bench

        print(format_bench(results, args.targets, seed, tol, sys.argv[1:], args.scalar_targets))
    return 0
