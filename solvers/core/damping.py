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

DAMPING_SCHEMES = ("fixed", "error", "sigma", "none")
#: Largest λ₀ and ε [m], the chains' largest length: λ₀² stays finite (``1e200 ** 2`` is an
#: OverflowError, not inf), and a damping past the chain's size leaves no step.
LENGTH_MAX = MAX_METRES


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
    low = float(np.linalg.eigvalsh(np.array(gram_entries(jac, 0.0)))[0])
    return _sigma_ramp(opt, max(0.0, low))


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
    (:math:`\det / \lambda_{max}`, no cancellation), by ``eigvalsh`` for three.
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
    else:
        low = np.linalg.eigvalsh(np.moveaxis(g, -1, 0))[:, 0]
    res: np.ndarray = _sigma_ramp(opt, np.maximum(0.0, low))
    return res
