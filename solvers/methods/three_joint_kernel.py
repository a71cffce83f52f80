r"""The per-target DLS, LM and QP loop of a three-joint revolute chain, in plain floats.

The same algorithm, options, statuses and bits as :func:`ik_loop.run` with
:class:`DLSMethod`, :class:`LMMethod` or the exact :class:`QPMethod` and the planar
kinematics, for RRR chains: position targets (two task rows, the damped minimum-norm
step on the redundant chain) and pose targets (three rows); DLS with ``error``,
``fixed``, ``none`` or ``sigma`` damping (a pose's :math:`\sigma_{min}^2` by
:func:`_sigma_pose`) and a null-space objective where :func:`target_sizes` says, LM
with any rule (DLS and LM with any limit treatment:
``project``, ``clamp``, the clamping loop written out in :func:`_clamp_loop`, or
``ignore``), or QP IK with the exact box QP (``qp``:
the damped step when it respects every bound, else the box QP of ``build_qp`` solved by
``solve_box_qp3``); no trace and no time limit. With
:math:`\Theta_k = \sum_{i \le k} (s_i q_i + o_i)` and :math:`a_k` the axis of joint :math:`k`:

.. math::

    p = \sum_k l_k\,u(\Theta_k), \quad
    J_{:,k} = s_k \begin{bmatrix} -(p_y - a_{k,y}) \\ p_x - a_{k,x} \\ 1 \end{bmatrix},
    \quad \Delta q = J^T (J J^T + \lambda^2 I)^{-1} e

(the angle row for pose targets only). Every product and sum is the general path's,
in its order (:meth:`PlanarKinematics.fk_jacobian_lists`, :meth:`IKProblem.residual`,
:func:`damping_lam2`, :func:`dls_step`, :func:`small_linalg.sym_solve`), so a kernel
solve and a general solve give the same bits; a property test pins them together.
Nothing is allocated per iteration but the stall history and the step's tuple (and, in
the plain loops below, LM's kept state); the calls that leave the loop are ``cos``,
``sin``, ``sqrt``, ``remainder``, the damped step (:func:`_step_pose`,
:func:`_step_position`; written in in the plain loops) and the QP. The projection is written into
the loop (0.94–0.96× per ``dls`` solve against a call to ``_projector``'s function).
The angle error's ``float(round(w))`` is ``w - remainder(w, 1.0)``: both round half to
even, and the difference is exact (the integer is a double); 0.96–0.98× per pose solve.
On plain, bounded joints (the RRR presets) :func:`_start_pose` and
:func:`_start_position` run instead: ``_start`` for one target kind, with the tests those
settle left out and the step written in (the latency p50 of one solve on 2,000 RRR
targets from random legal starts, old and new alternating three times in ``bench``: pose
``dls`` 25.3–26.3 → 22.3–23.3 µs, ``lm`` 23.1–24.1 → 21.2–22.7, ``gn`` 18.1–18.5 →
16.3–17.0, ``qp`` 31.4–31.7 → 29.0–30.6; position ``dls`` 14.9–15.2 → 12.5–12.7, ``lm``
14.3–14.9 → 13.0–13.3, ``gn`` 12.0–12.3 → 10.1–10.5, ``qp`` 16.9–17.4 → 14.5–14.8).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ikcompare.models.arrays import TWO_PI
from ikcompare.solvers.core.damping import (
    DampingOptions,
    sigma_lam2,
    sigma_lam2_3,
    sigma_options,
)
from ikcompare.solvers.core.result import (
    CONVERGED,
    MAX_ITERATIONS,
    NON_FINITE,
    QP_FAILED,
    STALLED,
)
from ikcompare.solvers.core.stop_rule import VANISH
from ikcompare.solvers.methods import two_joint_kernel
from ikcompare.solvers.methods.dls import DLSOptions
from ikcompare.solvers.methods.kernel_starts import At, Kernel, make_solve, resumed
from ikcompare.solvers.methods.lm import LMOptions
from ikcompare.solvers.methods.two_joint_kernel import damping_rule
from ikcompare.solvers.qp.box_qp3 import solve_box_qp3
from ikcompare.solvers.qp.problem import QPStep

cos, sin, sqrt, isfinite, pi = math.cos, math.sin, math.sqrt, math.isfinite, math.pi
remainder = math.remainder

if TYPE_CHECKING:
    from ikcompare.solvers.core.kinematics import PlanarKinematics
    from ikcompare.solvers.core.loop_options import LoopOptions
    from ikcompare.solvers.core.problem import JointBox
    from ikcompare.solvers.methods.qp import QPOptions
    from ikcompare.solvers.qp.backend import QPBackend

Q3 = tuple[float, float, float]
#: DLS's mid-range pull: (gain, the joints' middles [rad], full circle per joint).
MidRange = tuple[float, Q3, tuple[bool, bool, bool]]
#: How a start ends: ``(q, status, error, iterations)``.
Ended = tuple[Q3, str, float, int]
#: ``start(target, q, cap, at) -> Ended``: one start
#: (:data:`~ikcompare.solvers.methods.kernel_starts.Start`).
Start = Callable[[Sequence[float], Q3, int, At | None], Ended]


def applies(kin: PlanarKinematics, opt: object, loop: LoopOptions) -> bool:
    """Whether the kernel implements this configuration exactly (the rest: the general path).

    For the target lengths of :func:`target_sizes` only (none: no kernel).
    """
    return two_joint_kernel.applies(kin, opt, loop, joints=3) and bool(target_sizes(opt))


def target_sizes(opt: object) -> tuple[int, ...]:
    r"""The target lengths the kernel solves: (2, 3), less what a null-space objective leaves.

    (``sigma`` damping's :math:`\sigma_{min}^2`: closed-form for two task rows, Jacobi
    rotations for a pose's three, :func:`_sigma_pose`.) A null-space objective moves a redundant
    (position) target only, so a pose is the plain loop's (``DLSMethod.step``); on a
    position target the kernel writes out the ``mid_range`` pull, not ``initial``'s (its
    reference is each solve's q0) nor the pull under ``clamp``: pose targets only, then.
    """
    sizes: tuple[int, ...] = (2, 3)
    secondary = getattr(opt, "secondary", "none")
    clamped = getattr(opt, "limits", "") == "clamp"
    if secondary == "initial" or (secondary == "mid_range" and clamped):
        sizes = tuple(size for size in sizes if size == 3)
    return sizes


def make_kernel(
    kin: PlanarKinematics,
    limits: JointBox,
    opt: DLSOptions | LMOptions | QPOptions,
    loop: LoopOptions,
    name: str,
    backend: QPBackend | None = None,
) -> Kernel:
    """The kernel of this chain and configuration: ``solve(target, q0) -> IKResult`` and more.

    Floats in; the entry points: :func:`~ikcompare.solvers.methods.kernel_starts.make_solve`'s.

    ``backend``: a QP method's backend object (None or the exact one: the written-out box QP).
    """
    backend = two_joint_kernel.external_backend(backend)
    project = _projector(limits)
    start = _start_function(kin, project, opt, loop, limits, backend)
    limited = getattr(opt, "limits", "project") != "ignore"
    name_of = two_joint_kernel.backend_name(opt, backend)
    return make_solve(start, project, limits, limited, loop, name, name_of, kin.fk_jacobian_lists)


def _projector(limits: JointBox) -> Callable[[float, float, float], Q3]:
    """:meth:`JointBox.project_list` of three joints, in plain floats."""
    (lo1, lo2, lo3), (hi1, hi2, hi3) = limits.lo, limits.hi
    w1, w2, w3 = (bool(c) for c in limits.circ)

    def project(a: float, b: float, c: float) -> Q3:
        a = lo1 + (a - lo1) % TWO_PI if w1 else lo1 if a < lo1 else hi1 if a > hi1 else a
        b = lo2 + (b - lo2) % TWO_PI if w2 else lo2 if b < lo2 else hi2 if b > hi2 else b
        c = lo3 + (c - lo3) % TWO_PI if w3 else lo3 if c < lo3 else hi3 if c > hi3 else c
        return a, b, c

    return project


@dataclass(frozen=True)
class _Config:
    """What one start needs of the chain, the method and the loop, in plain floats."""

    joints: tuple[tuple[bool, float, float, float], ...]  # (plain, s, o, l) per joint
    project: Callable[[float, float, float], Q3] | None  # None: limits ignored
    lm: bool
    fixed: bool  # λ² (before LM's μ) is lam_fixed; else ½‖e‖² + bias
    bias: float
    lam_fixed: float  # λ₀² [m²], 0 for the undamped step
    mu: tuple[float, float, float, float]  # (μ₀, μ_up, μ_down, μ_min)
    tol: float
    window: int
    keep: float  # 1 − stall_ratio
    step_max: float
    qp: bool = False  # QP IK: the exact box QP (after the shortcut, if on)
    shortcut: bool = False
    bounds: tuple[tuple[float, float, bool], ...] = ()  # (lo, hi, full circle) per joint
    backend: QPBackend | None = None  # an external QP backend (None: the exact box QP)
    sigma: DampingOptions | None = None  # sigma damping's options
    clamp: bool = False  # the clamping loop (``limits = clamp``) in place of the QP
    mid_range: MidRange | None = None  # DLS's mid-range pull (None: none)
    unit_signs: bool = False  # every joint's sign is +1 (the angle row is all ones)


def _start_function(
    kin: PlanarKinematics,
    project: Callable[[float, float, float], Q3],
    opt: DLSOptions | LMOptions | QPOptions,
    loop: LoopOptions,
    limits: JointBox,
    backend: QPBackend | None = None,
) -> Start:
    """One start of the loop (see the module), its stop rule inlined."""
    lm, fixed, bias, lam_fixed, mu = damping_rule(opt)
    clamp = getattr(opt, "limits", "") == "clamp"
    mid = None
    if isinstance(opt, DLSOptions) and opt.secondary == "mid_range":
        m0, m1, m2 = (float(v) for v in limits.mid)
        c0, c1, c2 = (bool(v) for v in limits.circ)
        mid = (opt.secondary_gain, (m0, m1, m2), (c0, c1, c2))
    # the clamping loop and the pull take QP IK's place in the loop (the pull its shortcut
    # too: the loop always calls it)
    qp = clamp or mid is not None or not isinstance(opt, (DLSOptions, LMOptions))
    cfg = _Config(
        tuple((plain, sign, off, length) for _, plain, sign, off, length in kin._joints),
        project if getattr(opt, "limits", "project") != "ignore" else None,
        lm,
        fixed,
        bias,
        lam_fixed,
        mu,
        loop.tol,
        loop.stall_window,
        1.0 - loop.stall_ratio,
        loop.step_max,
        qp,
        clamp or bool(getattr(opt, "shortcut", False)),
        tuple(zip(limits.lo, limits.hi, (bool(c) for c in limits.circ), strict=True)),
        backend,
        sigma_options(opt),
        clamp,
        mid,
        all(sign == 1.0 for _, _, sign, _, _ in kin._joints),
    )
    # plain, bounded joints (the RRR presets): ``_start_pose`` and ``_start_position``,
    # each ``_start`` for one target kind without the tests those settle, the damped step
    # written in and LM's accepted state kept in one tuple (the clamping loop and the pull
    # are ``_qp_step``'s, as in ``_start``; sigma damping: sigma_lam2 or _sigma_pose)
    # a pose is not redundant: no pull (DLSMethod.step), the plain step or the clamping loop
    posed = cfg if mid is None else dataclasses.replace(cfg, qp=clamp, mid_range=None)
    plain = all(p for p, _, _, _ in cfg.joints)  # s = 1, o = 0
    if not plain or any(circ for _, _, circ in cfg.bounds):
        if posed is cfg:
            return functools.partial(_start, cfg)

        def general(t: Sequence[float], q: Q3, cap: int, at: At | None = None) -> Ended:
            return _start(posed if len(t) == 3 else cfg, t, q, cap, at)

        return general

    def start(t: Sequence[float], q: Q3, cap: int, at: At | None = None) -> Ended:
        if len(t) == 3:
            return _start_pose(posed, t, q, cap, at)
        return _start_position(cfg, t, q, cap, at)

    return start


def _mid_range_step(mid: MidRange, q: Q3, u: Q3, v: Q3, ex: float, ey: float, lam2: float) -> Q3:
    r"""DLS's step on a position target plus ``secondary_step``'s mid-range pull.

    :math:`\Delta q = J^+ e + (I - J^+ J)\,z`, :math:`z = k\,(q_{mid} - q)` (0 on
    full-circle joints), :math:`J^+ = J^T (J J^T + \lambda^2 I)^{-1}`: ``dls_step``'s bits
    (:func:`_step_position`) plus ``gram_entries``, ``sym_solve``, ``j_entries`` and
    ``jt_entries``' (a sum in ``dot``'s order); NaN where either system is singular.
    """
    nan = math.nan
    u0, u1, u2 = u
    v0, v1, v2 = v
    d = _step_position(u0, u1, u2, v0, v1, v2, ex, ey, lam2)
    gain, (m0, m1, m2), (c0, c1, c2) = mid
    a, b, c = q
    z0 = 0.0 if c0 else gain * (m0 - a)
    z1 = 0.0 if c1 else gain * (m1 - b)
    z2 = 0.0 if c2 else gain * (m2 - c)
    g00 = u0 * u0 + u1 * u1 + u2 * u2 + lam2
    g01 = u0 * v0 + u1 * v1 + u2 * v2
    g11 = v0 * v0 + v1 * v1 + v2 * v2 + lam2
    det = g00 * g11 - g01 * g01
    if d is None or det == 0.0:
        return nan, nan, nan
    r0 = u0 * z0 + u1 * z1 + u2 * z2
    r1 = v0 * z0 + v1 * z1 + v2 * z2
    w0 = (g11 * r0 - g01 * r1) / det
    w1 = (g00 * r1 - g01 * r0) / det
    return (
        d[0] + (z0 - (u0 * w0 + v0 * w1)),
        d[1] + (z1 - (u1 * w0 + v1 * w1)),
        d[2] + (z2 - (u2 * w0 + v2 * w1)),
    )


def _clamp_loop(
    cfg: _Config, q: Q3, dq: Q3 | None, u: Q3, v: Q3, e: Q3, pose: bool, lam2: float
) -> Q3:
    """:func:`~ikcompare.solvers.core.clamping.clamp_step` of ``dls_step``, written out.

    Called where the loop would call QP IK's step (the damped step ``dq`` leaves the box,
    is longer than ``step_max``, or is singular: None); the re-solves are
    :func:`_step_pose` and :func:`_step_position`, the general step's bits, so a kernel
    solve and a general one give the same bits (NaN for a singular step).
    """
    nan = math.nan
    (lo0, hi0, w0), (lo1, hi1, w1), (lo2, hi2, w2) = cfg.bounds
    (_, s0, _, _), (_, s1, _, _), (_, s2, _, _) = cfg.joints
    a, b, c = q
    u0, u1, u2 = u
    v0, v1, v2 = v
    ex, ey, ep = e
    k0 = k1 = k2 = None  # the clamped joints' moves to their limits
    while True:
        d0, d1, d2 = (nan, nan, nan) if dq is None else dq
        moved = False
        if k0 is None and not w0 and ((x := a + d0) < lo0 or x > hi0):
            k0 = (lo0 if x < lo0 else hi0) - a
            ex, ey, ep = ex - u0 * k0, ey - v0 * k0, ep - s0 * k0
            u0 = v0 = s0 = 0.0
            moved = True
        if k1 is None and not w1 and ((x := b + d1) < lo1 or x > hi1):
            k1 = (lo1 if x < lo1 else hi1) - b
            ex, ey, ep = ex - u1 * k1, ey - v1 * k1, ep - s1 * k1
            u1 = v1 = s1 = 0.0
            moved = True
        if k2 is None and not w2 and ((x := c + d2) < lo2 or x > hi2):
            k2 = (lo2 if x < lo2 else hi2) - c
            ex, ey, ep = ex - u2 * k2, ey - v2 * k2, ep - s2 * k2
            u2 = v2 = s2 = 0.0
            moved = True
        if not moved or (k0 is not None and k1 is not None and k2 is not None):
            return (d0 if k0 is None else k0, d1 if k1 is None else k1, d2 if k2 is None else k2)
        dq = _step_pose(u0, u1, u2, v0, v1, v2, (s0, s1, s2), ex, ey, ep, lam2) if pose else (
            _step_position(u0, u1, u2, v0, v1, v2, ex, ey, lam2))  # fmt: skip


def _qp_step(
    cfg: _Config, q0: float, q1: float, q2: float, u0: float, u1: float, u2: float,
    v0: float, v1: float, v2: float, e0: float, e1: float, e2: float | None, lam2: float,
    dq: Q3 | None = None,
) -> Q3 | None:  # fmt: skip
    """:meth:`QPMethod.step`'s QP: the exact box QP, or the external backend (None: failed).

    The QP with ``build_qp``'s arithmetic, after the shortcut (the damped step, taken by
    the loop if it respects every bound) did not apply or is off; at ``q``, with the
    Jacobian's rows ``u`` and ``v`` (and the joints' signs for the angle row) and the error
    (e0, e1) or (e0, e1, e2) (``e2`` None for position targets). Plain floats in: no
    tuple is built for the call. With ``limits = clamp`` it is the clamping loop
    (:func:`_clamp_loop`) from the damped step ``dq`` (None: singular).
    """
    if cfg.mid_range is not None:  # DLS with the mid-range pull, not a QP
        mid = cfg.mid_range
        return _mid_range_step(mid, (q0, q1, q2), (u0, u1, u2), (v0, v1, v2), e0, e1, lam2)
    if cfg.clamp:  # the clamping loop (``limits = clamp``), not a QP
        e = (e0, e1, 0.0 if e2 is None else e2)
        return _clamp_loop(cfg, (q0, q1, q2), dq, (u0, u1, u2), (v0, v1, v2), e, e2 is not None,
                           lam2)  # fmt: skip
    step_max = cfg.step_max
    (lo0, hi0, circ0), (lo1, hi1, circ1), (lo2, hi2, circ2) = cfg.bounds
    # build_qp's P = JᵀJ + λ²I (entry (r, c) = column r · column c, summed row by row)
    # and c = −Jᵀe, written out; P as its upper triangle
    if e2 is not None:
        (_, s0, _, _), (_, s1, _, _), (_, s2, _, _) = cfg.joints
        p = (
            u0 * u0 + v0 * v0 + s0 * s0 + lam2,
            u0 * u1 + v0 * v1 + s0 * s1,
            u0 * u2 + v0 * v2 + s0 * s2,
            u1 * u1 + v1 * v1 + s1 * s1 + lam2,
            u1 * u2 + v1 * v2 + s1 * s2,
            u2 * u2 + v2 * v2 + s2 * s2 + lam2,
        )
        cv = (-(u0 * e0 + v0 * e1 + s0 * e2), -(u1 * e0 + v1 * e1 + s1 * e2),
              -(u2 * e0 + v2 * e1 + s2 * e2))  # fmt: skip
    else:
        p = (
            u0 * u0 + v0 * v0 + lam2,
            u0 * u1 + v0 * v1,
            u0 * u2 + v0 * v2,
            u1 * u1 + v1 * v1 + lam2,
            u1 * u2 + v1 * v2,
            u2 * u2 + v2 * v2 + lam2,
        )
        cv = (-(u0 * e0 + v0 * e1), -(u1 * e0 + v1 * e1), -(u2 * e0 + v2 * e1))
    # max(a, b) and min(a, b) written out: ``b if b > a else a``, ``b if b < a else a``
    neg = -step_max
    a0, a1, a2 = lo0 - q0, lo1 - q1, lo2 - q2
    b0, b1, b2 = hi0 - q0, hi1 - q1, hi2 - q2
    lb = (
        neg if circ0 or neg > a0 else a0,
        neg if circ1 or neg > a1 else a1,
        neg if circ2 or neg > a2 else a2,
    )
    ub = (
        step_max if circ0 or step_max < b0 else b0,
        step_max if circ1 or step_max < b1 else b1,
        step_max if circ2 or step_max < b2 else b2,
    )
    if cfg.backend is not None:  # build_qp's QP; a non-finite step ends it non_finite
        p00, p01, p02, p11, p12, p22 = p
        P = [[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]]
        got = cfg.backend.solve(QPStep(P, list(cv), list(lb), list(ub)))
        return None if got is None else (got[0], got[1], got[2])
    x = solve_box_qp3(p, cv, lb, ub, cfg.shortcut)
    if x is None or not (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])):
        return None
    return x


def _step_position(
    u0: float, u1: float, u2: float, v0: float, v1: float, v2: float, ex: float, ey: float,
    lam2: float,
) -> Q3 | None:  # fmt: skip
    """``dls_step``'s two-row path, its sums from 0.0 in column order (None: singular)."""
    a00 = 0.0 + u0 * u0 + u1 * u1 + u2 * u2 + lam2
    a11 = 0.0 + v0 * v0 + v1 * v1 + v2 * v2 + lam2
    a01 = 0.0 + u0 * v0 + u1 * v1 + u2 * v2
    det = a00 * a11 - a01 * a01
    if det == 0.0:
        return None
    w0 = (a11 * ex - a01 * ey) / det
    w1 = (a00 * ey - a01 * ex) / det
    return u0 * w0 + v0 * w1, u1 * w0 + v1 * w1, u2 * w0 + v2 * w1


