r"""Closed-form IK of every supported chain: all exact branches, labelled, checked.

:func:`solve` returns :class:`~ikcompare.solvers.branches.Branches`: every
exact solution (in or out of limits) in model coordinates, each with its legal
representatives (revolute angles modulo :math:`2\pi`), its Pinocchio FK error
and the target class. Pose targets (x, y, φ) on a 2-DoF chain keep only the
branches whose end-effector angle equals φ (mod 2π, within
:data:`PHI_TOL`); if none does, :class:`TargetError` says so. Position targets
on an RRR chain give the self-motion family (:mod:`rrr_family`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.exceptions import TargetError
from ikcompare.solvers.angles import (
    angle_distance,
    nearest_representative,
    prismatic_representatives,
    revolute_representatives,
    wrap,
)
from ikcompare.solvers.branches import (
    FEASIBLE,
    LIMIT_BLOCKED,
    SINGULAR,
    UNREACHABLE,
    Branch,
    Branches,
    FloatArray,
)
from ikcompare.solvers.closed_form_rp import rp_standard
from ikcompare.solvers.closed_form_rr import rr_standard
from ikcompare.solvers.closed_form_rrr import rrr_pose_standard
from ikcompare.solvers.targets import check_target

if TYPE_CHECKING:
    from ikcompare.models import Chain, ChainModel

#: Largest end-effector angle mismatch [rad] accepted for a 2-DoF pose target.
PHI_TOL = 1e-9


def legal_representatives(chain: Chain, q: FloatArray) -> list[FloatArray]:
    """Every joint-wise representative of ``q`` within the chain's limits."""
    per_joint = []
    for value, joint in zip(q, chain.joints, strict=True):
        if joint.is_revolute:
            per_joint.append(revolute_representatives(float(value), joint.lower, joint.upper))
        else:
            per_joint.append(prismatic_representatives(float(value), joint.lower, joint.upper))
    return [np.array(combo) for combo in itertools.product(*per_joint)]


def preferred_q(chain: Chain, q: FloatArray, reps: list[FloatArray]) -> FloatArray:
    """The legal representative nearest the principal values ``q``, or ``q`` itself."""
    if not reps:
        return q
    out = np.array(q, dtype=np.float64)
    for i in range(chain.n):
        out[i] = nearest_representative(float(q[i]), sorted({float(r[i]) for r in reps}))
    return out


def fk_error(model: ChainModel, q: FloatArray, target: Sequence[float]) -> float:
    """Verified error of ``q``: max(position error [m], wrapped angle error [rad] if pose)."""
    x, y, phi = model.fk(q)
    err = math.hypot(x - target[0], y - target[1])
    if len(target) == 3:
        err = max(err, angle_distance(phi, target[2]))
    return err


def _standard_solutions(
    chain: Chain, target: tuple[float, ...]
) -> tuple[str, list[tuple[str, list[float]]]]:
    c = chain.compiled
    x, y = target[0], target[1]
    if c.topology == "RP":
        singular, sols = rp_standard(x, y, c.lengths[0], c.lengths[1])
        return ("singular" if singular else "regular"), [(lab, [t, d]) for lab, t, d in sols]
    if c.topology == "RR":
        kind, rr = rr_standard(x, y, c.lengths[0], c.lengths[1])
        return kind, [(lab, [t1, t2]) for lab, t1, t2 in rr]
    kind, rrr = rrr_pose_standard(x, y, target[2], *c.lengths)
    return kind, [(lab, [t1, t2, t3]) for lab, t1, t2, t3 in rrr]


def _branch(
    chain: Chain, label: str, theta: list[float]
) -> tuple[str, list[float], list[list[float]]]:
    """Model q (principal values), and per joint its legal representatives."""
    c = chain.compiled
    q, per_joint = [], []
    for t, rev, s, o, lo, hi in zip(
        theta, c.revolute, c.signs, c.offsets, c.lower, c.upper, strict=True
    ):
        if rev:
            v = wrap(s * (t - o))
            q.append(v)
            per_joint.append(revolute_representatives(v, lo, hi))
        else:
            q.append(t)
            per_joint.append(prismatic_representatives(t, lo, hi))
    return label, q, per_joint


def solve(
    chain: Chain,
    target: Sequence[float],
    model: ChainModel | None = None,
    verify: bool = True,
) -> Branches:
    """Every exact IK branch of ``target`` for ``chain``.

    Args:
        chain: The chain.
        target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
        model: The chain's built model (built here if None and ``verify``).
        verify: Whether to compute each branch's FK error with Pinocchio.

    Raises:
        TargetError: the target is malformed, or φ cannot be met by a 2-DoF chain.
    """
    tgt = check_target(target)
    topo = chain.compiled.topology
    if topo == "RRR" and len(tgt) == 2:
        from ikcompare.solvers.rrr_family import solve_family

        return solve_family(chain, tgt, model=model, verify=verify)
    if verify and model is None:
        model = chain.build()
    kind, std = _standard_solutions(chain, tgt)
    branches: list[Branch] = []
    for label, theta in std:
        _, q, per_joint = _branch(chain, label, theta)
        legal = all(per_joint)
        reps_arr: tuple[FloatArray, ...]
        if not legal:
            q_arr, reps_arr = np.array(q), ()
        elif all(len(r) == 1 for r in per_joint):  # the common case: one representative
            q_arr = np.array([r[0] for r in per_joint])
            reps_arr = (q_arr,)
        else:
            q_pref = [nearest_representative(v, reps) for v, reps in zip(q, per_joint, strict=True)]
            q_arr = np.array(q_pref)
            reps_arr = tuple(np.array(combo) for combo in itertools.product(*per_joint))
        err = fk_error(model, q_arr, tgt) if model is not None else float("nan")
        branches.append(Branch(label, q_arr, legal, err, reps_arr))
    note = ""
    if topo != "RRR" and len(tgt) == 3:
        branches, note = _match_phi(chain, tgt, branches)
    if kind == "unreachable":
        cls = UNREACHABLE
    elif kind == "singular":
        cls = SINGULAR
        free = chain.joints[0].name
        note = f"{free} is free: every angle of {free} solves the target"
    elif any(b.within_limits for b in branches):
        cls = FEASIBLE
    else:
        cls = LIMIT_BLOCKED
    return Branches(tgt, cls, kind == "boundary", tuple(branches), note)


def _match_phi(
    chain: Chain, tgt: tuple[float, ...], branches: list[Branch]
) -> tuple[list[Branch], str]:
    phis = []
    kept = []
    for b in branches:
        theta = chain.plane.to_standard(b.q, chain.revolute)
        phi = float(sum(t for t, r in zip(theta, chain.revolute, strict=True) if r))
        phis.append(phi)
        if angle_distance(phi, tgt[2]) <= PHI_TOL:
            kept.append(b)
    if branches and not kept:
        got = ", ".join(f"{b.label}: {wrap(p):.6g}" for b, p in zip(branches, phis, strict=True))
        raise TargetError(
            f"target phi = {tgt[2]:.6g} rad cannot be met by the {chain.topology} chain "
            f"{chain.name!r} at ({tgt[0]:g}, {tgt[1]:g}): a 2-DoF chain fixes phi there "
            f"({got}); give a position target x,y",
            value=tgt,
        )
    return kept, ""
