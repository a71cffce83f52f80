r"""The exact solution set of an RRR arm for a position target: a family over φ, in closed form.

For a target :math:`p = (x, y)` at distance :math:`r` and angle :math:`\beta`,
each end-effector angle :math:`\varphi` [rad] gives the wrist centre
:math:`w(\varphi) = p - l_3 u(\varphi)`, :math:`u(\alpha) = (\cos\alpha, \sin\alpha)`, with

.. math:: |w|^2 = r^2 + l_3^2 - 2 r l_3 \cos(\varphi - \beta),

and an RR problem that has a solution iff :math:`(l_1 - l_2)^2 \le |w|^2 \le
(l_1 + l_2)^2`: the family *exists* on at most two φ arcs. On each arc and
for each elbow sign the joint angles :math:`\theta(\varphi)` are continuous,
so legality can change only where some joint crosses one of its bounds
:math:`b` (an angle, in standard coordinates :math:`\theta = s q + o`). Each
crossing is one equation :math:`A \cos(\varphi - \delta) = C`, at most two roots:

* **joint 2 at b**: :math:`|w|^2 = l_1^2 + l_2^2 + 2 l_1 l_2 \cos b`, so
  :math:`2 r l_3 \cos(\varphi - \beta) = r^2 + l_3^2 - l_1^2 - l_2^2 - 2 l_1 l_2 \cos b`;
* **joint 1 at b**: the elbow is :math:`E = l_1 u(b)` and :math:`|w - E| = l_2`;
  with :math:`d = p - E = D\,u(\delta)`:
  :math:`2 l_3 D \cos(\varphi - \delta) = D^2 + l_3^2 - l_2^2`;
* **joint 3 at b**: the last two links are :math:`R(\varphi) f`,
  :math:`f = l_2 u(-b) + l_3 u(0) = F u(\gamma)`, and :math:`|p - R(\varphi) f| = l_1`:
  :math:`2 r F \cos(\varphi + \gamma - \beta) = r^2 + F^2 - l_1^2`.

The roots and the arc ends cut each arc into pieces on which no joint crosses
a bound; each piece is decided at its midpoint by the joint margins
:math:`m_i = h_i - |\operatorname{wrap}(q_i - c_i)|` (:math:`c_i, h_i` the centre
and half-width of the range; full-circle joints always legal), and adjacent
legal pieces merge. Extra cuts (a root of the other elbow) are harmless; no
crossing can be missed, however narrow the legal piece. Vectorised over targets
(:func:`family_intervals`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.solvers.closed_form.family_scalar import (
    constant_intervals,
    family_constants,
    representative,
)
from ikcompare.solvers.closed_form.solutions import (
    FEASIBLE,
    LIMIT_BLOCKED,
    UNREACHABLE,
    Family,
    FamilyBranch,
    FloatArray,
    Interval,
)
from ikcompare.solvers.core.angles import TWO_PI

if TYPE_CHECKING:
    from ikcompare.models import Chain, ChainModel

#: Slack on the cosine bounds of the existence arcs, so that targets on the
#: outer or inner workspace circle (a single φ) are not called unreachable.
COS_TOL = 1e-12
ELBOWS = ("elbow_down", "elbow_up")
#: Targets per block of :func:`family_intervals` (bounded memory).
BLOCK = 8192


def existence_arcs(r: float, beta: float, l1: float, l2: float, l3: float) -> list[Interval]:
    """φ intervals [rad] on which the wrist centre is RR-reachable (one target)."""
    lo, hi = existence_arcs_vectorized(np.array([r]), np.array([beta]), l1, l2, l3)
    return [(float(a), float(b)) for a, b in zip(lo[0], hi[0], strict=True) if not math.isnan(a)]


def existence_arcs_vectorized(
    r: FloatArray, beta: FloatArray, l1: float, l2: float, l3: float
) -> tuple[FloatArray, FloatArray]:
    """(N, 2) lower and upper ends of each target's existence arcs [rad], NaN where absent."""
    total = l1 + l2 + l3
    with np.errstate(divide="ignore", invalid="ignore"):
        cmin = (r * r + l3 * l3 - (l1 + l2) ** 2) / (2.0 * r * l3)
        cmax = (r * r + l3 * l3 - (l1 - l2) ** 2) / (2.0 * r * l3)
    a_out = np.arccos(np.clip(cmin, -1.0, 1.0))  # |ψ| <= a_out
    a_in = np.arccos(np.clip(cmax, -1.0, 1.0))  # |ψ| >= a_in
    none = (
        (r > total + 1e-9 * total)
        | (cmin > 1.0 + COS_TOL)
        | (cmax < -1.0 - COS_TOL)
        | (cmin > cmax + COS_TOL)
    )
    lo = np.full((r.size, 2), np.nan)
    hi = np.full((r.size, 2), np.nan)
    full = (a_in <= 0.0) & (a_out >= math.pi)
    outer = (a_in <= 0.0) & ~full
    inner = (a_out >= math.pi) & ~full
    two = ~(full | outer | inner)
    lo[:, 0] = np.select(
        [full, outer, inner, two], [beta - math.pi, beta - a_out, beta + a_in, beta - a_out]
    )
    hi[:, 0] = np.select(
        [full, outer, inner, two], [beta + math.pi, beta + a_out, beta + TWO_PI - a_in, beta - a_in]
    )
    lo[:, 1] = np.where(two, beta + a_in, np.nan)
    hi[:, 1] = np.where(two, beta + a_out, np.nan)
    origin = r < 1e-12
    if origin.any():  # |w| = l3 for every φ: all or nothing
        ok = abs(l1 - l2) <= l3 <= l1 + l2
        lo[origin, 0] = -math.pi if ok else np.nan
        hi[origin, 0] = math.pi if ok else np.nan
        lo[origin, 1] = hi[origin, 1] = np.nan
        none = none & ~origin
    lo[none] = np.nan
    hi[none] = np.nan
    return lo, hi


