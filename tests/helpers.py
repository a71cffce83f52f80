"""Helpers shared by the tests."""

from __future__ import annotations

import warnings

import numpy as np

from ikcompare.models import Chain
from ikcompare.models.robots import robot_chain


def quiet_robot(name: str) -> Chain:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robot_chain(name)


def random_q(chain: Chain, rng: np.random.Generator, n: int) -> np.ndarray:
    lo, hi = chain.lower, chain.upper
    return lo + rng.random((n, chain.n)) * (hi - lo)


def same_but_path(fast: object, general: object, path: str = "kernel") -> bool:
    """Whether a solver's result and the general loop's record the same extras, and each the
    path that ran it (``extras["path"]``: ``path``, the one expected of the solver, against
    ``general``)."""
    a, b = dict(fast.extras), dict(general.extras)  # type: ignore[attr-defined]
    return a.pop("path") == path and b.pop("path") == "general" and a == b
