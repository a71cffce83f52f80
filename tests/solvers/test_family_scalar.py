"""The RRR family of one target in plain floats equals the vectorised family (issue 20, item 2).

numpy's ``arctan2`` and ``arccos`` and the C library's differ in the last bit
on some inputs, so the comparison is to 1e-12 rad, with the same number of
arcs and legal intervals, elbow by elbow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.models import make_chain
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.family import ELBOWS, FamilyEval, family_intervals
from ikcompare.solvers.closed_form.family_scalar import (
    family_constants,
    family_q,
    legal_intervals,
    representative,
)
from ikcompare.solvers.core.angles import legal_representatives, preferred_legal_q, preferred_q

TOL = 1e-12


def random_chains(rng: np.random.Generator, n: int) -> list:
    """Random RRR chains: bounded, full-circle, narrow and wider-than-2π-free ranges."""
    chains = [make_chain("rrr", "RRR", [1.0, 0.8, 0.5], [(-2.5, 2.5)] * 3)]
    for k in range(n):
        limits = []
        for _ in range(3):
            u = rng.random()
            if u < 0.2:
                limits.append((-math.pi, math.pi))
            elif u < 0.3:
                lo = rng.uniform(-3.0, 3.0)
                limits.append((lo, lo + 1e-3))
            else:
                lo = rng.uniform(-3.0, 1.0)
                limits.append((lo, lo + rng.uniform(0.3, 4.0)))
        chains.append(make_chain(f"c{k}", "RRR", list(rng.uniform(0.2, 1.5, 3)), limits))
    return chains


def targets_for(chain, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random targets over 1.1 reaches, the origin, and points on the outer and inner circles."""
    reach = float(sum(chain.lengths))
    x = rng.uniform(-1.1 * reach, 1.1 * reach, n)
    y = rng.uniform(-1.1 * reach, 1.1 * reach, n)
    ang = rng.uniform(-math.pi, math.pi, 4)
    l1, l2, l3 = chain.lengths
    inner = max(abs(l1 - l2) - l3, 0.0)
    radii = [reach, reach, inner, 0.0]
    x[:4] = [r * math.cos(a) for r, a in zip(radii, ang, strict=True)]
    y[:4] = [r * math.sin(a) for r, a in zip(radii, ang, strict=True)]
    return x, y


def same_intervals(a: list, b: list) -> bool:
    """Same count and ends within TOL."""
    return len(a) == len(b) and all(
        abs(p - q) <= TOL for u, v in zip(a, b, strict=True) for p, q in zip(u, v, strict=True)
    )


def test_scalar_family_equals_the_vectorised_one() -> None:
    """16 chains × 300 targets: arcs and each elbow's legal intervals agree to 1e-12 rad."""
    rng = np.random.default_rng(20)
    checked = legal = 0
    for chain in random_chains(rng, 15):
        x, y = targets_for(chain, rng, 300)
        fi = family_intervals(chain, x, y)
        for i in range(x.size):
            arcs, per_elbow = legal_intervals(chain, float(x[i]), float(y[i]))
            assert same_intervals(arcs, fi.exists(i)), (chain.name, i, arcs, fi.exists(i))
            for e in range(2):
                want = fi.intervals(i, e)
                assert same_intervals(per_elbow[e], want), (chain.name, i, e, per_elbow[e], want)
                legal += bool(want)
            checked += 1
    assert checked == 16 * 300
    assert legal > 1000  # the comparison sees many legal families, not only empty ones


def test_scalar_q_equals_the_vectorised_q() -> None:
    """q(φ) of each elbow, and the preferred legal representative, as the vectorised code."""
    rng = np.random.default_rng(21)
    for chain in random_chains(rng, 5):
        x, y = targets_for(chain, rng, 40)
        for i in range(x.size):
            for e, elbow in enumerate(ELBOWS):
                ev = FamilyEval(chain, float(x[i]), float(y[i]), elbow)
                phis = rng.uniform(-2 * math.pi, 2 * math.pi, 5)
                want = ev.q(phis)
                for k, phi in enumerate(phis):
                    got = family_q(chain, float(x[i]), float(y[i]), float(phi), e == 0)
                    if np.isnan(want[k]).any():
                        assert all(math.isnan(v) for v in got)
                        k3 = family_constants(chain)
                        assert all(math.isnan(v) for v in representative(k3, float(x[i]),
                                   float(y[i]), float(phi), e == 0))  # fmt: skip
                        continue
                    assert np.allclose(got, want[k], atol=TOL, rtol=0.0)
                    ref = preferred_q(chain, want[k], legal_representatives(chain, want[k]))
                    mine = preferred_legal_q(chain, [float(v) for v in want[k]])
                    assert mine == [float(v) for v in ref]
                    # the fused form solve_family uses: the same floats
                    fused = representative(family_constants(chain), float(x[i]), float(y[i]),
                                           float(phi), e == 0)  # fmt: skip
                    assert fused == preferred_legal_q(chain, got)


def test_solve_returns_the_scalar_family_with_legal_representatives() -> None:
    """closed_form.solve on RRR position targets: one legal, FK-exact q per legal interval."""
    rng = np.random.default_rng(22)
    chain = random_chains(rng, 0)[0]
    model = chain.build()
    x, y = targets_for(chain, rng, 100)
    fi = family_intervals(chain, x, y)
    for i in range(x.size):
        fam = closed_form.solve(model, (float(x[i]), float(y[i])))
        assert (fam.target_class == "unreachable") == (not fi.exists(i))
        for e, branch in enumerate(fam.family):
            assert same_intervals(list(branch.legal), fi.intervals(i, e))
            for q, err in zip(branch.representatives, branch.fk_errors, strict=True):
                assert np.all(q >= chain.lower - 1e-12) and np.all(q <= chain.upper + 1e-12)
                assert err <= 1e-9


@pytest.mark.parametrize("verify", [False, True])
def test_solve_family_of_a_chain_without_a_model(verify: bool) -> None:
    """A chain given without its model is solved the same as with it."""
    chain = random_chains(np.random.default_rng(23), 0)[0]
    a = closed_form.solve(chain, (1.1, 0.4), verify=verify)
    b = closed_form.solve(chain.build(), (1.1, 0.4), verify=verify)
    assert [f.legal for f in a.family] == [f.legal for f in b.family]
    for fa, fb in zip(a.family, b.family, strict=True):
        pairs = zip(fa.representatives, fb.representatives, strict=True)
        assert all(np.array_equal(p, q) for p, q in pairs)
