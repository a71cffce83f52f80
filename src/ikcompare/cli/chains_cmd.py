"""``ikcompare chains``: the presets and example-robot-data chains."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(sub: Any) -> None:
    """Register ``chains``."""
    sub.add_parser("chains", help="list presets and example-robot-data chains")


def run(args: argparse.Namespace) -> int:
    """Print the chains."""
    from ikcompare.models import PRESETS
    from ikcompare.models.robots import ROBOTS

    print("presets:")
    for make in PRESETS.values():
        print(f"  {make().describe()}")
    print("example-robot-data chains:")
    for name, robot in ROBOTS.items():
        print(f"  {name:24s} {robot.summary}")
    return 0
