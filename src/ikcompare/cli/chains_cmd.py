"""``ikcompare chains``: the presets and example-robot-data chains."""

from __future__ import annotations

import argparse
import warnings
from typing import Any


def add_parser(sub: Any) -> None:
    """Register ``chains``."""
    sub.add_parser("chains", help="list presets and example-robot-data chains")


def run(args: argparse.Namespace) -> int:
    """Print the chains."""
    from ikcompare.models import PRESETS
    from ikcompare.models.exceptions import IKCompareError
    from ikcompare.models.robots import ROBOTS, robot_chain

    print("presets:")
    for make in PRESETS.values():
        print(f"  {make().describe()}")
    print("example-robot-data chains (their planar sub-chain, derived from the URDF):")
    for name, robot in ROBOTS.items():
        print(f"  {name:24s} {robot.summary}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the limit rule applied is in the description
            try:
                chain = robot_chain(name)
            except IKCompareError as exc:  # e.g. a robot that cannot be reduced here
                print(f"  {'':24s} (not available: {exc})")
                continue
        print(f"  {'':24s} {chain.describe()}")
    return 0