class FamilyEval:
    """q(φ) and the limit margin of one elbow sign, vectorised over φ.

    ``x``, ``y`` [m] are floats (one target) or (N, 1) arrays (N targets,
    broadcast against φ of shape (N, K)).
    """

    def __init__(
        self, chain: Chain, x: float | FloatArray, y: float | FloatArray, elbow: str
    ) -> None:
        """The family of ``elbow`` for target(s) (x, y) of ``chain``."""
        self.x, self.y = x, y
        self.l1, self.l2, self.l3 = (float(v) for v in chain.lengths)
        self.sign = 1.0 if elbow == "elbow_down" else -1.0
        pl = chain.plane
        self.s = np.array(pl.signs)
        self.o = np.array(pl.offsets)
        lo, hi = chain.lower, chain.upper
        self.mid = 0.5 * (lo + hi)
        self.half = 0.5 * (hi - lo)
        self.full = np.array(chain.full_circle)

    def q(self, phi: FloatArray) -> FloatArray:
        """Model q (…×3) at end-effector angles ``phi``; NaN where the family does not exist."""
        l1, l2, l3 = self.l1, self.l2, self.l3
        wx = self.x - l3 * np.cos(phi)
        wy = self.y - l3 * np.sin(phi)
        c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        c2 = np.where(np.abs(c2) <= 1.0 + 1e-12, np.clip(c2, -1.0, 1.0), np.nan)
        s2 = self.sign * np.sqrt(1.0 - c2 * c2)
        k1 = l1 + l2 * c2
        k2 = l2 * s2
        t1 = np.arctan2(wy * k1 - wx * k2, wx * k1 + wy * k2)
        t2 = np.arctan2(s2, c2)
        t3 = phi - t1 - t2
        theta = np.stack([t1, t2, t3], axis=-1)
        q = self.s * (theta - self.o)
        out: FloatArray = np.remainder(q + math.pi, TWO_PI) - math.pi
        return out

    def margin(self, phi: FloatArray) -> FloatArray:
        """Smallest joint-limit margin [rad] at each φ (negative: outside the limits)."""
        q = self.q(phi)
        dist = np.abs(np.remainder(q - self.mid + math.pi, TWO_PI) - math.pi)
        m = np.where(self.full, np.inf, self.half - dist)
        out = np.min(m, axis=-1)
        res: FloatArray = np.where(np.isnan(out), -np.inf, out)
        return res


