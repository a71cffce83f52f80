r"""The RRR family of one position target in plain floats: the arcs, roots and pieces of family.

:func:`~ikcompare.solvers.closed_form.family.family_intervals` classifies many
targets at once with numpy; for one target its array set-up costs far more than
the arithmetic (about 1 ms against tens of µs). This module does the same
steps on Python floats, in the same order and with the same formulas:

1. the existence arcs of the wrist centre (:math:`(l_1 - l_2)^2 \le |w(\varphi)|^2
   \le (l_1 + l_2)^2`, :math:`|w|^2 = r^2 + l_3^2 - 2 r l_3 \cos(\varphi - \beta)`);
2. every bound crossing :math:`A\cos(\varphi - \delta) = C` of every bounded
   joint, shifted into each arc (:math:`\delta \pm \arccos(C/A)`);
3. each non-empty piece between consecutive cuts decided at its midpoint, for
   both elbows, by the joint margins; adjacent legal pieces merged, and a
   full-circle arc's first and last legal pieces joined across its seam.

The results equal the vectorised ones (the tests compare them on random
chains and targets, boundary and origin targets included). The chain's
constants (bounds as standard angles, the joint-1 elbow points, the joint-3
link sums) are computed once per chain value (``Chain.key``).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ikcompare.models.tolerances import LIMIT_TOL
from ikcompare.solvers.closed_form.solutions import Interval
from ikcompare.solvers.core.angles import TWO_PI, nearest_representative, revolute_representatives

if TYPE_CHECKING:
    from ikcompare.models import Chain

#: Slack on the cosine bounds of the existence arcs (as :data:`family.COS_TOL`).
COS_TOL = 1e-12
#: Largest number of chains whose constants are kept (the oldest goes first).
CONSTANTS_MAX = 32


@dataclass(frozen=True)
class FamilyConstants:
    """One RRR chain's numbers for :func:`legal_intervals` (lengths [m], angles [rad]).

    Attributes:
        l1, l2, l3: Link lengths.
        crossings: Per bounded joint bound, ``(joint, a, b)``: joint 2 → ``(1,
            -2 l1 l2 cos b, 0)`` the constant part of C; joint 1 → ``(0, l1 cos b,
            l1 sin b)`` the elbow point E; joint 3 → ``(2, F, atan2(f_y, f_x))``.
        bounded: Per joint ``(index, sign, offset, mid, half)`` of the joints with limits.
        joints: Per joint ``(sign, offset, lower, upper)`` (the plane map and the limits).
        box: Per joint ``(sign, offset, mid, half)`` when all three have limits, else None
            (the fast path of the margin test).
        windows: Per joint ``(lower, upper, lower - LIMIT_TOL, upper + LIMIT_TOL)``.
        sq1, sq2, sq3: :math:`l_1^2, l_2^2, l_3^2` [m²]; ``sum12``: :math:`l_1^2 + l_2^2`;
            ``twice12``: :math:`2 l_1 l_2` [m²], and ``inv12`` its reciprocal, each
            rounded as the formulas that use them round them.
    """

    l1: float
    l2: float
    l3: float
    crossings: tuple[tuple[int, float, float], ...]
    bounded: tuple[tuple[int, float, float, float, float], ...]
    joints: tuple[tuple[float, float, float, float], ...]
    box: tuple[tuple[float, float, float, float], ...] | None
    windows: tuple[tuple[float, float, float, float], ...]
    sq1: float
    sq2: float
    sq3: float
    sum12: float
    twice12: float
    inv12: float


_CONSTANTS: dict[tuple[object, ...], FamilyConstants] = {}


def family_constants(chain: Chain) -> FamilyConstants:
    """The chain's :class:`FamilyConstants`, computed once per chain value."""
    key = chain.key
    got = _CONSTANTS.get(key)
    if got is not None:
        return got
    l1, l2, l3 = (float(v) for v in chain.lengths)
    signs, offsets = chain.plane.signs, chain.plane.offsets
    crossings: list[tuple[int, float, float]] = []
    bounded: list[tuple[int, float, float, float, float]] = []
    for i in range(3):
        if chain.full_circle[i]:
            continue
        lo, hi = float(chain.lower[i]), float(chain.upper[i])
        bounded.append((i, float(signs[i]), float(offsets[i]), 0.5 * (lo + hi), 0.5 * (hi - lo)))
        for bound in (lo, hi):
            b = signs[i] * bound + offsets[i]
            if i == 1:
                crossings.append((1, 2.0 * l1 * l2 * math.cos(b), 0.0))
            elif i == 0:
                crossings.append((0, l1 * math.cos(b), l1 * math.sin(b)))
            else:
                fx, fy = l2 * math.cos(b) + l3, -l2 * math.sin(b)
                crossings.append((2, math.hypot(fx, fy), math.atan2(fy, fx)))
    joints = tuple(
        (float(signs[i]), float(offsets[i]), float(chain.lower[i]), float(chain.upper[i]))
        for i in range(3)
    )
    box = tuple(b[1:] for b in bounded) if len(bounded) == 3 else None
    windows = tuple((lo, hi, lo - LIMIT_TOL, hi + LIMIT_TOL) for _, _, lo, hi in joints)
    twice12 = 2.0 * l1 * l2
    got = FamilyConstants(
        l1, l2, l3, tuple(crossings), tuple(bounded), joints, box, windows,
        l1 * l1, l2 * l2, l3 * l3, l1 * l1 + l2 * l2, twice12, 1.0 / twice12,
    )  # fmt: skip
    if len(_CONSTANTS) >= CONSTANTS_MAX:
        _CONSTANTS.pop(next(iter(_CONSTANTS)))
    _CONSTANTS[key] = got
    return got


