"""What the closed form returns: every exact solution of a target, as a sum type.

``Solutions = Branches | Family``:

* :class:`Branches`: finitely many solutions (RP, RR, RRR pose), each a
  labelled :class:`Branch`;
* :class:`Family`: a one-parameter self-motion family (RRR position-only),
  one :class:`FamilyBranch` per elbow sign, over the end-effector angle φ.

Both share what the comparison asks of them: the legal labels, the label a
configuration is nearest to, whether a configuration lands legally, and
starting points near each solution.

Target classes: ``feasible`` (some solution has a representative within
limits), ``limit_blocked`` (reachable, none within limits), ``unreachable``
(outside the workspace), ``singular`` (infinitely many solutions of a 2-DoF
chain). ``boundary`` flags coincident branches.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.arrays import FloatArray
from ikcompare.solvers.core.angles import TWO_PI

if TYPE_CHECKING:
    from ikcompare.models import Chain

Interval = tuple[float, float]

FEASIBLE = "feasible"
LIMIT_BLOCKED = "limit_blocked"
UNREACHABLE = "unreachable"
SINGULAR = "singular"
TARGET_CLASSES = (FEASIBLE, LIMIT_BLOCKED, UNREACHABLE, SINGULAR)
INFEASIBLE = (LIMIT_BLOCKED, UNREACHABLE)


def joint_distance(chain: Chain, a: FloatArray, b: FloatArray) -> float:
    """Euclidean joint distance [rad or m], revolute joints compared modulo 2π."""
    return _distance(chain.revolute, [float(v) for v in a], [float(v) for v in b])


def _distance(revolute: Sequence[bool], a: list[float], b: list[float]) -> float:
    """:func:`joint_distance` of plain floats (the same arithmetic, in the same order)."""
    total = 0.0
    remainder = math.remainder
    for rev, x, y in zip(revolute, a, b, strict=True):
        d = abs(remainder(x - y, TWO_PI)) if rev else abs(x - y)  # angle_distance, inlined
        total += d * d
    return math.sqrt(total)


def elbow_label(chain: Chain, q: FloatArray) -> str:
    r"""Elbow label of ``q`` from the sign of :math:`\sin\theta_2` (standard coordinates)."""
    theta = chain.plane.to_standard(np.asarray(q, dtype=np.float64), chain.revolute)
    s = math.sin(float(theta[1]))
    if abs(s) < 1e-9:
        return "straight" if math.cos(float(theta[1])) > 0 else "folded"
    return "elbow_down" if s > 0 else "elbow_up"


def elbow_labels(chain: Chain, q: FloatArray) -> np.ndarray:
    """(M,) :func:`elbow_label` of (M, n) configurations."""
    t2 = chain.plane.signs[1] * q[:, 1] + chain.plane.offsets[1]
    s, c = np.sin(t2), np.cos(t2)
    flat = np.where(c > 0, "straight", "folded")
    out: np.ndarray = np.where(
        np.abs(s) < 1e-9, flat, np.where(s > 0, "elbow_down", "elbow_up")
    ).astype(object)
    return out


@dataclass(slots=True)
class Branch:
    """One exact IK solution branch.

    Attributes:
        label: Branch label (``elbow_down``, ``elbow_up``, ``straight``,
            ``folded``, ``forward``, ``reverse``).
        q: Model joint coordinates [rad] or [m]: the legal representative
            nearest the principal values, or the principal values (angles in
            [-π, π]) when none is legal.
        within_limits: Whether some representative respects every joint limit.
        fk_error: Distance of Pinocchio's FK of ``q`` from the target (position
            [m], plus the wrapped angle error [rad] for pose targets); NaN if not verified.
        representatives: Every legal representative (joint-wise modulo 2π).
    """

    label: str
    q: FloatArray
    within_limits: bool
    fk_error: float = float("nan")
    representatives: tuple[FloatArray, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """JSON-ready entry of ``branches`` in ``solve --json``."""
        return {
            "label": self.label,
            "q": [float(v) for v in self.q],
            "within_limits": self.within_limits,
            "fk_error": float(self.fk_error),
            "representatives": [[float(v) for v in r] for r in self.representatives],
        }


@dataclass(frozen=True)
class FamilyBranch:
    """The self-motion family of one elbow sign.

    Attributes:
        elbow: ``elbow_down`` (sin θ2 > 0) or ``elbow_up`` (sin θ2 < 0).
        exists: φ intervals [rad] on which the family exists (ascending, may
            extend beyond [-π, π] to stay contiguous).
        legal: φ sub-intervals [rad] on which it respects every joint limit.
        representatives: One legal q per legal interval (at its middle).
        fk_errors: Pinocchio FK position error of each representative [m].
    """

    elbow: str
    exists: tuple[Interval, ...]
    legal: tuple[Interval, ...]
    representatives: tuple[FloatArray, ...]
    fk_errors: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """JSON-ready entry of ``family`` in ``solve --json``."""
        return {
            "elbow": self.elbow,
            "phi_exists": [list(iv) for iv in self.exists],
            "phi_legal": [list(iv) for iv in self.legal],
            "representatives": [
                {"phi": 0.5 * (iv[0] + iv[1]), "q": [float(v) for v in q], "fk_error": e}
                for iv, q, e in zip(self.legal, self.representatives, self.fk_errors, strict=True)
            ],
        }

    def contains(self, phi: float, tol: float = 1e-7, legal: bool = True) -> bool:
        """Whether angle ``phi`` [rad] lies (mod 2π) on a legal (or existing) interval."""
        for lo, hi in self.legal if legal else self.exists:
            shifted = lo + (phi - lo) % TWO_PI  # phi moved into [lo, lo + 2π)
            if shifted <= hi + tol or (lo - phi) % TWO_PI <= tol:
                return True
        return False


@dataclass(slots=True)
class Branches:
    """Finitely many exact solutions of one target.

    Attributes:
        target: The target, (x, y) [m] or (x, y, φ) [m, m, rad].
        target_class: One of :data:`TARGET_CLASSES`.
        boundary: Whether branches coincide (workspace boundary).
        branches: The branches, in or out of limits.
        note: Extra statement (e.g. the free joint of a singular target).
    """

    target: tuple[float, ...]
    target_class: str
    boundary: bool
    branches: tuple[Branch, ...]
    note: str = ""

    @property
    def legal_labels(self) -> tuple[str, ...]:
        """Labels of the branches with a representative within limits."""
        return tuple(b.label for b in self.branches if b.within_limits)

    @property
    def legal(self) -> list[Branch]:
        """Branches with a representative within limits."""
        return [b for b in self.branches if b.within_limits]

    @property
    def labels(self) -> list[str]:
        """Labels of every branch."""
        return [b.label for b in self.branches]

    @property
    def count(self) -> int:
        """Number of branches."""
        return len(self.branches)

    def branch(self, label: str) -> Branch:
        """The branch labelled ``label`` (KeyError if absent)."""
        for b in self.branches:
            if b.label == label:
                return b
        raise KeyError(label)

    def nearest(self, chain: Chain, q: FloatArray) -> tuple[str | None, float]:
        """Label of, and joint distance to, the branch nearest ``q`` (None if none)."""
        best: tuple[str | None, float] = (None, math.inf)
        rev = chain.compiled.revolute
        plain = isinstance(q, np.ndarray) and q.dtype == np.float64
        qa = q.tolist() if plain else [float(v) for v in q]
        if len(qa) == 2:  # _distance written out (the same arithmetic, in the same order)
            (a0, a1), (r0, r1), rem = qa, rev, math.remainder
            for b in self.branches:
                b0, b1 = b.q.tolist()
                d0 = abs(rem(a0 - b0, TWO_PI)) if r0 else abs(a0 - b0)
                d1 = abs(rem(a1 - b1, TWO_PI)) if r1 else abs(a1 - b1)
                d = math.sqrt(0.0 + d0 * d0 + d1 * d1)
                if d < best[1]:
                    best = (b.label, d)
            return best
        for b in self.branches:
            d = _distance(rev, qa, b.q.tolist())
            if d < best[1]:
                best = (b.label, d)
        return best

    def nearest_labels(self, chain: Chain, q: FloatArray) -> np.ndarray:
        """(M,) :meth:`nearest` labels of (M, n) configurations, vectorised ("" if none)."""
        if not self.branches:
            return np.full(q.shape[0], "", dtype=object)
        rev = np.array(chain.revolute)
        dists = []
        for b in self.branches:
            d = q - b.q
            d = np.where(rev, np.abs(np.remainder(d + math.pi, TWO_PI) - math.pi), np.abs(d))
            dists.append(np.sqrt(np.einsum("ij,ij->i", d, d)))
        labels = np.array([b.label for b in self.branches], dtype=object)
        out: np.ndarray = labels[np.argmin(np.stack(dists, axis=1), axis=1)]
        return out

    def lands_legally(self, label: str | None, phi: float, tol: float) -> bool:
        """Whether a result labelled ``label`` is on a legal branch (``phi`` unused)."""
        return label in self.legal_labels

    def starts(self) -> list[tuple[str, FloatArray]]:
        """``(label, q)`` of each branch, to start near."""
        return [(b.label, b.q) for b in self.branches]

    def to_json(self) -> dict[str, object]:
        """The ``branches`` entry of ``solve --json``."""
        return {"branches": [b.to_dict() for b in self.branches]}


@dataclass(slots=True)
class Family:
    """The exact solution set of a redundant target: a family over φ per elbow.

    Attributes:
        target: The target (x, y) [m].
        target_class: One of :data:`TARGET_CLASSES` (never ``singular``).
        boundary: Whether the family shrinks to single φ values (workspace boundary).
        family: One :class:`FamilyBranch` per elbow sign.
        note: What the family is.
    """

    target: tuple[float, ...]
    target_class: str
    boundary: bool
    family: tuple[FamilyBranch, ...]
    note: str = ""

    @property
    def legal_labels(self) -> tuple[str, ...]:
        """Elbows with at least one legal φ interval."""
        return tuple(f.elbow for f in self.family if f.legal)

    @property
    def count(self) -> int:
        """Number of elbow families."""
        return len(self.family)

    def nearest(self, chain: Chain, q: FloatArray) -> tuple[str | None, float]:
        """The elbow label of ``q`` (every q of the family lies on it: distance 0)."""
        return elbow_label(chain, q), 0.0

    def nearest_labels(self, chain: Chain, q: FloatArray) -> np.ndarray:
        """(M,) elbow labels of (M, n) configurations, vectorised (:func:`elbow_label`)."""
        return elbow_labels(chain, q)

    def lands_legally(self, label: str | None, phi: float, tol: float) -> bool:
        """Whether (elbow ``label``, end-effector angle ``phi``) lies on a legal interval."""
        return any(f.elbow == label and f.contains(phi, tol=tol) for f in self.family)

    def starts(self) -> list[tuple[str, FloatArray]]:
        """``(elbow, q)`` of the first legal representative of each elbow, to start near."""
        return [(f.elbow, f.representatives[0]) for f in self.family if f.representatives]

    def to_json(self) -> dict[str, object]:
        """The ``family`` entry of ``solve --json``."""
        return {"family": [f.to_dict() for f in self.family]}


Solutions = Branches | Family
