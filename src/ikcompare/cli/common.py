"""What several commands share: chain flags, solver flags, and reading them.

Solver flags default to *unset*: only the flags a user gives become common
options (applied to every solver they exist for, and an error where they
contradict a preset, see :mod:`ikcompare.solvers.config.resolve`).
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

from ikcompare.cli.values import ArgumentError, parse_limits, parse_list, parse_number
from ikcompare.models.tolerances import SUCCESS_TOL, Tolerances
from ikcompare.solvers.config.resolve import CLOSED_FORM, resolve
from ikcompare.solvers.core.spec import split_specs

if TYPE_CHECKING:
    from ikcompare.models import Chain

#: flag destination → common option key.
SOLVER_FLAGS = {
    "tol": "tol",
    "max_iterations": "max_iterations",
    "damping": "damping",
    "damping_value": "damping_value",
    "restarts": "restarts",
    "step_max": "step_max",
    "qp_solver": "backend",
    "time_limit": "time_limit_ms",
}


def add_chain_args(p: argparse.ArgumentParser, many: bool = False) -> None:
    """CHAIN (or CHAIN ...), ``--lengths``, ``--limits``, ``--tip``."""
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


def _float(what: str) -> Any:
    def parse(text: str) -> float:
        try:
            return parse_number(text, what)
        except ArgumentError as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix(f"{what}: ")) from None

    return parse


def add_solver_args(p: argparse.ArgumentParser) -> None:
    """The solver flags (common options) and the verdict's ``--success-tol``."""
    g = p.add_argument_group(
        "options for every solver (a flag that contradicts a preset is an error; "
        "per solver, write NAME[key=value,...]; docs/CLI.md)"
    )
    g.add_argument("--tol", type=_float("--tol"), help="stop tolerance of the solvers [1e-6]")
    g.add_argument("--max-iterations", type=int, help="iteration cap per start [100]")
    g.add_argument("--damping", help="fixed | error | sigma | none [error]")
    g.add_argument("--damping-value", type=_float("--damping-value"), help="λ0 [m] [0.05]")
    g.add_argument("--restarts", type=int, help="random restarts after a failed start [0]")
    g.add_argument("--step-max", type=_float("--step-max"), help="largest joint step [inf]")
    g.add_argument("--time-limit", type=_float("--time-limit"), help="ms per solve [none]")
    g.add_argument(
        "--box", action="store_true", help="treat full-circle joints as a box (no wrapping)"
    )
    g.add_argument("--qp-solver", help="QP backend of every QP solver (backend=NAME) [exact]")
    g.add_argument("--seed", type=int, default=None, help="seed of targets and restarts [0]")
    g.add_argument(
        "--success-tol",
        type=_float("--success-tol"),
        default=None,
        help=f"verdict: largest verified error of a success [m, rad] [{SUCCESS_TOL:g}]",
    )


def common_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The common options the user set on the command line."""
    out: dict[str, Any] = {}
    for dest, key in SOLVER_FLAGS.items():
        value = getattr(args, dest, None)
        if value is not None:
            out[key] = value
    if getattr(args, "box", False):
        out["wrap_full_circle"] = False
    if getattr(args, "seed", None) is not None:
        out["seed"] = seed_from_args(args)
    return out


def seed_from_args(args: argparse.Namespace) -> int:
    """``--seed`` (default 0), checked."""
    seed = getattr(args, "seed", None)
    if seed is None:
        return 0
    if not 0 <= seed < 2**63:
        raise ArgumentError(f"--seed = {seed}: expected an integer in [0, 2^63)")
    return int(seed)


def tolerances_from_args(args: argparse.Namespace) -> Tolerances:
    """The verdict's tolerances (``--success-tol``)."""
    value = getattr(args, "success_tol", None)
    return Tolerances() if value is None else Tolerances(success=value)


def solver_specs(text: str, common: dict[str, Any]) -> tuple[bool, list[str]]:
    """``(closed form asked for, numerical specs)`` of a ``--solvers`` list, each resolved."""
    specs = split_specs(text)
    numerical = [s for s in specs if s != CLOSED_FORM]
    for s in numerical:
        resolve(s, common)  # bad specs and conflicts fail before any work
    return len(numerical) < len(specs), numerical


def chain_from_args(spec: str, args: argparse.Namespace) -> Chain:
    """The chain named ``spec`` with ``--lengths`` / ``--limits`` applied.

    With ``--deg`` (where the command has it) the limits of revolute joints are read in
    degrees; a slider's in metres.
    """
    from ikcompare.models import load_chain

    limits = parse_limits(args.limits) if args.limits is not None else None
    if limits is not None and getattr(args, "deg", False):  # revolute limits in degrees
        revolute = load_chain(spec, tip=args.tip).revolute
        if len(limits) == len(revolute):
            limits = [
                (math.radians(lo), math.radians(hi)) if rev else (lo, hi)
                for (lo, hi), rev in zip(limits, revolute, strict=True)
            ]
    chain = load_chain(spec, tip=args.tip, limits=limits)
    if args.lengths is not None:
        chain = chain.with_lengths(parse_list(args.lengths, "--lengths"))
    return chain


def positive(value: int, flag: str, most: int) -> int:
    """``value`` if 1 <= value <= most; else :class:`ArgumentError`."""
    if not 1 <= value <= most:
        raise ArgumentError(f"{flag} = {value}: expected an integer from 1 to {most}")
    return value
