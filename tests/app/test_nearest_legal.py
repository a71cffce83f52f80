"""The nearest legal pose: exact on two-joint chains, within its stated bound on three.

Checked against a dense scan of the legal box: the exact answer is never farther than
the scan's best (it is the minimum), and the scan's best is never farther than the
exact answer plus the scan's own grid bound (so the exact answer is not too close).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.compare.nearest_legal import nearest_legal
from ikcompare.models import make_chain
from ikcompare.solvers.core.kinematics import planar_kinematics

SCAN = 501  # points per joint of the dense scan (two joints)


def _random_chain(rng: np.random.Generator, topology: str, i: int):
    lengths = rng.uniform(0.2, 1.2, 2)
    limits = []
    for j in range(2):
        prismatic = topology == "RP" and j == 1
        kind = i % 4
        if kind == 0:  # a locked joint
            v = rng.uniform(-1.0, 1.0) * (0.3 if prismatic else 3.0)
            limits.append((v, v))
        elif kind == 1:  # a range 5e-5 wide (the case of issue 17)
            v = rng.uniform(-1.0, 1.0)
            limits.append((v, v + 5e-5))
        elif prismatic:
            a, b = sorted(rng.uniform(-0.5, 0.5, 2))
            limits.append((a, b))
        else:
            a, b = sorted(rng.uniform(-math.pi, math.pi, 2))
            limits.append((a, b) if kind == 2 else (-math.pi, math.pi))
    return make_chain(f"c{i}", topology, list(lengths), limits)


def _scan(chain, kin, t: tuple[float, float], steps: int) -> tuple[float, float]:
    """``(best distance over the grid, the grid's bound)``."""
    lo = chain.lower
    hi = np.where(np.array(chain.full_circle), lo + 2 * math.pi, chain.upper)
    axes = [np.linspace(a, b, steps) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    fk = kin.fk_jacobian_t(grid, rows=2)[0]
    h = (hi - lo) / (steps - 1)
    reach = np.abs(chain.lengths).sum() + 1.0  # revolute lever arm or slider (≤ 1 per metre)
    return float(np.hypot(fk[0] - t[0], fk[1] - t[1]).min()), 0.5 * float(h.sum()) * reach


@pytest.mark.parametrize("topology", ["RR", "RP"])
@pytest.mark.parametrize("i", range(12))
def test_two_joint_nearest_legal_is_exact_against_a_dense_scan(topology: str, i: int) -> None:
    rng = np.random.default_rng(1000 * i + len(topology))
    chain = _random_chain(rng, topology, i)
    model = chain.build()
    kin = planar_kinematics(model)
    for _ in range(6):
        r = rng.uniform(0.0, 1.4) * chain.reach
        a = rng.uniform(-math.pi, math.pi)
        t = (r * math.cos(a), r * math.sin(a))
        got = nearest_legal(chain, model, t)
        q = np.array(got["closest_legal_q"])
        assert np.all(q >= chain.lower - 1e-12) and np.all(q <= chain.upper + 1e-12)
        assert got["closest_legal_bound"] == 0.0
        best, bound = _scan(chain, kin, t, SCAN)
        assert got["closest_legal_distance"] <= best + 1e-9
        assert best <= got["closest_legal_distance"] + bound + 1e-12


def test_the_issue_case_a_joint_at_its_limit_in_a_narrow_range() -> None:
    """A range 5e-5 rad wide: the grid-and-polish search once missed the nearest by 2e-5 m."""
    chain = make_chain("narrow", "RR", [1.0, 0.7], [(0.3, 0.30005), (0.1, 2.6)])
    model = chain.build()
    kin = planar_kinematics(model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        r, a = rng.uniform(0.2, 2.0), rng.uniform(-math.pi, math.pi)
        t = (r * math.cos(a), r * math.sin(a))
        got = nearest_legal(chain, model, t)
        best, _ = _scan(chain, kin, t, 801)
        assert got["closest_legal_distance"] <= best + 1e-9


@pytest.mark.parametrize(
    "limits",
    [
        [(1.0, 1.0), (0.0, 1.0), (-1.0, 1.0)],
        [(-2.5, 2.5)] * 3,
        [(0.0, 0.0), (0.5, 0.5), (-0.3, 0.3)],
    ],
)
def test_three_joint_nearest_legal_is_within_its_stated_bound(limits) -> None:
    chain = make_chain("r3", "RRR", [1.0, 0.7, 0.4], limits)
    model = chain.build()
    kin = planar_kinematics(model)
    for t in [(0.5, 0.5), (2.5, 0.3), (-0.1, 0.05), (0.0, -1.9)]:
        got = nearest_legal(chain, model, t)
        assert got["closest_legal_bound"] > 0.0
        best, _ = _scan(chain, kin, t, 121)
        assert got["closest_legal_distance"] <= best + got["closest_legal_bound"]
        q = np.array(got["closest_legal_q"])
        assert np.all(q >= chain.lower - 1e-12) and np.all(q <= chain.upper + 1e-12)