def _step_pose(
    u0: float, u1: float, u2: float, v0: float, v1: float, v2: float, s: Q3 | None, ex: float,
    ey: float, ep: float, lam2: float,
) -> Q3 | None:  # fmt: skip
    """``gram_entries``, ``sym_solve`` (Cramer, upper triangle), ``jt_entries`` (None: singular).

    ``s``: the joints' signs (the angle row of J), or None where every one is +1: a
    product with 1.0 is exact and 1.0 + 1.0 + 1.0 is 3.0, so those products drop out with
    the same bits (0.94–0.96× per pose solve of ``dls``, ``gn`` and ``lm``: 1,000 RRR pose
    targets from random legal starts, old and new alternating three times).
    """
    g00 = u0 * u0 + u1 * u1 + u2 * u2 + lam2
    g01 = u0 * v0 + u1 * v1 + u2 * v2
    g11 = v0 * v0 + v1 * v1 + v2 * v2 + lam2
    if s is None:
        g02, g12, g22 = u0 + u1 + u2, v0 + v1 + v2, 3.0 + lam2
    else:
        s1, s2, s3 = s
        g02 = u0 * s1 + u1 * s2 + u2 * s3
        g12 = v0 * s1 + v1 * s2 + v2 * s3
        g22 = s1 * s1 + s2 * s2 + s3 * s3 + lam2
    c00 = g11 * g22 - g12 * g12
    c01 = g02 * g12 - g01 * g22
    c02 = g01 * g12 - g02 * g11
    c11 = g00 * g22 - g02 * g02
    c12 = g01 * g02 - g00 * g12
    c22 = g00 * g11 - g01 * g01
    det = g00 * c00 + g01 * c01 + g02 * c02
    if det == 0.0:
        return None
    w0 = (c00 * ex + c01 * ey + c02 * ep) / det
    w1 = (c01 * ex + c11 * ey + c12 * ep) / det
    w2 = (c02 * ex + c12 * ey + c22 * ep) / det
    if s is None:
        return u0 * w0 + v0 * w1 + w2, u1 * w0 + v1 * w1 + w2, u2 * w0 + v2 * w1 + w2
    return u0 * w0 + v0 * w1 + s1 * w2, u1 * w0 + v1 * w1 + s2 * w2, u2 * w0 + v2 * w1 + s3 * w2