def existence_arcs(r: float, beta: float, l1: float, l2: float, l3: float) -> list[Interval]:
    """φ intervals [rad] on which the wrist centre is RR-reachable, ascending (at most two)."""
    total = l1 + l2 + l3
    if r < 1e-12:  # |w| = l3 for every φ: all or nothing
        return [(-math.pi, math.pi)] if abs(l1 - l2) <= l3 <= l1 + l2 else []
    cmin = (r * r + l3 * l3 - (l1 + l2) ** 2) / (2.0 * r * l3)
    cmax = (r * r + l3 * l3 - (l1 - l2) ** 2) / (2.0 * r * l3)
    if (
        r > total + 1e-9 * total
        or cmin > 1.0 + COS_TOL
        or cmax < -1.0 - COS_TOL
        or cmin > cmax + COS_TOL
    ):
        return []
    a_out = math.acos(min(max(cmin, -1.0), 1.0))  # |ψ| <= a_out
    a_in = math.acos(min(max(cmax, -1.0), 1.0))  # |ψ| >= a_in
    if a_in <= 0.0 and a_out >= math.pi:
        return [(beta - math.pi, beta + math.pi)]
    if a_in <= 0.0:
        return [(beta - a_out, beta + a_out)]
    if a_out >= math.pi:
        return [(beta + a_in, beta + TWO_PI - a_in)]
    return [(beta - a_out, beta - a_in), (beta + a_in, beta + a_out)]


def crossing_roots(k: FamilyConstants, x: float, y: float) -> list[float]:
    """Every φ [rad] at which some joint of some elbow sits on a bound (at most 12)."""
    l3 = k.l3
    r = math.hypot(x, y)
    beta = math.atan2(y, x)
    rr = r * r
    base2 = rr + k.sq3 - k.sq1 - k.sq2  # joint 2's C before its bound's part
    amp2 = 2.0 * r * l3
    out: list[float] = []
    for joint, a, b in k.crossings:
        if joint == 1:
            amp, rhs, delta = amp2, base2 - a, beta
        elif joint == 0:
            dx, dy = x - a, y - b
            dist = math.hypot(dx, dy)
            amp = 2.0 * l3 * dist
            rhs = dist * dist + k.sq3 - k.sq2
            delta = math.atan2(dy, dx)
        else:
            amp = 2.0 * r * a
            rhs = rr + a * a - k.sq1
            delta = beta - b
        if amp > 1e-15:
            ratio = rhs / amp
            if abs(ratio) <= 1.0:
                c = math.acos(ratio)
                out.append(delta + c)
                out.append(delta - c)
    return out


