r"""The per-target DLS, LM and QP loop of a two-joint chain (RR or RP), in plain floats.

The same algorithm, options and statuses as :func:`ik_loop.run` with
:class:`DLSMethod` or :class:`LMMethod` and the planar kinematics, for the case
that dominates single solves: two revolute joints, or a revolute and a prismatic joint
(the RP arm), a position target, DLS with ``error``, ``fixed``, ``sigma`` or ``none``
damping (so ``gn``) and any secondary objective (none moves a task that is not
redundant: ``dls_midrange`` here is ``dls``), LM with any rule, or QP IK with the exact
box QP (:class:`QPMethod`: the damped step when it respects every bound, else
``build_qp``'s box QP solved by ``solve_box_qp2``);
no trace and no time limit; DLS and LM with any limit treatment (``project``, ``clamp``:
the clamping loop written out, :func:`_clamp_step_function`, or ``ignore``). LM keeps a
step only if it reduces the error and adapts its multiplier :math:`\mu` (:mod:`lm_method`).
With :math:`\theta_1 = s_1 q_1 + o_1`, :math:`\theta_{12} = \theta_1 + s_2 q_2 + o_2`:

.. math::

    p = l_1 u(\theta_1) + l_2 u(\theta_{12}), \quad
    J = \begin{bmatrix} -s_1 p_y & -s_2 l_2 \sin\theta_{12} \\
                         s_1 p_x &  s_2 l_2 \cos\theta_{12} \end{bmatrix}, \quad
    \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e ;

on the RP arm :math:`p = l_1 u(\theta_1) + (l_2 + q_2)\,u(\theta_1)` and the second
column of :math:`J` is the slide direction :math:`u(\theta_1)` [m/m]. The RP branches
cost an RR solve 1–2 % (latency p50 ratio to ``ik_LM`` on ``rr_limited``, 0.75–0.76 →
0.76–0.77, old and new alternating); they took one RP solve from the general loop's
53 µs to 9 µs.

Nothing is allocated per iteration and no call leaves the function but
``cos``, ``sin`` and ``sqrt``: a solve takes a few microseconds per iteration.
Tests check it against the general loop, configuration by configuration.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

from ikcompare.models.arrays import TWO_PI
from ikcompare.solvers.core.damping import sigma_lam2, sigma_options
from ikcompare.solvers.core.result import (
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    QP_FAILED,
    STALLED,
)
from ikcompare.solvers.core.stop_rule import VANISH
from ikcompare.solvers.methods.kernel_starts import At, Kernel, Q, make_solve, resumed

if TYPE_CHECKING:
    from ikcompare.solvers.core.damping import DampingOptions
    from ikcompare.solvers.core.kinematics import PlanarKinematics
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import JointBox
    from ikcompare.solvers.methods.dls import DLSOptions
    from ikcompare.solvers.methods.lm import LMOptions
    from ikcompare.solvers.qp.backend import QPBackend


def covers(
    kin: PlanarKinematics, opt: object, loop: LoopOptions, joints: int, dampings: tuple[str, ...]
) -> bool:
    """Whether a written-out kernel of ``joints`` joints implements this configuration.

    Revolute joints, or (two joints) a revolute then a prismatic one.

    DLS with a damping of ``dampings``, or LM with any rule; on the planar kinematics, with
    no trace and no time limit (the rest: the general loop). A DLS null-space objective
    acts on redundant targets only (``DLSMethod.step``): two joints have none, and which
    target kinds a three-joint kernel takes with one is
    :func:`three_joint_kernel.target_sizes`'.
    """
    from ikcompare.solvers.methods.dls import DLSOptions
    from ikcompare.solvers.methods.lm import LMOptions

    if isinstance(opt, DLSOptions):
        method_ok = opt.damping in dampings
    else:
        method_ok = isinstance(opt, LMOptions)
    return (
        method_ok
        and kin.n == joints
        and (all(kin.revolute) or (joints == 2 and tuple(kin.revolute) == (True, False)))
        and not loop.trace
        and loop.time_limit_ms == 0.0
        and loop.kinematics == "planar"
    )


def applies(kin: PlanarKinematics, opt: object, loop: LoopOptions, joints: int = 2) -> bool:
    """Whether a kernel of ``joints`` joints implements the configuration exactly.

    DLS (any damping) and LM as :func:`covers` says, and QP IK with ``error``, ``fixed`` or
    ``sigma`` damping at the solver's own settings (on three joints, both target kinds:
    :func:`three_joint_kernel.target_sizes`): the exact box QP written out,
    any other backend called on ``build_qp``'s QP (the solver's backend object, so its warm
    state is the one the general loop would leave).
    """
    from ikcompare.solvers.methods.dls import DLSOptions
    from ikcompare.solvers.methods.qp import QPOptions

    if isinstance(opt, QPOptions):
        own = not opt.defaults and opt.damping in ("error", "fixed", "sigma")
        return own and covers(kin, DLSOptions(), loop, joints, ("error",))
    return covers(kin, opt, loop, joints, ("error", "fixed", "none", "sigma"))


def make_kernel(
    kin: PlanarKinematics,
    limits: JointBox,
    opt: DLSOptions | LMOptions,
    loop: LoopOptions,
    name: str,
    backend: QPBackend | None = None,
) -> Kernel:
    """The kernel of this chain and configuration: ``solve((x, y), (q1, q2)) -> IKResult``.

    Floats in (the target's too: the loop takes them as they are); the entry points:
    :func:`~ikcompare.solvers.methods.kernel_starts.make_solve`'s.

    ``backend``: a QP method's backend object (None or the exact one: the written-out box QP).
    """
    backend = external_backend(backend)
    start = _start_function(kin, limits, opt, loop, backend)
    limited = getattr(opt, "limits", "project") != "ignore"
    name_of = backend_name(opt, backend)
    return make_solve(
        start, _clipper(limits), limits, limited, loop, name, name_of, kin.fk_jacobian_lists
    )


def external_backend(backend: QPBackend | None) -> QPBackend | None:
    """``backend`` unless it is the exact one (which the kernels write out): None then."""
    from ikcompare.solvers.qp.exact_backend import ExactBackend

    return None if backend is None or isinstance(backend, ExactBackend) else backend


def backend_name(opt: object, backend: QPBackend | None = None) -> str:
    """A QP method's backend name as the general loop records it (``""``: DLS or LM)."""
    from ikcompare.solvers.methods.qp import QPOptions
    from ikcompare.solvers.qp.exact_backend import ExactBackend

    if not isinstance(opt, QPOptions):
        return ""
    return backend.name if backend is not None else ExactBackend.name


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


cos, sin, sqrt, isfinite = math.cos, math.sin, math.sqrt, math.isfinite


def _qp_step_function(
    limits: JointBox, opt: object, step_max: float, backend: QPBackend | None = None
) -> Any:
    """QP IK's box QP step (``QPMethod.step`` past its shortcut), or None for DLS and LM.

    The box QP of ``build_qp``, in its arithmetic, solved by ``solve_box_qp2`` or by
    ``backend`` (an external one) (None: it failed). The loop takes the shortcut itself
    (the damped step, when it respects every bound) and calls this only when it fails.
    """
    from ikcompare.solvers.methods.qp import QPOptions
    from ikcompare.solvers.qp.box_qp2 import solve_box_qp2
    from ikcompare.solvers.qp.problem import QPStep

    if not isinstance(opt, QPOptions):
        return None
    shortcut = opt.shortcut
    (lo1, lo2), (hi1, hi2), (w1, w2) = limits.lo, limits.hi, limits.circ

    def step(
        a: float, b: float, j00: float, j01: float, j10: float, j11: float, ex: float,
        ey: float, lam2: float,
    ) -> tuple[float, float] | None:  # fmt: skip
        p01 = j00 * j01 + j10 * j11  # the columns' dots, as build_qp sums them
        p00, p11 = j00 * j00 + j10 * j10 + lam2, j01 * j01 + j11 * j11 + lam2
        c = (-(j00 * ex + j10 * ey), -(j01 * ex + j11 * ey))
        lb = (
            -step_max if w1 else max(lo1 - a, -step_max),
            -step_max if w2 else max(lo2 - b, -step_max),
        )
        ub = (
            step_max if w1 else min(hi1 - a, step_max),
            step_max if w2 else min(hi2 - b, step_max),
        )
        if backend is not None:  # as the general loop: a non-finite step ends it non_finite
            got = backend.solve(QPStep([[p00, p01], [p01, p11]], list(c), list(lb), list(ub)))
            return None if got is None else (got[0], got[1])
        x = solve_box_qp2(p00, p01, p11, c, lb, ub, shortcut)
        if x is None or not (isfinite(x[0]) and isfinite(x[1])):
            return None
        return x

    return step


def _clamp_step_function(limits: JointBox, opt: object) -> Any:
    """The clamping loop's step (``limits = clamp``), or None for any other configuration.

    The loop calls it where it would call QP IK's step (the damped step leaves the box,
    is longer than ``step_max``, or is singular). It is
    :func:`~ikcompare.solvers.core.clamping.clamp_step` of :func:`dls_step` written out on
    two joints, in the same arithmetic: it returns the damped step itself when no joint is
    clamped (NaN when it is singular), so a kernel solve and a general one give the same
    bits.
    """
    if getattr(opt, "limits", "") != "clamp":
        return None
    (lo1, lo2), (hi1, hi2), (w1, w2) = limits.lo, limits.hi, limits.circ
    nan = math.nan

    def step(
        a: float, b: float, j00: float, j01: float, j10: float, j11: float, ex: float,
        ey: float, lam2: float,
    ) -> tuple[float, float]:  # fmt: skip
        k0 = k1 = None  # the clamped joints' moves to their limits
        while True:
            # dls_step's two-row arithmetic (the loop's damped step on the first pass)
            a00 = j00 * j00 + j01 * j01 + lam2
            a11 = j10 * j10 + j11 * j11 + lam2
            a01 = j00 * j10 + j01 * j11
            det = a00 * a11 - a01 * a01
            if det == 0.0:
                d0 = d1 = nan
            else:
                r0, r1 = (a11 * ex - a01 * ey) / det, (a00 * ey - a01 * ex) / det
                d0, d1 = j00 * r0 + j10 * r1, j01 * r0 + j11 * r1
            moved = False
            if k0 is None and not w1 and ((x := a + d0) < lo1 or x > hi1):
                k0 = (lo1 if x < lo1 else hi1) - a
                ex, ey, j00, j10, moved = ex - j00 * k0, ey - j10 * k0, 0.0, 0.0, True
            if k1 is None and not w2 and ((x := b + d1) < lo2 or x > hi2):
                k1 = (lo2 if x < lo2 else hi2) - b
                ex, ey, j01, j11, moved = ex - j01 * k1, ey - j11 * k1, 0.0, 0.0, True
            if not moved or (k0 is not None and k1 is not None):
                return (d0 if k0 is None else k0), (d1 if k1 is None else k1)

    return step


#: ``start(target, q, cap, at) -> ((q1, q2), status, error, iterations)``: one start.
Start = Callable[[Sequence[float], Sequence[float], int, At | None], tuple[Q, str, float, int]]


class _Config(NamedTuple):
    """What one start needs of the chain, the method and the loop, in plain floats.

    A tuple, so that a start takes it apart into locals in one step.
    """

    l1: float
    l2: float
    s1: float
    s2: float
    o1: float
    o2: float
    limited: bool  # the iterate projected onto the box (full-circle joints wrapped)
    lm: bool
    fixed: bool  # λ² (before LM's μ) is lam_fixed; else ½‖e‖² + bias
    bias: float
    lam_fixed: float
    mu: tuple[float, ...]  # (μ₀, μ_up, μ_down, μ_min)
    sig: DampingOptions | None  # sigma damping's options (None: the rule above)
    tol: float
    window: int
    keep: float  # 1 − stall_ratio
    step_max: float
    qp: Any  # QP IK's step past its shortcut, or the clamping loop (None: neither)
    damped: bool  # the damped step is computed (DLS, LM, QP's shortcut)
    lo1: float
    lo2: float
    hi1: float
    hi2: float
    w1: bool  # joint 1 wrapped (full circle)
    w2: bool
    rp: bool = False  # joint 2 is prismatic (the RP arm): its reach is l2 + q2


def _start_function(
    kin: PlanarKinematics,
    limits: JointBox,
    opt: DLSOptions | LMOptions,
    loop: LoopOptions,
    backend: QPBackend | None = None,
) -> Start:
    """One start of the loop (:func:`_start`) on this chain and configuration."""
    (l1, l2), (s1, s2), (o1, o2) = (kin.lengths.tolist(), kin.signs.tolist(), kin.offsets.tolist())
    lm, fixed, bias, lam_fixed, mu = damping_rule(opt)
    step_max = loop.step_max
    clamp = _clamp_step_function(limits, opt)
    qp = _qp_step_function(limits, opt, step_max, backend) or clamp  # None: neither
    (lo1, lo2), (hi1, hi2), (w1, w2) = limits.lo, limits.hi, limits.circ
    cfg = _Config(
        l1, l2, s1, s2, o1, o2,
        getattr(opt, "limits", "project") != "ignore",
        lm, fixed, bias, lam_fixed, mu,
        sigma_options(opt),
        loop.tol, loop.stall_window, 1.0 - loop.stall_ratio, step_max,
        qp,
        qp is None or clamp is not None or bool(getattr(opt, "shortcut", False)),
        lo1, lo2, hi1, hi2, bool(w1), bool(w2), not kin.revolute[1],
    )  # fmt: skip
    return functools.partial(_start, cfg)


def _start(
    cfg: _Config, t: Sequence[float], q: Sequence[float], cap: int, at: At | None = None
) -> tuple[Q, str, float, int]:
    r"""One start from ``q`` to ``t`` (≤ ``cap`` steps), the general loop's bits.

    The damped step :math:`J^T (J J^T + \lambda^2 I)^{-1} e` and the projection are written
    into the loop: at a microsecond per iteration, a call each was a fifth of it.
    """
    (l1, l2, s1, s2, o1, o2, limited, lm, fixed, bias, lam_fixed, (mu, mu_up, mu_down, mu_min),
     sig, tol, window, keep, step_max, qp, damped, lo1, lo2, hi1, hi2, w1, w2, rp,
     ) = cfg  # fmt: skip
    tx, ty, a, b = t[0], t[1], q[0], q[1]
    it, hist, mu = (0, [], mu) if at is None else resumed(at, mu)  # ``at``: where it was
    t1 = s1 * a + o1
    t12 = t1 if rp else t1 + (s2 * b + o2)  # the kinematics' sum (a prismatic joint turns none)
    c1, n1 = cos(t1), sin(t1)
    r2 = l2 + b if rp else l2  # joint 2's reach
    px, py = l1 * c1 + r2 * cos(t12), l1 * n1 + r2 * sin(t12)
    ex, ey = tx - px, ty - py
    err = sqrt(ex * ex + ey * ey)
    d0 = d1 = 0.0
    while True:
        if not isfinite(err) or err <= tol or it == cap:  # stop_rule.error_status
            code = MAX_ITERATIONS if err > tol else CONVERGED
            return (a, b), code if isfinite(err) else NON_FINITE, err, it
        hist.append(err)
        if window and it >= window and err > keep * hist[it - window]:  # stop_rule.stalled
            return (a, b), STALLED, err, it
        # the kinematics' Jacobian rows (joint 2: axis at l1 u(θ1), or a slide along u(θ1))
        j00, j10 = -s1 * py, s1 * px
        j01, j11 = (c1, n1) if rp else (-s2 * (py - l1 * n1), s2 * (px - l1 * c1))
        lam2 = lam_fixed if fixed else 0.5 * (ex * ex + ey * ey) + bias
        if lm:
            lam2 = mu * lam2
        elif sig is not None:
            lam2 = sigma_lam2(sig, (j00, j01), (j10, j11))
        stepped = False  # the damped step, unless singular (det = 0)
        if damped:
            a00 = j00 * j00 + j01 * j01 + lam2
            a11 = j10 * j10 + j11 * j11 + lam2
            a01 = j00 * j10 + j01 * j11
            det = a00 * a11 - a01 * a01
            if det != 0.0:
                r0, r1 = (a11 * ex - a01 * ey) / det, (a00 * ey - a01 * ex) / det
                d0, d1, stepped = j00 * r0 + j10 * r1, j01 * r0 + j11 * r1, True
        if qp is not None and not (stepped and (
            abs(d0) <= step_max and abs(d1) <= step_max
            and (w1 or lo1 <= a + d0 <= hi1) and (w2 or lo2 <= b + d1 <= hi2)
        )):  # fmt: skip
            d = qp(a, b, j00, j01, j10, j11, ex, ey, lam2)  # past QP's shortcut, or clamping
            if d is None:
                return (a, b), QP_FAILED, err, it
            d0, d1 = d
        elif not stepped:  # singular and undamped (LM, Chan's rule): no step
            return (a, b), NON_FINITE, err, it
        norm = sqrt(d0 * d0 + d1 * d1)
        if not norm > VANISH or not isfinite(norm):  # a NaN norm is not finite
            return (a, b), STALLED if isfinite(norm) else NON_FINITE, err, it
        k = step_max / norm if norm > step_max else 1.0  # (k·d is d when k = 1)
        na, nb = (a + k * d0, b + k * d1) if k != 1.0 else (a + d0, b + d1)
        if limited:  # JointBox.project_list
            na = lo1 + (na - lo1) % TWO_PI if w1 else lo1 if na < lo1 else hi1 if na > hi1 else na
            nb = lo2 + (nb - lo2) % TWO_PI if w2 else lo2 if nb < lo2 else hi2 if nb > hi2 else nb
        u1 = s1 * na + o1
        k1, m1 = cos(u1), sin(u1)
        if rp:  # (0.0 + l1 k1) + (l2 + q2) k1: the general sum (0.0 + x is x but for −0.0)
            qx, qy = l1 * k1 + (l2 + nb) * k1, l1 * m1 + (l2 + nb) * m1
        else:
            u12 = u1 + (s2 * nb + o2)
            qx, qy = l1 * k1 + l2 * cos(u12), l1 * m1 + l2 * sin(u12)
        fx, fy = tx - qx, ty - qy
        err_new = sqrt(fx * fx + fy * fy)
        # LM keeps a step that lowers ‖e‖² (LMMethod.accept: dot's order)
        if not lm or fx * fx + fy * fy < ex * ex + ey * ey:
            if lm:
                mu = max(mu * mu_down, mu_min)
            a, b, c1, n1, px, py, ex, ey, err = na, nb, k1, m1, qx, qy, fx, fy, err_new
        else:
            mu *= mu_up
        it += 1
