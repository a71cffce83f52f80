"""``ikcompare report``: comparison reports (default: the committed set)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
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

#: Upper bounds of the sizes a user can ask for.
MAX_TARGETS = 100_000
MAX_GRID = 400
MAX_WORKERS = 64


def add_parser(sub: Any) -> None:
    """Register ``report``."""
    p = sub.add_parser("report", help="comparison reports (default: the committed set)")
    add_chain_args(p, many=True)
    p.add_argument("--targets", type=int, help="targets per set (legal and disc) [200]")
    p.add_argument("--out", default="reports", help="output folder [reports]")
    p.add_argument("--solvers", help="comma list of solver specs NAME[key=value,...]")
    p.add_argument("--pose", action="store_true", help="pose targets (x, y, phi) for RRR chains")
    p.add_argument("--workers", type=int, help="processes [all cores]")
    p.add_argument("--grid", type=int, help="side of the map grids (targets; basin starts) [200]")
    p.add_argument(
        "--scalar", action="store_true", help="solve per target even where batching applies"
    )
    add_solver_args(p)


def run(args: argparse.Namespace) -> int:
    """Run the comparisons and write the reports."""
    from ikcompare.compare.default_set import BASE_SOLVERS, default_specs
    from ikcompare.compare.plan import RunSpec
    from ikcompare.compare.pool import pool
    from ikcompare.compare.run import run as run_comparison
    from ikcompare.publish import publish
    from ikcompare.report.atomic import write_atomic
    from ikcompare.report.index import index

    common = common_from_args(args)
    tolerances = tolerances_from_args(args)
    seed = seed_from_args(args)
    solvers: tuple[str, ...] | None = None
    if args.solvers is not None:
        solvers = tuple(solver_specs(args.solvers, common)[1]) or None
    if args.workers is not None:
        positive(args.workers, "--workers", MAX_WORKERS)
    changes: dict[str, Any] = {}
    if args.targets is not None:
        positive(args.targets, "--targets", MAX_TARGETS)
        changes.update(n_legal=args.targets, n_disc=args.targets)
    if args.grid is not None:
        positive(args.grid, "--grid", MAX_GRID)
        changes.update(grid=args.grid, basin_grid=args.grid)
    if args.chains:
        specs = [
            RunSpec(
                name=Path(name).stem if "/" in name else name,
                chain=chain_from_args(name, args),
                solvers=solvers or BASE_SOLVERS,
                common=common,
                tolerances=tolerances,
                pose=args.pose,
                seed=seed,
            )
            for name in args.chains
        ]
    else:
        specs = default_specs(seed, common, tolerances)
        if solvers:
            specs = [dataclasses.replace(s, solvers=solvers) for s in specs]
    if args.scalar:
        changes["scalar"] = True
    specs = [dataclasses.replace(s, **changes) for s in specs]
    for s in specs:
        s.configs()  # every solver of every report resolved before any work
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)  # fail before any work if it cannot be made
    started = time.perf_counter()
    entries = []
    # each report is written and rendered in a second process while the next one runs
    with pool(1) as publisher:
        pending = []
        for spec in specs:
            print(f"report {spec.name}: {spec.title or spec.chain.describe()}", file=sys.stderr)
            output = run_comparison(spec, workers=args.workers)
            pending.append(
                (
                    spec,
                    output.wall_s,
                    publisher.submit(publish, spec, output, out / spec.name, sys.argv[1:]),
                )
            )
        for spec, wall_s, future in pending:
            folder = future.result()
            summary = json.loads((folder / "summary.json").read_text())
            entries.append((spec.name, spec.title or spec.chain.describe(), summary))
            print(f"  wrote {folder} (run {wall_s:.1f} s)", file=sys.stderr)
    if not args.chains:
        write_atomic(out / "README.md", index(entries))
    print(f"{len(specs)} report(s) in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    return 0