def _sigma_pose(
    sig: DampingOptions, u0: float, u1: float, u2: float, v0: float, v1: float, v2: float,
    s: Q3 | None, pose: bool = True,
) -> float:  # fmt: skip
    """``sigma``'s λ² of a pose's three task rows, ``gram_entries(jac, 0.0)``'s arithmetic.

    ``s``: the angle row (the joints' signs), or None where every one is +1 (a product with
    1.0 is exact and 1.0 + 1.0 + 1.0 is 3.0, as in :func:`_step_pose`). ``pose`` False:
    a position target's two rows (:func:`sigma_lam2`). In the plain loop, λ² · 1.0 for a
    method without LM's μ is λ² itself, bit for bit.
    """
    if not pose:
        return sigma_lam2(sig, (u0, u1, u2), (v0, v1, v2))
    g00 = u0 * u0 + u1 * u1 + u2 * u2 + 0.0
    g01 = u0 * v0 + u1 * v1 + u2 * v2
    g11 = v0 * v0 + v1 * v1 + v2 * v2 + 0.0
    if s is None:
        g02, g12, g22 = u0 + u1 + u2, v0 + v1 + v2, 3.0
    else:
        s0, s1, s2 = s
        g02 = u0 * s0 + u1 * s1 + u2 * s2
        g12 = v0 * s0 + v1 * s1 + v2 * s2
        g22 = s0 * s0 + s1 * s1 + s2 * s2 + 0.0
    return sigma_lam2_3(sig, g00, g01, g02, g11, g12, g22)