def _roots(amp: FloatArray, rhs: FloatArray, delta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The two roots δ ± acos(C / A) of A cos(φ - δ) = C [rad], NaN where there are none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = rhs / amp
    ok = (amp > 1e-15) & (np.abs(ratio) <= 1.0)
    a = np.arccos(np.where(ok, ratio, 0.0))
    return np.where(ok, delta + a, np.nan), np.where(ok, delta - a, np.nan)


def crossing_roots(chain: Chain, x: FloatArray, y: FloatArray) -> FloatArray:
    """(N, K) every φ [rad] at which some joint of some elbow sits on a bound (NaN padding)."""
    l1, l2, l3 = (float(v) for v in chain.lengths)
    r = np.hypot(x, y)
    beta = np.arctan2(y, x)
    signs, offsets = chain.plane.signs, chain.plane.offsets
    out: list[FloatArray] = []
    for i in range(3):
        if chain.full_circle[i]:
            continue
        for bound in (float(chain.lower[i]), float(chain.upper[i])):
            b = signs[i] * bound + offsets[i]  # the bound as a standard angle
            if i == 1:
                amp = 2.0 * r * l3
                rhs = r * r + l3 * l3 - l1 * l1 - l2 * l2 - 2.0 * l1 * l2 * math.cos(b)
                delta = beta
            elif i == 0:
                dx, dy = x - l1 * math.cos(b), y - l1 * math.sin(b)
                dist = np.hypot(dx, dy)
                amp = 2.0 * l3 * dist
                rhs = dist * dist + l3 * l3 - l2 * l2
                delta = np.arctan2(dy, dx)
            else:
                fx, fy = l2 * math.cos(b) + l3, -l2 * math.sin(b)
                f = math.hypot(fx, fy)
                amp = 2.0 * r * f
                rhs = r * r + f * f - l1 * l1
                delta = beta - math.atan2(fy, fx)
            out.extend(_roots(amp, rhs, delta))
    if not out:
        return np.empty((x.size, 0))
    return np.stack(out, axis=1)


@dataclass(frozen=True)
class FamilyIntervals:
    """The pieces of N targets' existence arcs, and which are legal per elbow.

    Attributes:
        cuts: (N, 2 arcs, K + 2) ascending piece boundaries [rad] per arc
            (the arc's ends and the roots inside it; NaN rows for a missing arc).
        legal: (N, 2 elbows, 2 arcs, K + 1) whether each piece is legal
            (False for empty pieces and missing arcs).
        arcs_lo, arcs_hi: (N, 2) the existence arcs [rad], NaN where absent.
    """

    cuts: FloatArray
    legal: np.ndarray
    arcs_lo: FloatArray
    arcs_hi: FloatArray

    def intervals(self, i: int, elbow: int) -> list[Interval]:
        """Target ``i``'s legal φ intervals [rad] of elbow index ``elbow`` (pieces merged)."""
        out: list[Interval] = []
        for k in range(2):
            lo, hi = self.arcs_lo[i, k], self.arcs_hi[i, k]
            if math.isnan(lo):
                continue
            cuts = self.cuts[i, k]
            legal = self.legal[i, elbow, k]
            mine: list[list[float]] = []
            for j in np.nonzero(legal)[0].tolist():
                a, b = float(cuts[j]), float(cuts[j + 1])
                if mine and mine[-1][1] == a:
                    mine[-1][1] = b
                else:
                    mine.append([a, b])
            full = hi - lo >= TWO_PI - 1e-12
            if full and len(mine) > 1 and mine[0][0] == lo and mine[-1][1] == hi:
                first = mine.pop(0)  # legal across the arc's seam: one interval
                mine[-1][1] = first[1] + TWO_PI
            out.extend((a, b) for a, b in mine)
        return out

    def exists(self, i: int) -> list[Interval]:
        """Target ``i``'s existence arcs [rad]."""
        return [
            (float(self.arcs_lo[i, k]), float(self.arcs_hi[i, k]))
            for k in range(2)
            if not math.isnan(self.arcs_lo[i, k])
        ]


def family_intervals(chain: Chain, x: FloatArray, y: FloatArray) -> FamilyIntervals:
    """The exact legal pieces of N RRR position targets (arrays ``x``, ``y`` [m])."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    y = np.atleast_1d(np.asarray(y, dtype=np.float64))
    if x.size <= BLOCK:
        return _intervals_block(chain, x, y)
    parts = [
        _intervals_block(chain, x[s : s + BLOCK], y[s : s + BLOCK]) for s in range(0, x.size, BLOCK)
    ]
    return FamilyIntervals(
        np.concatenate([p.cuts for p in parts]),
        np.concatenate([p.legal for p in parts]),
        np.concatenate([p.arcs_lo for p in parts]),
        np.concatenate([p.arcs_hi for p in parts]),
    )


def _intervals_block(chain: Chain, x: FloatArray, y: FloatArray) -> FamilyIntervals:
    l1, l2, l3 = (float(v) for v in chain.lengths)
    lo, hi = existence_arcs_vectorized(np.hypot(x, y), np.arctan2(y, x), l1, l2, l3)
    roots = crossing_roots(chain, x, y)
    n, k = roots.shape
    cuts = np.full((n, 2, k + 2), np.nan)
    for a in range(2):
        base = lo[:, a : a + 1]
        top = hi[:, a : a + 1]
        shifted = base + np.remainder(roots - base, TWO_PI)
        inside = (shifted > base) & (shifted < top)
        shifted = np.where(inside, shifted, top)  # outside roots give empty pieces at the end
        cuts[:, a, 0] = lo[:, a]
        cuts[:, a, 1 : k + 1] = np.sort(shifted, axis=1)
        cuts[:, a, k + 1] = hi[:, a]
    mids = 0.5 * (cuts[..., :-1] + cuts[..., 1:])  # (N, 2, K + 1)
    nonempty = cuts[..., 1:] > cuts[..., :-1]
    single = (cuts[..., -1] == cuts[..., 0])[..., None] & (np.arange(k + 1) == 0)
    where = np.nonzero(nonempty | single)
    legal = np.zeros((n, 2, 2, k + 1), dtype=bool)
    ok = _legal_both(chain, x[where[0]], y[where[0]], mids[where])
    for e in range(2):
        legal[(where[0], np.full(where[0].size, e), where[1], where[2])] = ok[e]
    return FamilyIntervals(cuts, legal, lo, hi)


def _legal_both(chain: Chain, x: FloatArray, y: FloatArray, phi: FloatArray) -> list[np.ndarray]:
    """Whether each (x, y, φ) is legal for elbow_down and elbow_up (margin ≥ 0)."""
    l1, l2, l3 = (float(v) for v in chain.lengths)
    wx = x - l3 * np.cos(phi)
    wy = y - l3 * np.sin(phi)
    c2 = (wx * wx + wy * wy - (l1 * l1 + l2 * l2)) * (1.0 / (2.0 * l1 * l2))
    exists = np.abs(c2) <= 1.0 + 1e-12
    c2 = np.clip(c2, -1.0, 1.0)
    s2 = np.sqrt(1.0 - c2 * c2)
    k1 = l1 + l2 * c2
    a = wy * k1
    b = wx * k1
    t2 = np.arctan2(s2, c2)
    lo, hi, full = chain.lower, chain.upper, chain.full_circle
    signs, offsets = chain.plane.signs, chain.plane.offsets
    out = []
    for sign in (1.0, -1.0):
        k2 = sign * l2 * s2
        t1 = np.arctan2(a - wx * k2, b + wy * k2)
        thetas = (t1, sign * t2, phi - t1 - sign * t2)
        ok = exists.copy()
        for i in range(3):
            if full[i]:
                continue
            mid = 0.5 * (lo[i] + hi[i])
            qi = signs[i] * (thetas[i] - offsets[i])
            dist = np.abs(np.remainder(qi - mid + math.pi, TWO_PI) - math.pi)
            ok &= dist <= 0.5 * (hi[i] - lo[i])
        out.append(ok)
    return out


def solve_family(
    chain: Chain,
    target: tuple[float, ...],
    model: ChainModel | None = None,
    verify: bool = True,
) -> Family:
    """The self-motion family of an RRR position target (x, y) [m].

    One target is done in plain floats (:mod:`family_scalar`, the same arcs,
    roots and pieces as :func:`family_intervals`); each legal interval's
    representative is q at its middle, moved to its legal representative.
    """
    x, y = float(target[0]), float(target[1])
    k = family_constants(chain)
    arcs, legal_by_elbow = constant_intervals(k, x, y)
    if verify and model is None:
        model = chain.build()
    arcs_t = tuple(arcs)
    fams = []
    for e, elbow in enumerate(ELBOWS):
        legal = legal_by_elbow[e]
        down = e == 0
        reps = tuple([np.array(representative(k, x, y, 0.5 * (lo + hi), down)) for lo, hi in legal])
        if verify and model is not None:
            errs = []
            for q in reps:
                fx, fy, _ = model.fk(q)
                errs.append(math.hypot(fx - x, fy - y))
        else:
            errs = [math.nan] * len(reps)
        fams.append(FamilyBranch(elbow, arcs_t, tuple(legal), reps, tuple(errs)))
    if not arcs:
        cls = UNREACHABLE
    elif any(f.legal for f in fams):
        cls = FEASIBLE
    else:
        cls = LIMIT_BLOCKED
    note = "position target on a 3-DoF chain: one-parameter family over phi per elbow sign"
    boundary = any(hi - lo < 1e-9 for lo, hi in arcs)
    if boundary:
        note += "; on the workspace boundary the family shrinks to single phi values"
    return Family(target, cls, boundary, tuple(fams), note)
