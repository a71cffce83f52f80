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


MORE_HANDLERS["bench"] = cmd_bench
