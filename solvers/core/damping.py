r"""Damping of the differential-IK step, shared by DLS and QP IK.

The step minimises :math:`\tfrac12\|J\Delta q - e\|^2 + \tfrac12\lambda^2\|\Delta q\|^2`;
the schemes for :math:`\lambda^2` [m²]:

* ``fixed``: :math:`\lambda^2 = \lambda_0^2`;
* ``error`` (Sugihara 2011): :math:`\lambda^2 = \tfrac12\|e\|^2 + \bar w`;
* ``sigma`` (Nakamura & Hanafusa 1986): :math:`\lambda^2 = \lambda_0^2
  (1 - (\sigma_{min}/\epsilon)^2) + \bar w` when :math:`\sigma_{min} < \epsilon`,
  else :math:`\bar w`, with :math:`\sigma_{min}` the smallest singular value of :math:`J`;
* ``none``: :math:`\lambda^2 = 0`, the undamped Gauss–Newton step
  :math:`J^T (J J^T)^{-1} e` (DLS only; undefined where :math:`J` is singular, which ends
  the start with status ``non_finite``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ikcompare.models.joint import MAX_METRES
from ikcompare.solvers.core.small_linalg import dot, dot_rows, gram, gram_entries
from ikcompare.solvers.core.sym3_eigen import lowest_eigenvalue, lowest_eigenvalue_rows

DAMPING_SCHEMES = ("fixed", "error", "sigma", "none")
#: Largest λ₀ and ε [m], the chains' largest length: λ₀² stays finite (``1e200 ** 2`` is an
#: OverflowError, not inf), and a damping past the chain's size leaves no step.
LENGTH_MAX = MAX_METRES
#: How far above ε² the bound det/c₂ must lie to settle ``sigma`` on three task rows without
#: the eigenvalue (a margin over the bound's rounding; near ε² the ramp is 0 either way).
CLEAR = 1.001


@dataclass(frozen=True)
class DampingOptions:
    r"""Options of the damping term (a base of the DLS and QP options).

    Attributes:
        damping: Scheme: ``fixed``, ``error``, ``sigma`` or ``none`` (see the module).
        damping_value: :math:`\lambda_0` [m] of ``fixed`` and ``sigma``.
        damping_bias: :math:`\bar w` [m²] of ``error`` and ``sigma``.
        sigma_threshold: :math:`\epsilon` [m] of ``sigma``.
    """

    damping: str = field(default="error", metadata={"choices": DAMPING_SCHEMES})
    damping_value: float = field(default=0.05, metadata={"positive": True, "max": LENGTH_MAX})
    damping_bias: float = field(default=1e-6, metadata={"min": 0.0, "inf": False})
    sigma_threshold: float = field(default=0.05, metadata={"positive": True, "max": LENGTH_MAX})


def damping_lam2(opt: DampingOptions, e: list[float], jac: list[list[float]]) -> float:
    r""":math:`\lambda^2` of ``opt``'s scheme at task error ``e`` and Jacobian rows ``jac``.

    The arithmetic of :func:`damping_lam2_batch` on floats, bit for bit.
    """
    if opt.damping == "error":
        return 0.5 * dot(e, e) + opt.damping_bias
    if opt.damping == "fixed":
        return opt.damping_value**2
    if opt.damping == "none":
        return 0.0
    if len(jac) == 2:
        return sigma_lam2(opt, jac[0], jac[1])
    g = gram_entries(jac, 0.0)
    return sigma_lam2_3(opt, g[0][0], g[0][1], g[0][2], g[1][1], g[1][2], g[2][2])


def sigma_options(opt: object) -> DampingOptions | None:
    """``opt`` when it is a damping of scheme ``sigma`` (DLS, QP IK), else None (LM too)."""
    return opt if isinstance(opt, DampingOptions) and opt.damping == "sigma" else None


def sigma_lam2(opt: DampingOptions, u: Sequence[float], v: Sequence[float]) -> float:
    r"""``sigma``'s :math:`\lambda^2` for two task rows ``u``, ``v`` (the kernels call it too).

    With :math:`G = J J^T` (``gram_entries(jac, 0.0)``: :math:`a, b, c`),
    :math:`\sigma_{min}^2 = \det G / \lambda_{max}(G)` (no cancellation; 0 when
    :math:`\lambda_{max} \le 0`), clipped at 0.
    """
    a = dot(u, u) + 0.0
    b = dot(u, v)
    c = dot(v, v) + 0.0
    half = 0.5 * (a - c)
    top = 0.5 * (a + c) + math.sqrt(half * half + b * b)  # the largest eigenvalue
    low = (a * c - b * b) / top if top > 0.0 else 0.0
    return _sigma_ramp(opt, max(0.0, low))


def sigma_lam2_3(
    opt: DampingOptions, g00: float, g01: float, g02: float, g11: float, g12: float, g22: float
) -> float:
    r"""``sigma``'s :math:`\lambda^2` for three task rows, from :math:`G = J J^T`'s triangle.

    The upper triangle is ``gram_entries(jac, 0.0)``'s (the kernels call this too).
    :math:`\sigma_{min}^2` is :math:`G`'s smallest eigenvalue by Jacobi rotations
    (:func:`~ikcompare.solvers.core.sym3_eigen.lowest_eigenvalue`), clipped at 0, unless
    :func:`_bound_terms` shows it above :math:`\epsilon^2`, where λ² is :math:`\bar w` whatever
    its value (so most iterations rotate nothing).
    """
    det, c2 = _bound_terms(g00, g01, g02, g11, g12, g22)
    eps2 = opt.sigma_threshold * opt.sigma_threshold
    if det > CLEAR * eps2 * c2:
        return opt.damping_bias  # _sigma_ramp's value for any σ_min² ≥ ε²
    return _sigma_ramp(opt, max(0.0, lowest_eigenvalue(g00, g01, g02, g11, g12, g22)))


def _bound_terms(g00: Any, g01: Any, g02: Any, g11: Any, g12: Any, g22: Any) -> tuple[Any, Any]:
    r"""``(det G, c₂)`` of a symmetric 3 × 3 (floats or rows), c₂: its 2 × 2 principal minors.

    :math:`\det G / c_2 \le \lambda_{min}`, because :math:`c_2 = \lambda_1\lambda_2 +
    \lambda_1\lambda_3 + \lambda_2\lambda_3 \ge \lambda_1\lambda_2` for
    :math:`G \succeq 0`; so ``det > k · ε² · c₂`` (k ≥ 1) puts :math:`\lambda_{min}` above
    ε² without computing it.
    """
    c00 = g11 * g22 - g12 * g12
    det = g00 * c00 + g01 * (g02 * g12 - g01 * g22) + g02 * (g01 * g12 - g02 * g11)
    return det, c00 + (g00 * g22 - g02 * g02) + (g00 * g11 - g01 * g01)


def _sigma_ramp(opt: DampingOptions, sigma2: Any) -> Any:
    r"""``sigma``'s :math:`\lambda^2` from :math:`\sigma_{min}^2` (a float or a row)."""
    eps2 = opt.sigma_threshold * opt.sigma_threshold
    ramp = opt.damping_value**2 * (1.0 - sigma2 / eps2) + opt.damping_bias
    if isinstance(sigma2, float):
        return opt.damping_bias if sigma2 >= eps2 else ramp
    return np.where(sigma2 >= eps2, opt.damping_bias, ramp)


