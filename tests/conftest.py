"""Shared fixtures: chains built in code, seeded generators."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.models import Chain, ChainModel, load_chain, make_chain

PI = math.pi


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def rr() -> Chain:
    return load_chain("rr")


@pytest.fixture(scope="session")
def rr_model(rr: Chain) -> ChainModel:
    return rr.build()


@pytest.fixture(scope="session")
def rr_limited() -> Chain:
    return make_chain("rr_lim", "RR", [1.0, 0.7], [(-3.1416, 3.1416), (0.1, 2.6)])


@pytest.fixture(scope="session")
def rp() -> Chain:
    return load_chain("rp")


@pytest.fixture(scope="session")
def rrr() -> Chain:
    return load_chain("rrr")
