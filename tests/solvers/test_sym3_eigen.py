"""The 3 × 3 symmetric smallest eigenvalue (Jacobi): LAPACK's to rounding, floats = rows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.solvers.core.sym3_eigen import lowest_eigenvalue, lowest_eigenvalue_rows


def _matrices(n: int, seed: int) -> np.ndarray:
    """(n, 3, 3) Gram matrices J Jᵀ of :func:`_jacobians`."""
    jac = _jacobians(n, seed)
    return jac @ np.swapaxes(jac, 1, 2)


def _jacobians(n: int, seed: int) -> np.ndarray:
    """(n, 3, 3) Jacobians whose Gram matrix is hard for an eigenvalue: random, near rank 2,
    two close tiny singular values, and RRR pose Jacobians (the angle row all ones)."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, 3, 3))
    for i in range(n):
        jac = rng.standard_normal((3, 3))
        kind = i % 4
        if kind == 1:  # near rank 2: the third row almost a combination of the others
            mix = rng.uniform(-2, 2, 2)
            jac[2] = mix[0] * jac[0] + mix[1] * jac[1] + 10 ** rng.uniform(-12, -3) * jac[2]
        elif kind == 2:  # singular values 1, d, d (1 + tiny): two close tiny eigenvalues
            u, _, vt = np.linalg.svd(jac)
            d = 10 ** rng.uniform(-6, -1)
            jac = u @ np.diag([1.0, d, d * (1 + 10 ** rng.uniform(-8, -1))]) @ vt
        elif kind == 3:  # an RRR arm's pose Jacobian
            q, lengths = rng.uniform(-3, 3, 3), rng.uniform(0.2, 1.2, 3)
            cum = np.cumsum(q)
            px, py = np.cumsum(lengths * np.cos(cum)), np.cumsum(lengths * np.sin(cum))
            ax, ay = np.r_[0.0, px[:-1]], np.r_[0.0, py[:-1]]
            jac = np.vstack([-(py[-1] - ay), px[-1] - ax, np.ones(3)])
        out[i] = jac
    return out


def _upper(g: np.ndarray) -> tuple[np.ndarray, ...]:
    return g[..., 0, 0], g[..., 0, 1], g[..., 0, 2], g[..., 1, 1], g[..., 1, 2], g[..., 2, 2]


def _each(g: np.ndarray) -> np.ndarray:
    """:func:`lowest_eigenvalue` of each matrix of ``g``, on Python floats."""
    return np.array([lowest_eigenvalue(*(float(v) for v in m[np.triu_indices(3)])) for m in g])


def test_the_lowest_eigenvalue_is_lapacks_to_rounding() -> None:
    g = _matrices(4000, seed=0)
    ref = np.linalg.eigvalsh(g)[:, 0]
    got = _each(g)
    scale = 1.0 + np.trace(g, axis1=1, axis2=2)
    assert np.all(np.abs(got - ref) <= 1e-15 * scale)


def test_rows_give_the_floats_bits_at_any_width() -> None:
    """Rows that reach their fixed point early keep it while the others sweep on."""
    g = _matrices(600, seed=1)
    floats = _each(g)
    for width in (1, 7, 600):
        rows = np.concatenate(
            [lowest_eigenvalue_rows(*_upper(g[i : i + width])) for i in range(0, 600, width)]
        )
        assert np.array_equal(rows, floats)


@pytest.mark.parametrize(
    ("entries", "expected"),
    [
        ((2.0, 0.0, 0.0, 3.0, 0.0, 1.0), 1.0),  # diagonal: no rotation
        ((1.0, 0.0, 0.0, 1.0, 0.0, 1.0), 1.0),  # a multiple of I
        ((1.0, 1.0, 1.0, 1.0, 1.0, 1.0), 0.0),  # rank 1: two zero eigenvalues
        ((4.0, 2.0, 0.0, 1.0, 0.0, 9.0), 0.0),  # singular 2 × 2 block
        ((1e300, 1e-300, 0.0, 1.0, 0.0, 2.0), 1.0),  # a negligible coupling, no overflow
    ],
)
def test_edge_matrices(entries: tuple[float, ...], expected: float) -> None:
    got = lowest_eigenvalue(*entries)
    assert math.isclose(got, expected, abs_tol=1e-15), got
    assert lowest_eigenvalue_rows(*(np.array([v]) for v in entries))[0] == got


@pytest.mark.parametrize("threshold", [1e-6, 0.05, 0.3, 1.0, 3.0])
def test_sigma_settled_by_the_bound_is_the_eigenvalues_lambda(threshold: float) -> None:
    """``sigma_lam2_3`` skips the rotations where det/c₂ already puts σ_min² above ε²: its
    λ² is the one the eigenvalue gives, for thresholds below, among and above the spectra;
    and the batched λ² equals it row by row."""
    from ikcompare.solvers.core import damping
    from ikcompare.solvers.methods.dls import DLSOptions

    opt = DLSOptions(damping="sigma", sigma_threshold=threshold, damping_value=0.2)
    g = _matrices(2000, seed=2)
    got = np.array(
        [damping.sigma_lam2_3(opt, *(float(v) for v in m[np.triu_indices(3)])) for m in g]
    )
    full = np.array([damping._sigma_ramp(opt, max(0.0, x)) for x in _each(g).tolist()])
    assert np.array_equal(got, full)
    jac = _jacobians(2000, seed=2).transpose(1, 2, 0)  # (r, n, M), G from it as the loops do
    rows = damping.damping_lam2_batch(opt, np.zeros((3, len(g))), jac)
    singles = [damping.damping_lam2(opt, [0.0] * 3, jac[:, :, i].tolist()) for i in range(len(g))]
    assert np.array_equal(rows, np.array(singles))