def damping_lam2_batch(opt: DampingOptions, e: np.ndarray, jac: np.ndarray) -> np.ndarray:
    r"""(M,) :math:`\lambda^2` of :func:`damping_lam2` for ``e`` (r, M) and ``jac`` (r, n, M).

    ``sigma``: :math:`\sigma_{min}^2` of :math:`J J^T` in closed form for two task rows
    (:math:`\det / \lambda_{max}`, no cancellation), by Jacobi rotations for three
    (:mod:`~ikcompare.solvers.core.sym3_eigen`): the float functions' bits.
    """
    if opt.damping == "error":
        out: np.ndarray = 0.5 * dot_rows(e, e) + opt.damping_bias
        return out
    if opt.damping == "fixed":
        return np.full(e.shape[1], opt.damping_value**2)
    if opt.damping == "none":
        return np.zeros(e.shape[1])
    g = gram(jac)
    if g.shape[0] == 2:
        a, b, c = g[0, 0], g[0, 1], g[1, 1]
        half = 0.5 * (a - c)
        top = 0.5 * (a + c) + np.sqrt(half * half + b * b)
        with np.errstate(all="ignore"):
            low = np.where(top > 0.0, (a * c - b * b) / top, 0.0)
    else:  # sigma_lam2_3 on rows: the bound, then Jacobi on the rows it leaves open
        entries = (g[0, 0], g[0, 1], g[0, 2], g[1, 1], g[1, 2], g[2, 2])
        det, c2 = _bound_terms(*entries)
        eps2 = opt.sigma_threshold * opt.sigma_threshold
        low = np.full(g.shape[2], np.inf)  # inf: above ε², λ² = w̄ as the float path's
        need = ~(det > CLEAR * eps2 * c2)
        if need.any():
            low[need] = lowest_eigenvalue_rows(*(x[need] for x in entries))
    res: np.ndarray = _sigma_ramp(opt, np.maximum(0.0, low))
    return res
