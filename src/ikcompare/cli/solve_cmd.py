"""``ikcompare solve``: one target, every exact branch, and what each solver does."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ikcompare.cli.common import (
    add_chain_args,
    add_solver_args,
    chain_from_args,
    common_from_args,
    solver_specs,
    tolerances_from_args,
)
from ikcompare.cli.values import ArgumentError, parse_list
from ikcompare.solvers.core.task_space import TASK_SPACES

DEFAULT_SOLVERS = "closed_form,dls,qp"
#: Largest distance of a --world point off the chain's plane [m].
WORLD_TOL = 1e-6


def add_parser(sub: Any) -> None:
    """Register ``solve``."""
    p = sub.add_parser("solve", help="every exact branch, and what each solver does")
    add_chain_args(p)
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--target", help="x,y or x,y,phi in the chain's 2-D frame [m, m, rad]")
    where.add_argument(
        "--world",
        help="X,Y,Z: a position target in world coordinates [m], mapped into the chain's "
        "plane (refused if it is off the plane by more than 1e-6 m)",
    )
    p.add_argument(
        "--q0", help="initial guess, one value per joint (default: mid-range, off a singular pose)"
    )
    p.add_argument(
        "--solvers",
        default=DEFAULT_SOLVERS,
        help=f"comma list of solver specs NAME[key=value,...] [{DEFAULT_SOLVERS}]",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (docs/JSON.md)")
    p.add_argument(
        "--deg",
        action="store_true",
        help="angles in degrees: the target's phi, revolute --limits and --q0, and the printed "
        "q and phi (--json stays in radians)",
    )
    add_solver_args(p)


def run(args: argparse.Namespace) -> int:
    """Solve and print the table or the JSON object."""
    import numpy as np

    from ikcompare.solve_report import format_solve, solve_target

    chain = chain_from_args(args.chain, args)  # with --deg, revolute limits in degrees
    if args.world is not None:
        point = parse_list(args.world, "--world")
        if len(point) != 3:
            raise ArgumentError(f"--world: {args.world!r} has {len(point)} values; expected X,Y,Z")
        x, y, off = chain.plane.to_plane(np.array(point))
        if abs(off) > WORLD_TOL:
            raise ArgumentError(
                f"--world {args.world}: the point is {abs(off):.6g} m off the plane of "
                f"{chain.name!r} ({chain.plane.description}); expected a point on it "
                f"(within {WORLD_TOL:g} m)"
            )
        target = [x, y]
    else:
        target = parse_list(args.target, "--target")
    space = TASK_SPACES.get(len(target))  # a wrong length is refused below, with the chain
    if args.deg and space is not None and space.has_angle:
        target[2] = math.radians(target[2])
    common = common_from_args(args)
    _, numerical = solver_specs(args.solvers, common)
    q0 = None
    if args.q0 is not None:
        q0 = np.array(parse_list(args.q0, "--q0"))
        if q0.size != chain.n:
            raise ArgumentError(
                f"--q0: {args.q0!r} has {q0.size} values; expected {chain.n} "
                f"(one per joint of {chain.name!r})"
            )
        if args.deg:
            q0 = np.where(np.array(chain.revolute), np.radians(q0), q0)
    doc = solve_target(chain, target, numerical, q0, common, tolerances_from_args(args))
    model = chain.build()
    doc["world"] = {
        "target": chain.plane.to_world(target[0], target[1]).tolist(),
        "results": [
            chain.plane.to_world(*model.fk(np.array(r["q"]))[:2]).tolist()
            for r in doc["results"]  # type: ignore[attr-defined]
        ],
    }
    for skip in doc.get("skipped", []):  # type: ignore[attr-defined]
        print(f"ikcompare: {skip['solver']} skipped: it {skip['why']}", file=sys.stderr)
    print(json.dumps(doc) if args.json else format_solve(doc, deg=args.deg))
    return 0