def _start(cfg: _Config, t: Sequence[float], q: Q3, cap: int, at: At | None = None) -> Ended:
    """One start from ``q`` to ``t`` (≤ ``cap`` steps), the general loop's (and FK's) bits."""
    (p1, s1, o1, l1), (p2, s2, o2, l2), (p3, s3, o3, l3) = cfg.joints
    project, lm, fixed, bias, lam_fixed = cfg.project, cfg.lm, cfg.fixed, cfg.bias, cfg.lam_fixed
    (mu, mu_up, mu_down, mu_min), tol, window, keep = cfg.mu, cfg.tol, cfg.window, cfg.keep
    step_max, qp, damped = cfg.step_max, cfg.qp, not cfg.qp or cfg.shortcut
    pose, signs = len(t) == 3, None if cfg.unit_signs else (s1, s2, s3)
    tx, ty, tphi = float(t[0]), float(t[1]), float(t[2]) if pose else 0.0
    (bl0, bh0, bc0), (bl1, bh1, bc1), (bl2, bh2, bc2) = cfg.bounds
    it, hist, mu = (0, [], mu) if at is None else resumed(at, mu)  # ``at``: where it was
    a = b = c = px = py = x2 = y2 = x3 = y3 = ex = ey = ep = err = e2 = 0.0
    (na, nb, nc), first, sig = q, True, cfg.sigma
    while True:
        cum = 0.0
        cum += na if p1 else s1 * na + o1
        qx = 0.0 + l1 * cos(cum)
        qy = 0.0 + l1 * sin(cum)
        qx2, qy2 = qx, qy
        cum += nb if p2 else s2 * nb + o2
        qx += l2 * cos(cum)
        qy += l2 * sin(cum)
        qx3, qy3 = qx, qy
        cum += nc if p3 else s3 * nc + o3
        qx += l3 * cos(cum)
        qy += l3 * sin(cum)
        fx, fy = tx - qx, ty - qy
        sq = fx * fx + fy * fy
        err_new = sqrt(sq)  # IKProblem.residual's arithmetic
        fp = 0.0
        if pose:
            d = tphi - ((cum + pi) % TWO_PI - pi)
            fp = d - TWO_PI * ((w := d / TWO_PI) - remainder(w, 1.0))  # float(round(w))
            err_new = afp if (afp := abs(fp)) > err_new else err_new  # max(), NaN included
        sq += fp * fp  # ‖e‖² in dot's order (+ 0.0 · 0.0 changes no position bit)
        if first or not lm or sq < e2:  # LM keeps a step that lowers ‖e‖²
            if lm and not first:
                mu = max(mu * mu_down, mu_min)
            a, b, c, px, py, x2, y2, x3, y3 = na, nb, nc, qx, qy, qx2, qy2, qx3, qy3
            ex, ey, ep, err, e2 = fx, fy, fp, err_new, sq
        else:
            mu *= mu_up
        it += not first  # the first pass evaluates q itself: no iteration
        first = False
        if not isfinite(err) or err <= tol or it == cap:  # stop_rule.error_status, inlined
            code = MAX_ITERATIONS if err > tol else CONVERGED
            return (a, b, c), code if isfinite(err) else NON_FINITE, err, it
        hist.append(err)
        if window and it >= window and err > keep * hist[it - window]:
            return (a, b, c), STALLED, err, it
        u0, u1, u2 = -s1 * py, -s2 * (py - y2), -s3 * (py - y3)  # (p − 0.0 is p)
        v0, v1, v2 = s1 * px, s2 * (px - x2), s3 * (px - x3)
        lam2 = lam_fixed if fixed else 0.5 * e2 + bias  # LM's 0.0·e² + λ₀² is λ₀² (e finite)
        if lm or sig is not None:  # LM's μ·λ², or sigma's λ² (two or three task rows)
            lam2 = mu * lam2 if lm else _sigma_pose(sig, u0, u1, u2, v0, v1, v2, signs, pose)
        dq = None  # the damped step (DLS, LM, and QP IK's shortcut)
        if damped:
            dq = _step_pose(u0, u1, u2, v0, v1, v2, signs, ex, ey, ep, lam2) if pose else (
                _step_position(u0, u1, u2, v0, v1, v2, ex, ey, lam2))  # fmt: skip
        if qp:  # the shortcut (the damped step, if it respects every bound), else the QP
            if dq is None or not (
                abs(dq[0]) <= step_max and (bc0 or bl0 <= a + dq[0] <= bh0)
                and abs(dq[1]) <= step_max and (bc1 or bl1 <= b + dq[1] <= bh1)
                and abs(dq[2]) <= step_max and (bc2 or bl2 <= c + dq[2] <= bh2)
            ):  # fmt: skip
                dq = _qp_step(cfg, a, b, c, u0, u1, u2, v0, v1, v2, ex, ey, ep if pose else None,
                              lam2, dq)  # fmt: skip
                if dq is None:
                    return (a, b, c), QP_FAILED, err, it
        elif dq is None:  # singular and undamped: no step
            return (a, b, c), NON_FINITE, err, it
        d0, d1, d2 = dq
        norm = sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if not norm > VANISH or not isfinite(norm):  # a NaN norm is not finite
            return (a, b, c), STALLED if isfinite(norm) else NON_FINITE, err, it
        k = step_max / norm if norm > step_max else 1.0
        na, nb, nc = (a + k * d0, b + k * d1, c + k * d2) if k != 1.0 else (a + d0, b + d1, c + d2)
        if project is not None:  # JointBox.project_list
            na = bl0 + (na - bl0) % TWO_PI if bc0 else bl0 if na < bl0 else bh0 if na > bh0 else na
            nb = bl1 + (nb - bl1) % TWO_PI if bc1 else bl1 if nb < bl1 else bh1 if nb > bh1 else nb
            nc = bl2 + (nc - bl2) % TWO_PI if bc2 else bl2 if nc < bl2 else bh2 if nc > bh2 else nc