def legal_at(k: FamilyConstants, x: float, y: float, phi: float) -> tuple[bool, bool]:
    """Whether (x, y, φ) is legal for elbow_down and for elbow_up (every margin ≥ 0)."""
    l3 = k.l3
    wx = x - l3 * math.cos(phi)
    wy = y - l3 * math.sin(phi)
    c2 = (wx * wx + wy * wy - k.sum12) * k.inv12
    if not abs(c2) <= 1.0 + 1e-12:
        return False, False
    if c2 > 1.0:  # clipped into [-1, 1]
        c2 = 1.0
    elif c2 < -1.0:
        c2 = -1.0
    s2 = math.sqrt(1.0 - c2 * c2)
    k1 = k.l1 + k.l2 * c2
    a, b = wy * k1, wx * k1
    t2 = math.atan2(s2, c2)
    k2 = k.l2 * s2
    t1 = math.atan2(a - wx * k2, b + wy * k2)
    u1 = math.atan2(a + wx * k2, b - wy * k2)
    box = k.box
    if box is None:
        return (
            _inside(k.bounded, t1, t2, phi - t1 - t2),
            _inside(k.bounded, u1, -t2, phi - u1 + t2),
        )
    # all three bounded: the margins written out (the same tests as _inside)
    (g1, o1, m1, h1), (g2, o2, m2, h2), (g3, o3, m3, h3) = box
    pi = math.pi
    down = (
        abs((g1 * (t1 - o1) - m1 + pi) % TWO_PI - pi) <= h1
        and abs((g2 * (t2 - o2) - m2 + pi) % TWO_PI - pi) <= h2
        and abs((g3 * (phi - t1 - t2 - o3) - m3 + pi) % TWO_PI - pi) <= h3
    )
    up = (
        abs((g1 * (u1 - o1) - m1 + pi) % TWO_PI - pi) <= h1
        and abs((g2 * (-t2 - o2) - m2 + pi) % TWO_PI - pi) <= h2
        and abs((g3 * (phi - u1 + t2 - o3) - m3 + pi) % TWO_PI - pi) <= h3
    )
    return down, up


def _inside(bounded: tuple[tuple[int, float, float, float, float], ...], *theta: float) -> bool:
    """Whether standard angles θ [rad] lie within every bounded joint's range."""
    pi = math.pi
    for i, s, o, mid, half in bounded:
        if not abs((s * (theta[i] - o) - mid + pi) % TWO_PI - pi) <= half:
            return False
    return True


def _arc_pieces(
    k: FamilyConstants, x: float, y: float, lo: float, hi: float, roots: list[float]
) -> tuple[list[list[float]], list[list[float]]]:
    """Per elbow, the merged legal pieces [rad] of the arc [lo, hi] (a single φ if lo = hi)."""
    inside = sorted([s for v in roots if lo < (s := lo + (v - lo) % TWO_PI) < hi])
    cuts = [lo, *inside, hi]
    down: list[list[float]] = []
    up: list[list[float]] = []
    for a, b in itertools.pairwise(cuts):
        if b <= a and lo != hi:
            continue  # a repeated root: an empty piece
        ok_down, ok_up = legal_at(k, x, y, 0.5 * (a + b))
        if ok_down:  # extend the elbow's last piece when it ends here, else a new one
            if down and down[-1][1] == a:
                down[-1][1] = b
            else:
                down.append([a, b])
        if ok_up:
            if up and up[-1][1] == a:
                up[-1][1] = b
            else:
                up.append([a, b])
    mine = (down, up)
    if hi - lo >= TWO_PI - 1e-12:
        for m in mine:
            if len(m) > 1 and m[0][0] == lo and m[-1][1] == hi:
                first = m.pop(0)  # legal across the arc's seam: one interval
                m[-1][1] = first[1] + TWO_PI
    return mine


def legal_intervals(
    chain: Chain, x: float, y: float
) -> tuple[list[Interval], tuple[list[Interval], list[Interval]]]:
    """The existence arcs and, per elbow (down, up), the legal φ intervals [rad] of (x, y) [m]."""
    return constant_intervals(family_constants(chain), x, y)


