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
from dataclasses import dataclass, field

import numpy as np

DAMPING_SCHEMES = ("fixed", "error", "sigma", "none")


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
    damping_value: float = field(default=0.05, metadata={"positive": True, "inf": False})
    damping_bias: float = field(default=1e-6, metadata={"min": 0.0, "inf": False})
    sigma_threshold: float = field(default=0.05, metadata={"positive": True, "inf": False})


def damping_lam2(opt: DampingOptions, e: list[float], jac: list[list[float]]) -> float:
    r""":math:`\lambda^2` of ``opt``'s scheme at task error ``e`` and Jacobian rows ``jac``."""
    if opt.damping == "error":
        return 0.5 * sum(v * v for v in e) + opt.damping_bias
    if opt.damping == "fixed":
        return opt.damping_value**2
    if opt.damping == "none":
        return 0.0
    j = np.array(jac)
    sigma_min = math.sqrt(max(0.0, float(np.linalg.eigvalsh(j @ j.T)[0])))
    eps = opt.sigma_threshold
    if sigma_min >= eps:
        return opt.damping_bias
    return opt.damping_value**2 * (1.0 - (sigma_min / eps) ** 2) + opt.damping_bias


def damping_lam2_batch(opt: DampingOptions, e: np.ndarray, jac: np.ndarray) -> np.ndarray:
    r"""(M,) :math:`\lambda^2` of :func:`damping_lam2` for ``e`` (r, M) and ``jac`` (r, n, M)."""
    if opt.damping == "error":
        out: np.ndarray = 0.5 * np.einsum("rm,rm->m", e, e) + opt.damping_bias
        return out
    if opt.damping == "fixed":
        return np.full(e.shape[1], opt.damping_value**2)
    if opt.damping == "none":
        return np.zeros(e.shape[1])
    gram = np.einsum("ikm,jkm->mij", jac, jac)
    sigma_min = np.sqrt(np.maximum(0.0, np.linalg.eigvalsh(gram)[:, 0]))
    eps = opt.sigma_threshold
    ramp = opt.damping_value**2 * (1.0 - (sigma_min / eps) ** 2) + opt.damping_bias
    return np.where(sigma_min >= eps, opt.damping_bias, ramp)
