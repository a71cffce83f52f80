"""``ikcompare path``: one Cartesian path, every solver tracking it, against the exact track."""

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
    solver_specs,
    tolerances_from_args,
)
from ikcompare.cli.values import ArgumentError, parse_list, parse_number
from ikcompare.report.document import counted

DEFAULT_SOLVERS = "dls,qp,lm"


def add_parser(sub: Any) -> None:
    """Register ``path``."""
    p = sub.add_parser("path", help="one Cartesian path: each solver tracks it, warm started")
    add_chain_args(p)
    kind = p.add_mutually_exclusive_group(required=True)
    kind.add_argument("--line", help="X,Y:X,Y, from A to B [m]")
    kind.add_argument("--arc", help="CX,CY,R,A0:A1, centre, radius [m], angles [rad]")
    kind.add_argument("--circle", help="CX,CY,R[,A0], one full turn from angle A0 [rad]")
    kind.add_argument("--polyline", help="X,Y:X,Y:..., through the points in order [m]")
    kind.add_argument("--points", help="X,Y[,PHI]:X,Y[,PHI]:..., the steps themselves")
    p.add_argument("--steps", type=int, default=100, help="samples by arc length [100]")
    p.add_argument("--phi", help="pose targets (RRR): PHI, or PHI0:PHI1 linear along the path")
    p.add_argument(
        "--start",
        default="fixed",
        help="step 0's initial guess: fixed, a branch label, or q1,q2,... [fixed]",
    )
    p.add_argument(
        "--solvers",
        default=DEFAULT_SOLVERS,
        help=f"comma list of solver specs NAME[key=value,...] [{DEFAULT_SOLVERS}]",
    )
    p.add_argument(
        "--jump-threshold", type=float, default=0.5, help="a joint jump above this counts [0.5]"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (docs/JSON.md)")
    add_solver_args(p)


def _points(text: str, what: str) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(parse_list(part, what)) for part in text.split(":"))


def path_spec(args: argparse.Namespace) -> Any:
    """The :class:`PathSpec` of the path flags."""
    from ikcompare.paths.geometry import PathSpec

    phi: tuple[float, ...] = ()
    if args.phi is not None:
        phi = tuple(parse_number(v, "--phi") for v in args.phi.split(":"))
        if len(phi) not in (1, 2):
            raise ArgumentError(f"--phi {args.phi!r}: expected PHI or PHI0:PHI1")
    steps = args.steps
    if args.line is not None:
        return PathSpec("line", _points(args.line, "--line"), steps=steps, phi=phi, name="line")
    if args.polyline is not None:
        pts = _points(args.polyline, "--polyline")
        return PathSpec("polyline", pts, steps=steps, phi=phi, name="polyline")
    if args.points is not None:
        return PathSpec("points", _points(args.points, "--points"), phi=phi, name="points")
    if args.arc is not None:
        head, _, tail = args.arc.rpartition(":")
        if not head or not tail or len(head.split(",")) != 4:
            raise ArgumentError(f"--arc {args.arc!r}: expected CX,CY,R,A0:A1")
        v = parse_list(head, "--arc")
        a1 = parse_number(tail, "--arc")
        return PathSpec("arc", ((v[0], v[1]),), v[2], (v[3], a1), steps=steps, phi=phi, name="arc")
    v = parse_list(args.circle, "--circle")
    if len(v) not in (3, 4):
        raise ArgumentError(f"--circle {args.circle!r}: expected CX,CY,R or CX,CY,R,A0")
    return PathSpec(
        "circle", ((v[0], v[1]),), v[2], tuple(v[3:]), steps=steps, phi=phi, name="circle"
    )


def run(args: argparse.Namespace) -> int:
    """Track the path with every solver; print the table or the JSON object."""
    from ikcompare.paths.compare import compare_path

    chain = chain_from_args(args.chain, args)
    common = common_from_args(args)
    _, solvers = solver_specs(args.solvers, common)
    start: Any = args.start
    if "," in start:  # a q0 (branch labels have no commas; every chain has 2 joints or more)
        start = parse_list(start, "--start")
    if not 0.0 < args.jump_threshold < 100.0:
        raise ArgumentError(f"--jump-threshold {args.jump_threshold}: expected a value in (0, 100)")
    spec = path_spec(args)
    pose = bool(spec.phi) or (spec.kind == "points" and len(spec.points[0]) == 3)
    doc = compare_path(
        chain, spec, solvers, start, pose, common, tolerances_from_args(args), args.jump_threshold
    )
    for skip in doc["skipped"]:
        print(f"ikcompare: {skip['solver']} skipped: it {skip['why']}", file=sys.stderr)
    print(json.dumps(doc) if args.json else format_path(doc))
    return 0


def _f(v: Any, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def format_path(doc: dict[str, Any]) -> str:
    """The per-solver table of a ``path`` document."""
    p, e = doc["path"], doc["exact"]
    lines = [
        f"path: {p['kind']} on {doc['chain']}, {p['steps']} steps, {p['length']:.4g} m"
        f"{', pose targets' if p['pose'] else ''}; step 0 from {p['start']}",
    ]
    gaps = e["steps_without_legal_branch"]
    windows = ", ".join(f"s in [{a:.3g}, {b:.3g}]" for a, b in e["windows_s"]) or "none"
    lines.append(
        f"exact track: {counted(e['switches'], 'switch', 'switches')} needed (windows: {windows}); "
        f"largest jump {e['max_jump']:.3g}, travel {e['travel']:.3g}"
        + (f" (self-motion families, on a φ grid of {e['phi_step']:g} rad)" if e["family"] else "")
        + (f"; {counted(len(gaps), 'step', 'steps')} with no legal solution" if gaps else "")
    )
    lines.append(
        f"{'solver':<28} {'completion':>10} {'1st fail s':>10} {'flips':>5} {'avoid':>5} "
        f"{'forced':>6} {'max jump':>8} {'exact':>7} {'jumps':>5} {'travel x':>8} {'us/step':>8}"
    )
    for r in doc["solvers"]:
        lines.append(
            f"{r['solver']:<28} {100 * r['completion']:>9.1f}% "
            f"{_f(r['first_failure_s'], '.3g'):>10} "
            f"{r['flips']:>5} {_f(r['flips_avoidable'], 'd'):>5} {_f(r['flips_forced'], 'd'):>6} "
            f"{r['max_jump']:>8.3g} {_f(r['exact_max_jump'], '.3g'):>7} {r['jumps']:>5} "
            f"{_f(r['travel_ratio'], '.3g'):>8} {_f(r['latency_us_p50'], '.1f'):>8}"
        )
    lines.append(
        f"jumps: joint jumps above {doc['jump_threshold']:g} between successive successes "
        "(full-circle joints modulo 2π); travel x: the solver's joint travel over the exact "
        "track's (complete runs only); flips avoidable / forced: DEFINITIONS.md, Paths"
    )
    return "\n".join(lines)
