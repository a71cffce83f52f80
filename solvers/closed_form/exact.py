r"""Closed-form IK of every supported chain: all exact branches, labelled, checked.

:func:`solve` returns :class:`~ikcompare.solvers.closed_form.solutions.Branches`: every
exact solution (in or out of limits) in model coordinates, each with its legal
representatives (revolute angles modulo :math:`2\pi`), its Pinocchio FK error
and the target class. Pose targets (x, y, φ) on a 2-DoF chain keep only the
branches whose end-effector angle equals φ (mod 2π, within
:data:`PHI_TOL`); if none does, :class:`TargetError` says so. Position targets
on an RRR chain give the self-motion family (:mod:`rrr_family`).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.chain import Chain as _Chain
from ikcompare.models.chain_model import ChainModel as _ChainModel
from ikcompare.models.exceptions import SolverError, TargetError
from ikcompare.models.tolerances import PHI_TOL
from ikcompare.solvers.closed_form.family import solve_family
from ikcompare.solvers.closed_form.rp import rp_standard
from ikcompare.solvers.closed_form.rr import rr_standard
from ikcompare.solvers.closed_form.rrr import rrr_pose_standard
from ikcompare.solvers.closed_form.solutions import (
    FEASIBLE,
    LIMIT_BLOCKED,
    SINGULAR,
    UNREACHABLE,
    Branch,
    Branches,
    FloatArray,
    Solutions,
)
from ikcompare.solvers.core.angles import (
    angle_distance,
    nearest_representative,
    prismatic_representatives,
    revolute_representatives,
    wrap,
)
from ikcompare.solvers.core.targets import check_target
from ikcompare.solvers.core.task_space import task_space_of

if TYPE_CHECKING:
    from ikcompare.models import Chain, ChainModel


def fk_error(model: ChainModel, q: FloatArray, target: Sequence[float]) -> float:
    """Verified error of ``q``: the task space's error (max(position [m], wrapped angle [rad]))."""
    return task_space_of(target).error(target, model.fk(q))


#: Standard-coordinate solutions: ``(kind, [(label, θ per joint), ...])`` with kind
#: ``regular``, ``boundary``, ``singular`` or ``unreachable``.
StdSolutions = tuple[str, list[tuple[str, list[float]]]]
StdFn = Callable[[list[float], tuple[float, ...]], StdSolutions]


def _rp(lengths: list[float], t: tuple[float, ...]) -> StdSolutions:
    singular, sols = rp_standard(t[0], t[1], lengths[0], lengths[1])
    return ("singular" if singular else "regular"), [(lab, [a, d]) for lab, a, d in sols]


def _rr(lengths: list[float], t: tuple[float, ...]) -> StdSolutions:
    kind, rr = rr_standard(t[0], t[1], lengths[0], lengths[1])
    return kind, [(lab, [t1, t2]) for lab, t1, t2 in rr]


def _rrr_pose(lengths: list[float], t: tuple[float, ...]) -> StdSolutions:
    kind, rrr = rrr_pose_standard(t[0], t[1], t[2], *lengths)
    return kind, [(lab, [t1, t2, t3]) for lab, t1, t2, t3 in rrr]


@dataclass(frozen=True)
class ClosedForm:
    """The closed form of one topology.

    Attributes:
        position: Solutions of a position target (x, y); None: the chain is
            redundant for it and the solution set is a family (RRR).
        pose: Solutions of a pose target (x, y, φ); None: a 2-DoF chain, whose
            position solutions are kept where their φ matches.
    """

    position: StdFn | None
    pose: StdFn | None


CLOSED_FORMS: dict[str, ClosedForm] = {
    "RP": ClosedForm(position=_rp, pose=None),
    "RR": ClosedForm(position=_rr, pose=None),
    "RRR": ClosedForm(position=None, pose=_rrr_pose),
}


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
    chain: Chain | ChainModel,
    target: Sequence[float],
    model: ChainModel | None = None,
    verify: bool = True,
) -> Solutions:
    """Every exact IK solution of ``target`` for a chain.

    Args:
        chain: The chain, or (the fast way) its built model: a
            :class:`~ikcompare.models.ChainModel` is used for the FK check as is.
        target: (x, y) [m] or (x, y, φ) [m, m, rad] in the chain's 2-D frame.
        model: The chain's built model, when ``chain`` is a chain (built here
            if None and ``verify``: pass it, or pass the model as ``chain``).
        verify: Whether to compute each branch's FK error with Pinocchio.

    Raises:
        TargetError: the target is malformed, or φ cannot be met by a 2-DoF chain.
        SolverError: ``model`` is not the model of ``chain``.
    """
    chain, model = _chain_and_model(chain, model)
    tgt = check_target(target)
    pose = task_space_of(tgt).has_angle
    entry = CLOSED_FORMS[chain.compiled.topology]
    if verify and model is None:
        model = prepared_model(chain)
    if not pose and entry.position is None:
        return solve_family(chain, tgt, model=model, verify=verify)
    lengths = chain.compiled.lengths
    pose_fn = entry.pose if pose else None
    fn = pose_fn or entry.position
    assert fn is not None
    kind, std = fn(lengths, tgt)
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
        err = fk_error(model, q_arr, tgt) if verify and model is not None else float("nan")
        branches.append(Branch(label, q_arr, legal, err, reps_arr))
    note = ""
    if pose and entry.pose is None:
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


#: Models prepared by :func:`solve` for chains given without one, by chain value.
_PREPARED: dict[tuple[object, ...], ChainModel] = {}
#: Largest number of prepared models kept (the oldest goes first).
PREPARED_MAX = 16