def _start_pose(cfg: _Config, t: Sequence[float], q: Q3, cap: int, at: At | None = None) -> Ended:
    """:func:`_start`'s bits on a pose target of plain, bounded joints (see its caller)."""
    (_, _, _, l1), (_, _, _, l2), (_, _, _, l3) = cfg.joints
    lm, fixed, bias, lam_fixed = cfg.lm, cfg.fixed, cfg.bias, cfg.lam_fixed
    (mu, mu_up, mu_down, mu_min), tol, window, keep = cfg.mu, cfg.tol, cfg.window, cfg.keep
    step_max, qp, damped = cfg.step_max, cfg.qp, not cfg.qp or cfg.shortcut
    tx, ty, tphi, limited = float(t[0]), float(t[1]), float(t[2]), cfg.project is not None
    (lo0, hi0, _), (lo1, hi1, _), (lo2, hi2, _) = cfg.bounds
    it, hist, mu = (0, [], mu) if at is None else resumed(at, mu)
    (a, b, c), first, kept, sig = q, True, (0.0,) * 14, cfg.sigma
    while True:
        cum = 0.0 + a
        px, py = 0.0 + l1 * cos(cum), 0.0 + l1 * sin(cum)
        x2, y2, cum = px, py, cum + b
        px, py = px + l2 * cos(cum), py + l2 * sin(cum)
        x3, y3, cum = px, py, cum + c
        px, py = px + l3 * cos(cum), py + l3 * sin(cum)
        ex, ey = tx - px, ty - py
        e2 = ex * ex + ey * ey
        err = sqrt(e2)  # IKProblem.residual's arithmetic
        d = tphi - ((cum + pi) % TWO_PI - pi)
        ep = d - TWO_PI * ((w := d / TWO_PI) - remainder(w, 1.0))  # float(round(w))
        err = aep if (aep := abs(ep)) > err else err  # max(), NaN included
        e2 += ep * ep
        if lm:  # LM keeps a step that lowers ‖e‖², else goes back to the state it kept
            if first or e2 < kept[13]:
                mu = mu if first else max(mu * mu_down, mu_min)
                kept = (a, b, c, px, py, x2, y2, x3, y3, ex, ey, ep, err, e2)
            else:
                mu *= mu_up
                a, b, c, px, py, x2, y2, x3, y3, ex, ey, ep, err, e2 = kept
        it += not first  # the first pass evaluates q itself: no iteration
        first = False
        if not isfinite(err) or err <= tol or it == cap:  # stop_rule.error_status, inlined
            code = MAX_ITERATIONS if err > tol else CONVERGED
            return (a, b, c), code if isfinite(err) else NON_FINITE, err, it
        hist.append(err)
        if window and it >= window and err > keep * hist[it - window]:
            return (a, b, c), STALLED, err, it
        u0, u1, u2 = -py, -(py - y2), -(py - y3)  # _start's with s = 1 (−1.0 · x is −x)
        v0, v1, v2 = px, px - x2, px - x3
        lam2 = _sigma_pose(sig, u0, u1, u2, v0, v1, v2, None) if sig is not None else (
            lam_fixed if fixed else 0.5 * e2 + bias) * (mu if lm else 1.0)  # fmt: skip
        dq = None
        if damped:  # _step_pose(..., None, ...), written in
            g00 = u0 * u0 + u1 * u1 + u2 * u2 + lam2
            g01 = u0 * v0 + u1 * v1 + u2 * v2
            g11 = v0 * v0 + v1 * v1 + v2 * v2 + lam2
            g02, g12, g22 = u0 + u1 + u2, v0 + v1 + v2, 3.0 + lam2
            k0, k1, k2 = g11 * g22 - g12 * g12, g02 * g12 - g01 * g22, g01 * g12 - g02 * g11
            det = g00 * k0 + g01 * k1 + g02 * k2
            if det != 0.0:
                k11, k12, k22 = g00 * g22 - g02 * g02, g01 * g02 - g00 * g12, g00 * g11 - g01 * g01
                w0 = (k0 * ex + k1 * ey + k2 * ep) / det
                w1 = (k1 * ex + k11 * ey + k12 * ep) / det
                w2 = (k2 * ex + k12 * ey + k22 * ep) / det
                dq = u0 * w0 + v0 * w1 + w2, u1 * w0 + v1 * w1 + w2, u2 * w0 + v2 * w1 + w2
        if qp:  # the shortcut (the damped step, if it respects every bound), else the QP
            if dq is None or not (
                abs(dq[0]) <= step_max and lo0 <= a + dq[0] <= hi0
                and abs(dq[1]) <= step_max and lo1 <= b + dq[1] <= hi1
                and abs(dq[2]) <= step_max and lo2 <= c + dq[2] <= hi2
            ):  # fmt: skip
                dq = _qp_step(cfg, a, b, c, u0, u1, u2, v0, v1, v2, ex, ey, ep, lam2, dq)
                if dq is None:
                    return (a, b, c), QP_FAILED, err, it
        elif dq is None:  # singular and undamped: no step
            return (a, b, c), NON_FINITE, err, it
        d0, d1, d2 = dq
        norm = sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if not norm > VANISH or not isfinite(norm):  # a NaN norm is not finite
            return (a, b, c), STALLED if isfinite(norm) else NON_FINITE, err, it
        if norm > step_max:
            k = step_max / norm
            d0, d1, d2 = k * d0, k * d1, k * d2
        a, b, c = a + d0, b + d1, c + d2
        if limited:  # JointBox.project_list
            a = lo0 if a < lo0 else hi0 if a > hi0 else a
            b = lo1 if b < lo1 else hi1 if b > hi1 else b
            c = lo2 if c < lo2 else hi2 if c > hi2 else c


