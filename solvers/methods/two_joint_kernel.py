r"""The per-target DLS and LM loop of a two-joint revolute chain, written out in plain floats.

The same algorithm, options and statuses as :func:`ik_loop.run` with
:class:`DLSMethod` or :class:`LMMethod` and the planar kinematics, for the case
that dominates single solves: two revolute joints, a position target, DLS with
``error``, ``fixed`` or ``none`` damping (so ``gn``) and no secondary objective, or LM
with any rule; no trace and no time limit. LM keeps a step only if it reduces the error and
adapts its multiplier :math:`\mu` (:mod:`lm_method`).
With :math:`\theta_1 = s_1 q_1 + o_1`, :math:`\theta_{12} = \theta_1 + s_2 q_2 + o_2`:

.. math::

    p = l_1 u(\theta_1) + l_2 u(\theta_{12}), \quad
    J = \begin{bmatrix} -s_1 p_y & -s_2 l_2 \sin\theta_{12} \\
                         s_1 p_x &  s_2 l_2 \cos\theta_{12} \end{bmatrix}, \quad
    \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e .

Nothing is allocated per iteration and no call leaves the function but
``cos``, ``sin`` and ``sqrt``: a solve takes a few microseconds per iteration.
Tests check it against the general loop, configuration by configuration.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from ikcompare.models.arrays import TWO_PI
from ikcompare.solvers.core.result import (
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    STALLED,
    IKResult,
)
from ikcompare.solvers.core.stop_rule import VANISH
from ikcompare.solvers.methods.kernel_starts import Q, make_solve

if TYPE_CHECKING:
    from ikcompare.solvers.core.kinematics import PlanarKinematics
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import JointBox
    from ikcompare.solvers.methods.dls import DLSOptions
    from ikcompare.solvers.methods.lm import LMOptions


def covers(
    kin: PlanarKinematics, opt: object, loop: LoopOptions, joints: int, dampings: tuple[str, ...]
) -> bool:
    """Whether a written-out kernel of ``joints`` revolute joints implements this configuration.

    DLS with a damping of ``dampings`` and no secondary objective, or LM with any rule; on
    the planar kinematics, with no trace and no time limit (the rest: the general loop).
    """
    from ikcompare.solvers.methods.dls import DLSOptions
    from ikcompare.solvers.methods.lm import LMOptions

    if isinstance(opt, DLSOptions):
        method_ok = opt.damping in dampings and opt.secondary == "none"
    else:
        method_ok = isinstance(opt, LMOptions)
    return (
        method_ok
        and kin.n == joints
        and all(kin.revolute)
        and not loop.trace
        and loop.time_limit_ms == 0.0
        and loop.kinematics == "planar"
    )


def applies(kin: PlanarKinematics, opt: object, loop: LoopOptions) -> bool:
    """Whether this kernel implements the configuration exactly (DLS: three dampings)."""
    return covers(kin, opt, loop, 2, ("error", "fixed", "none"))


def make_kernel(
    kin: PlanarKinematics,
    limits: JointBox,
    opt: DLSOptions | LMOptions,
    loop: LoopOptions,
    name: str,
) -> Callable[[float, float, float, float], IKResult]:
    """``solve(x, y, q1, q2) -> IKResult`` for this chain and configuration."""
    one = _start_function(kin, limits, opt, loop)

    def start(t: Sequence[float], q: tuple[float, ...], cap: int) -> tuple[Q, str, float, int]:
        a, b, status, err, its = one(t[0], t[1], q[0], q[1], cap)
        return (a, b), status, err, its

    solve = make_solve(start, _clipper(limits), limits, opt.limits == "project", loop, name)
    return lambda x, y, a, b: solve((x, y), (a, b))


def _clipper(limits: JointBox) -> Callable[[float, float], tuple[float, float]]:
    """The loop's projection onto the joint box (full-circle joints wrapped), in plain floats."""
    lo1, lo2 = float(limits.lower[0]), float(limits.lower[1])
    hi1, hi2 = float(limits.upper[0]), float(limits.upper[1])
    c1w, c2w = bool(limits.circle[0]), bool(limits.circle[1])

    def clip(a: float, b: float) -> tuple[float, float]:
        if c1w:
            a = lo1 + (a - lo1) % TWO_PI
        else:
            a = lo1 if a < lo1 else hi1 if a > hi1 else a
        if c2w:
            b = lo2 + (b - lo2) % TWO_PI
        else:
            b = lo2 if b < lo2 else hi2 if b > hi2 else b
        return a, b

    return clip