def constant_intervals(
    k: FamilyConstants, x: float, y: float
) -> tuple[list[Interval], tuple[list[Interval], list[Interval]]]:
    """:func:`legal_intervals` on the chain's constants."""
    arcs = existence_arcs(math.hypot(x, y), math.atan2(y, x), k.l1, k.l2, k.l3)
    roots = crossing_roots(k, x, y)
    down: list[Interval] = []
    up: list[Interval] = []
    for lo, hi in arcs:
        d, u = _arc_pieces(k, x, y, lo, hi, roots)
        down += [(a, b) for a, b in d]
        up += [(a, b) for a, b in u]
    return arcs, (down, up)


def family_q(chain: Chain, x: float, y: float, phi: float, elbow_down: bool) -> list[float]:
    """Model q [rad] of one elbow at end-effector angle φ (principal values; NaN if absent)."""
    return _principal_q(family_constants(chain), x, y, phi, elbow_down)


def _principal_q(k: FamilyConstants, x: float, y: float, phi: float, down: bool) -> list[float]:
    r"""One elbow's principal q [rad] at φ (NaN if absent).

    Wrist :math:`w = p - l_3 (\cos\varphi, \sin\varphi)`, :math:`c_2 = (|w|^2 -
    l_1^2 - l_2^2) / 2 l_1 l_2`, :math:`s_2 = \pm\sqrt{1 - c_2^2}` (+ for elbow_down),
    :math:`\theta_2 = \operatorname{atan2}(s_2, c_2)`, :math:`\theta_1 =
    \operatorname{atan2}(w_y k_1 - w_x k_2, w_x k_1 + w_y k_2)` with :math:`k_1 = l_1 +
    l_2 c_2`, :math:`k_2 = l_2 s_2`, :math:`\theta_3 = \varphi - \theta_1 - \theta_2`;
    each mapped to the model angle and wrapped into [-π, π).
    """
    l1, l2, l3 = k.l1, k.l2, k.l3
    wx = x - l3 * math.cos(phi)
    wy = y - l3 * math.sin(phi)
    c2 = (wx * wx + wy * wy - k.sq1 - k.sq2) / k.twice12
    if not abs(c2) <= 1.0 + 1e-12:
        return [math.nan] * 3
    c2 = min(max(c2, -1.0), 1.0)
    s2 = math.sqrt(1.0 - c2 * c2)
    if not down:
        s2 = -s2
    k1 = l1 + l2 * c2
    k2 = l2 * s2
    t1 = math.atan2(wy * k1 - wx * k2, wx * k1 + wy * k2)
    t2 = math.atan2(s2, c2)
    (g1, o1, _, _), (g2, o2, _, _), (g3, o3, _, _) = k.joints
    pi = math.pi
    return [
        (g1 * (t1 - o1) + pi) % TWO_PI - pi,
        (g2 * (t2 - o2) + pi) % TWO_PI - pi,
        (g3 * (phi - t1 - t2 - o3) + pi) % TWO_PI - pi,
    ]


def _legal_q(k: FamilyConstants, q: list[float]) -> list[float]:
    r"""``preferred_legal_q`` of principal values q [rad]: per joint the legal :math:`v + 2\pi m`.

    The one nearest :math:`v`
    (:func:`~ikcompare.solvers.core.angles.revolute_representatives`); q itself when
    some joint has none (or q is NaN: no elbow). On a legal interval every joint has one.
    """
    if math.isnan(q[0]):
        return q  # no elbow at this φ
    out = []
    for v, (lo, hi, below, above) in zip(q, k.windows, strict=True):
        first = v + TWO_PI * math.ceil((below - v) / TWO_PI)
        if first > above:
            return q  # no legal representative: q itself
        if first + TWO_PI > above:  # one: revolute_representatives' only entry
            out.append(lo if first < lo else hi if first > hi else first)
            continue
        out.append(nearest_representative(v, revolute_representatives(v, lo, hi)))
    return out


def representative(k: FamilyConstants, x: float, y: float, phi: float, down: bool) -> list[float]:
    """The preferred legal q [rad] of one elbow at φ: ``preferred_legal_q`` of :func:`family_q`."""
    return _legal_q(k, _principal_q(k, x, y, phi, down))