def _start_position(
    cfg: _Config, t: Sequence[float], q: Q3, cap: int, at: At | None = None
) -> Ended:
    """:func:`_start`'s bits on a position target of plain, bounded joints (see its caller)."""
    (_, _, _, l1), (_, _, _, l2), (_, _, _, l3) = cfg.joints
    lm, fixed, bias, lam_fixed = cfg.lm, cfg.fixed, cfg.bias, cfg.lam_fixed
    (mu, mu_up, mu_down, mu_min), tol, window, keep = cfg.mu, cfg.tol, cfg.window, cfg.keep
    step_max, qp, damped, sig = cfg.step_max, cfg.qp, not cfg.qp or cfg.shortcut, cfg.sigma
    tx, ty, limited = float(t[0]), float(t[1]), cfg.project is not None
    (lo0, hi0, _), (lo1, hi1, _), (lo2, hi2, _) = cfg.bounds
    it, hist, mu = (0, [], mu) if at is None else resumed(at, mu)
    (a, b, c), first, kept = q, True, (0.0,) * 13
    while True:
        cum = 0.0 + a
        px, py = 0.0 + l1 * cos(cum), 0.0 + l1 * sin(cum)
        x2, y2, cum = px, py, cum + b
        px, py = px + l2 * cos(cum), py + l2 * sin(cum)
        x3, y3, cum = px, py, cum + c
        px, py = px + l3 * cos(cum), py + l3 * sin(cum)
        ex, ey = tx - px, ty - py
        e2 = ex * ex + ey * ey
        err = sqrt(e2)  # IKProblem.residual's arithmetic
        if lm:  # LM keeps a step that lowers ‖e‖², else goes back to the state it kept
            if first or e2 < kept[12]:
                mu = mu if first else max(mu * mu_down, mu_min)
                kept = (a, b, c, px, py, x2, y2, x3, y3, ex, ey, err, e2)
            else:
                mu *= mu_up
                a, b, c, px, py, x2, y2, x3, y3, ex, ey, err, e2 = kept
        it += not first  # the first pass evaluates q itself: no iteration
        first = False
        if not isfinite(err) or err <= tol or it == cap:  # stop_rule.error_status, inlined
            code = MAX_ITERATIONS if err > tol else CONVERGED
            return (a, b, c), code if isfinite(err) else NON_FINITE, err, it
        hist.append(err)
        if window and it >= window and err > keep * hist[it - window]:
            return (a, b, c), STALLED, err, it
        u0, u1, u2 = -py, -(py - y2), -(py - y3)  # _start's with s = 1 (−1.0 · x is −x)
        v0, v1, v2 = px, px - x2, px - x3
        lam2 = lam_fixed if fixed else 0.5 * e2 + bias
        if lm or sig is not None:  # LM's μ·λ² (a product commutes, bit for bit), or sigma's
            lam2 = lam2 * mu if lm else sigma_lam2(sig, (u0, u1, u2), (v0, v1, v2))
        dq = None
        if damped:  # _step_position, written in
            a00 = 0.0 + u0 * u0 + u1 * u1 + u2 * u2 + lam2
            a11 = 0.0 + v0 * v0 + v1 * v1 + v2 * v2 + lam2
            a01 = 0.0 + u0 * v0 + u1 * v1 + u2 * v2
            det = a00 * a11 - a01 * a01
            if det != 0.0:
                w0, w1 = (a11 * ex - a01 * ey) / det, (a00 * ey - a01 * ex) / det
                dq = u0 * w0 + v0 * w1, u1 * w0 + v1 * w1, u2 * w0 + v2 * w1
        if qp:  # the shortcut (the damped step, if it respects every bound), else the QP
            if dq is None or not (
                abs(dq[0]) <= step_max and lo0 <= a + dq[0] <= hi0
                and abs(dq[1]) <= step_max and lo1 <= b + dq[1] <= hi1
                and abs(dq[2]) <= step_max and lo2 <= c + dq[2] <= hi2
            ):  # fmt: skip
                dq = _qp_step(cfg, a, b, c, u0, u1, u2, v0, v1, v2, ex, ey, None, lam2, dq)
                if dq is None:
                    return (a, b, c), QP_FAILED, err, it
        elif dq is None:  # singular and undamped: no step
            return (a, b, c), NON_FINITE, err, it
        d0, d1, d2 = dq
        norm = sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if not norm > VANISH or not isfinite(norm):  # a NaN norm is not finite
            return (a, b, c), STALLED if isfinite(norm) else NON_FINITE, err, it
        if norm > step_max:
            k = step_max / norm
            d0, d1, d2 = k * d0, k * d1, k * d2
        a, b, c = a + d0, b + d1, c + d2
        if limited:  # JointBox.project_list
            a = lo0 if a < lo0 else hi0 if a > hi0 else a
            b = lo1 if b < lo1 else hi1 if b > hi1 else b
            c = lo2 if c < lo2 else hi2 if c > hi2 else c