def damping_rule(
    opt: DLSOptions | LMOptions,
) -> tuple[bool, bool, float, float, tuple[float, ...]]:
    """``(lm, fixed, bias [m²], λ₀² [m²], (μ₀, μ_up, μ_down, μ_min))`` of the options.

    ``fixed``: λ² (before LM's μ) is the constant λ₀², else ½‖e‖² + bias; the undamped
    step (DLS ``none``) is the constant 0.
    """
    from ikcompare.solvers.methods.lm import LMOptions

    if isinstance(opt, LMOptions):
        rule = opt.rule
        mu = (opt.mu_init, opt.mu_up, opt.mu_down, opt.mu_min)
        bias = opt.damping_bias if rule == "sugihara" else 0.0
        return True, rule == "levenberg", bias, opt.damping_value**2, mu
    lam0 = 0.0 if opt.damping == "none" else opt.damping_value**2
    return False, opt.damping in ("fixed", "none"), opt.damping_bias, lam0, (1.0,) * 4


#: ``start(x, y, q1, q2, cap) -> (q1, q2, status, error, iterations)``.
Start = Callable[[float, float, float, float, int], tuple[float, float, str, float, int]]


def _start_function(
    kin: PlanarKinematics, limits: JointBox, opt: DLSOptions | LMOptions, loop: LoopOptions
) -> Start:
    """``start(x, y, q1, q2, cap) -> (q1, q2, status, error, iterations)``: one start."""
    (l1, l2), (s1, s2), (o1, o2) = (kin.lengths.tolist(), kin.signs.tolist(), kin.offsets.tolist())
    limited, clip = opt.limits == "project", _clipper(limits)
    lm, fixed, bias, lam_fixed, (mu_init, mu_up, mu_down, mu_min) = damping_rule(opt)
    tol, window, ratio, step_max = loop.tol, loop.stall_window, loop.stall_ratio, loop.step_max
    keep = 1.0 - ratio  # inlined stop_rule.stalled: no call in the hot loop, the same bits
    bounded = math.isfinite(step_max)
    cos, sin, sqrt, isfinite = math.cos, math.sin, math.sqrt, math.isfinite

    def start(
        tx: float, ty: float, a: float, b: float, cap: int
    ) -> tuple[float, float, str, float, int]:
        hist: list[float] = []
        mu = mu_init
        t1 = s1 * a + o1
        t12 = t1 + (s2 * b + o2)  # the planar kinematics' sum, in its order
        c1, n1 = cos(t1), sin(t1)
        px = l1 * c1 + l2 * cos(t12)
        py = l1 * n1 + l2 * sin(t12)
        ex, ey = tx - px, ty - py
        err = sqrt(ex * ex + ey * ey)
        it = 0
        while True:
            if not isfinite(err):
                return a, b, NON_FINITE, err, it
            if err <= tol:
                return a, b, CONVERGED, err, it
            if it == cap:
                return a, b, MAX_ITERATIONS, err, it
            hist.append(err)
            if window and it >= window and err > keep * hist[it - window]:  # stop_rule.stalled
                return a, b, STALLED, err, it
            # Jacobian rows as the planar kinematics computes them (axis of joint 2 at l1 u(θ1))
            j00, j01 = -s1 * py, -s2 * (py - l1 * n1)
            j10, j11 = s1 * px, s2 * (px - l1 * c1)
            lam2 = lam_fixed if fixed else 0.5 * (ex * ex + ey * ey) + bias
            if lm:
                lam2 = mu * lam2
            a00 = j00 * j00 + j01 * j01 + lam2
            a11 = j10 * j10 + j11 * j11 + lam2
            a01 = j00 * j10 + j01 * j11
            det = a00 * a11 - a01 * a01
            if det == 0.0:  # singular and undamped (LM, Chan's rule): no step
                return a, b, NON_FINITE, err, it
            w0 = (a11 * ex - a01 * ey) / det
            w1 = (a00 * ey - a01 * ex) / det
            d0 = j00 * w0 + j10 * w1
            d1 = j01 * w0 + j11 * w1
            norm = sqrt(d0 * d0 + d1 * d1)
            if not isfinite(norm):
                return a, b, NON_FINITE, err, it
            if norm <= VANISH:
                return a, b, STALLED, err, it
            if bounded and norm > step_max:
                k = step_max / norm
                na, nb = a + k * d0, b + k * d1
            else:
                na, nb = a + d0, b + d1
            if limited:
                na, nb = clip(na, nb)
            u1 = s1 * na + o1
            u12 = u1 + (s2 * nb + o2)
            k1, m1 = cos(u1), sin(u1)
            qx = l1 * k1 + l2 * cos(u12)
            qy = l1 * m1 + l2 * sin(u12)
            fx, fy = tx - qx, ty - qy
            err_new = sqrt(fx * fx + fy * fy)
            if not lm or err_new < err:
                if lm:
                    mu = max(mu * mu_down, mu_min)
                a, b, c1, n1, px, py, ex, ey, err = na, nb, k1, m1, qx, qy, fx, fy, err_new
            else:
                mu *= mu_up
            it += 1

    return start