def prepared_model(chain: Chain) -> ChainModel:
    """The chain's model, built once per chain value (``Chain.key``).

    ``solve(chain, p)`` with its defaults then costs the solve, not a model build.
    """
    key = chain.key
    model = _PREPARED.get(key)
    if model is None:
        if len(_PREPARED) >= PREPARED_MAX:
            _PREPARED.pop(next(iter(_PREPARED)))
        model = _PREPARED[key] = chain.build()
    return model


def _chain_and_model(
    chain: Chain | ChainModel, model: ChainModel | None
) -> tuple[Chain, ChainModel | None]:
    """``(chain, model)`` of :func:`solve`'s arguments, checked; SolverError on misuse."""
    if isinstance(chain, _ChainModel):
        return chain.chain, chain
    if not isinstance(chain, _Chain):
        raise SolverError(
            f"chain = {type(chain).__name__}: expected a Chain (load_chain) or its ChainModel "
            "(chain.build())",
            value=chain,
        )
    if model is not None and not isinstance(model, _ChainModel):
        raise SolverError(
            f"model = {type(model).__name__}: expected the chain's ChainModel (chain.build())",
            value=model,
        )
    if model is not None and model.chain is not chain and model.chain.joints != chain.joints:
        raise SolverError(
            f"model of chain {model.chain.name!r} given for chain {chain.name!r}: "
            "pass the model built from this chain (chain.build())"
        )
    return chain, model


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


def classify(model: ChainModel, targets: FloatArray) -> tuple[list[str], list[str]]:
    """Target class and legal labels (``;``-joined) of (N, 2 | 3) targets.

    The same answers as :func:`solve` target by target; the RRR family is
    classified for all targets at once (:func:`~rrr_family.family_intervals`).
    """
    chain = model.chain
    if targets.shape[1] == 2 and CLOSED_FORMS[chain.compiled.topology].position is None:
        from ikcompare.solvers.closed_form.family import ELBOWS, family_intervals

        fi = family_intervals(chain, targets[:, 0], targets[:, 1])
        exists = ~np.isnan(fi.arcs_lo).all(axis=1)
        legal = fi.legal.any(axis=(2, 3))  # (N, elbows)
        classes, labels = [], []
        for ex, row in zip(exists.tolist(), legal.tolist(), strict=True):
            names = [e for e, ok in zip(ELBOWS, row, strict=True) if ok]
            classes.append(FEASIBLE if names else LIMIT_BLOCKED if ex else UNREACHABLE)
            labels.append(";".join(names))
        return classes, labels
    topology = chain.compiled.topology
    if (topology, targets.shape[1]) in (("RR", 2), ("RRR", 3)) and len(targets):
        return _classify_wrist(chain, model, targets)
    sols = [solve(model, t, verify=False) for t in targets.tolist()]
    return [s.target_class for s in sols], [";".join(s.legal_labels) for s in sols]


#: Distance [m, rad] from every tolerance's edge (the workspace circles, the origin, a
#: joint limit) beyond which the vectorised RR answer is the scalar one for certain.
CLEAR = 1e-9


def _classify_wrist(
    chain: Chain, model: ChainModel, targets: FloatArray
) -> tuple[list[str], list[str]]:
    r""":func:`classify` of RR positions or RRR poses: vectorised, the scalar form near an edge.

    :func:`~ikcompare.solvers.closed_form.vectorized.rr_vectorized` gives both branches
    (the wrist centre's, for a pose) and whether each has a legal representative. Its
    formulas differ from :func:`rr_standard`'s by rounding (:math:`10^{-15}`), so a target
    is taken from it only where no decision is within :data:`CLEAR` of its threshold: the
    wrist centre's distance :math:`r` from both workspace circles and from the origin,
    and every joint angle of both branches from both limits (modulo :math:`2\pi`). Every
    other target (the boundary, the singular origin, a branch at a limit) is solved by
    :func:`solve`, so the answers are :func:`solve`'s, target by target (tested).
    """
    from ikcompare.solvers.closed_form.vectorized import rr_vectorized

    x, y = targets[:, 0], targets[:, 1]
    phi = targets[:, 2] if targets.shape[1] == 3 else None
    vb = rr_vectorized(chain, x, y, phi)
    l1, l2 = (float(v) for v in chain.lengths[:2])
    if phi is not None:
        l3 = float(chain.lengths[2])
        x, y = x - l3 * np.cos(phi), y - l3 * np.sin(phi)
    r = np.hypot(x, y)
    clear = (np.abs(r - (l1 + l2)) > CLEAR) & (np.abs(abs(l1 - l2) - r) > CLEAR) & (r > CLEAR)
    lower, upper = chain.lower, chain.upper
    for q in (vb.q_down, vb.q_up):
        for edge in (lower, upper):
            d = np.remainder(q - edge + np.pi, 2 * np.pi) - np.pi  # signed, modulo 2π
            clear &= np.all(np.abs(d) > CLEAR, axis=1)
    down = vb.reachable & vb.legal_down
    up = vb.reachable & vb.legal_up
    names = np.array(["", "elbow_down", "elbow_up", "elbow_down;elbow_up"], dtype=object)
    labels = names[down.astype(int) + 2 * up.astype(int)].tolist()
    classes = np.where(
        down | up, FEASIBLE, np.where(vb.reachable, LIMIT_BLOCKED, UNREACHABLE)
    ).tolist()
    for k in np.flatnonzero(~clear).tolist():
        sol = solve(model, targets[k].tolist(), verify=False)
        classes[k], labels[k] = sol.target_class, ";".join(sol.legal_labels)
    return classes, labels
