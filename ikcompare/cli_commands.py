"""Subcommands beyond ``chains`` and ``solve``: ``report``, ``cases``, ``bench``."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

MORE_HANDLERS: dict[str, Callable[[argparse.Namespace], int]] = {}


def add_more_commands(
    sub: Any, add_chain_args: Callable[..., None], add_solver_args: Callable[..., None]
) -> None:
    """Register the parsers of the further subcommands."""
