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
