"""The OSQP backend's written-out two- and three-variable paths against its general one."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pytest

from ikcompare.solvers.qp.osqp_backend import OsqpBackend, _values, _values2, _values3
from ikcompare.solvers.qp.problem import QPStep

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e40, -1e40, 1e200, -1e200, math.inf,
           -math.inf, math.nan]  # fmt: skip


def _qp(rng: np.random.Generator, n: int, special: float | None = None) -> QPStep:
    """A random convex box QP (lb ≤ 0 ≤ ub), with one ``special`` value in c, lb or ub."""
    a = rng.normal(size=(n, n))
    P = (a @ a.T + 0.1 * np.eye(n)).tolist()
    c = rng.normal(size=n).tolist()
    lb = (-rng.random(n)).tolist()
    ub = rng.random(n).tolist()
    if special is not None:
        vec = [c, lb, ub][int(rng.integers(3))]
        vec[int(rng.integers(n))] = special
    return QPStep(P, c, lb, ub)


def _bits(values: Sequence[float]) -> list[tuple[float, float]]:
    """Each value with its sign (NaN as a value of its own): equal lists are equal bits."""
    return [(0.0, 2.0) if math.isnan(v) else (v, math.copysign(1.0, v)) for v in values]


@pytest.mark.parametrize(("n", "written"), [(2, _values2), (3, _values3)])
def test_the_written_out_buffer_values_are_the_general_ones_bit_for_bit(
    n: int, written: Callable[[QPStep, float], Sequence[float]]
) -> None:
    """c, lb, ub scaled and cut at ±1e30 and P's triangle: signed zeros, ±inf, NaN,
    values beyond OSQP's infinity, for scales near 1 and far from it."""
    rng = np.random.default_rng(11)
    for k in range(3000):
        qp = _qp(rng, n, SPECIAL[k % len(SPECIAL)])
        for inv in (1.0, 0.37, 1e-250, 3e250):
            assert _bits(written(qp, inv)) == _bits(_values(qp, inv))


@pytest.mark.parametrize("n", [2, 3, 4])
def test_the_backend_solves_a_box_qp_and_refuses_a_non_finite_one(n: int) -> None:
    """Its answer satisfies the QP's optimality conditions (projected gradient 0) to OSQP's
    tolerance; a NaN bound gives no answer; a zero gradient gives the zero step."""
    rng = np.random.default_rng(5)
    backend = OsqpBackend()
    for _ in range(200):
        qp = _qp(rng, n)
        x = backend.solve(qp)
        assert x is not None
        P, c, lb, ub = qp.arrays()
        grad = P @ np.array(x) + c
        xs = np.array(x)
        assert np.all(xs >= lb - 1e-7) and np.all(xs <= ub + 1e-7)
        projected = np.clip(xs - grad, lb, ub) - xs
        assert np.max(np.abs(projected)) < 1e-6 * max(1.0, float(np.linalg.norm(c)))
    nan = _qp(rng, n)._replace(lb=[math.nan] * n)
    assert backend.solve(nan) is None
    zero = _qp(rng, n)._replace(c=[0.0] * n)
    assert backend.solve(zero) == [0.0] * n
