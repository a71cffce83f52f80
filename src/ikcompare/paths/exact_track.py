r"""The exact answer along a path: the legal branches at every step, and the best track.

At every step the closed form gives every exact branch of the target; the *legal*
ones (within the limits) are the candidates. A *track* picks one legal branch per
step. Its joint jump between steps :math:`k` and :math:`k+1` is

.. math:: J_k = \max_j |\delta_j|, \qquad
    \delta_j = \begin{cases} \operatorname{wrap}(q_{k+1,j} - q_{k,j}) & \text{full-circle joint}
    \\ q_{k+1,j} - q_{k,j} & \text{otherwise} \end{cases}

(a full-circle joint may turn through ±π; a box joint cannot, so its jump is the
plain difference) [rad or m]. The **exact best track** minimises the largest jump
:math:`\max_k J_k`, then the travel :math:`\sum_k J_k`, by dynamic programming over
steps × legal branches; the **least travel** is the smallest :math:`\sum_k J_k` of any
legal track (a second programme). Steps with no legal branch (the path leaves the reachable
set) split the path into *segments*, tracked independently.

**Switches.** The fewest branch changes a legal track needs, ``switches``, is a
second dynamic programme over the labels. A transition :math:`k \to k+1` is in a
*switch window* when some legal track with that fewest number of changes changes
branch there; consecutive such transitions form one window (a switch is rarely tied
to one step: where the branches overlap, every step of the overlap ties).

**Self-motion families** (RRR position targets): the candidates at a step are the
points of a φ grid of :data:`PHI_STEP` rad on each elbow's legal φ intervals (both
ends included), q from the family's closed form; the label of a candidate is its elbow.
The same programmes run over them (vectorised per step), so the best track, its jumps
and the switches are exact up to the grid's resolution (:attr:`ExactTrack.family`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.family import FamilyEval
from ikcompare.solvers.closed_form.solutions import Branches, Family, Solutions

#: φ resolution of the exact track on a self-motion family [rad].
PHI_STEP = 0.02


def joint_jump(
    chain: Chain, a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray
) -> float:
    """:math:`J` between configurations ``a`` and ``b`` (see the module) [rad or m]."""
    out = 0.0
    for x, y, circ in zip(a, b, chain.full_circle, strict=True):
        d = float(y) - float(x)
        if circ:
            d = math.remainder(d, 2.0 * math.pi)
        out = max(out, abs(d))
    return out


@dataclass
class ExactTrack:
    """The exact answer along a sampled path.

    Attributes:
        legal: Per step, the legal branches' labels (empty: no legal solution there).
        track: Per step, the best track's label ("" where no branch is legal).
        q: Per step, the best track's configuration (None where no branch is legal).
        max_jump: The best track's largest jump [rad or m] (0 for one step).
        travel: The best track's total jump [rad or m].
        least_travel: The least total jump of any legal track [rad or m].
        switches: The fewest branch changes any legal track needs.
        windows: The switch windows, as (first, last) transitions k (k → k + 1).
        family: The targets are self-motion families (the track runs on a φ grid).
    """

    legal: list[tuple[str, ...]]
    track: list[str] = field(default_factory=list)
    q: list[np.ndarray | None] = field(default_factory=list)
    max_jump: float = 0.0
    travel: float = 0.0
    least_travel: float = 0.0
    switches: int = 0
    windows: list[tuple[int, int]] = field(default_factory=list)
    family: bool = False


def solutions_along(model: ChainModel, targets: np.ndarray) -> list[Solutions]:
    """The closed form at every step."""
    return [closed_form.solve(model, tuple(float(v) for v in t)) for t in targets]


def _segments(legal: list[tuple[str, ...]]) -> list[tuple[int, int]]:
    """Maximal runs [a, b] of steps with at least one legal branch."""
    out, start = [], None
    for k, labels in enumerate(legal):
        if labels and start is None:
            start = k
        if not labels and start is not None:
            out.append((start, k - 1))
            start = None
    if start is not None:
        out.append((start, len(legal) - 1))
    return out


def _best_track(chain: Chain, qs: list[dict[str, np.ndarray]], a: int, b: int) -> list[str]:
    """The min-max-jump (then min-travel) track over steps a..b (labels)."""
    cost: dict[str, tuple[float, float]] = {lab: (0.0, 0.0) for lab in qs[a]}
    back: list[dict[str, str]] = []
    for k in range(a + 1, b + 1):
        new: dict[str, tuple[float, float]] = {}
        prev: dict[str, str] = {}
        for lab, q in qs[k].items():
            options = [
                ((max(c[0], j), c[1] + j), p)
                for p, c in cost.items()
                for j in (joint_jump(chain, qs[k - 1][p], q),)
            ]
            best = min(options, key=lambda o: o[0])
            new[lab], prev[lab] = best
        cost = new
        back.append(prev)
    lab = min(cost, key=lambda x: cost[x])
    out = [lab]
    for prev in reversed(back):
        lab = prev[lab]
        out.append(lab)
    return out[::-1]


def _least_travel(chain: Chain, qs: list[dict[str, np.ndarray]], a: int, b: int) -> float:
    """The least total jump of a legal track over steps a..b."""
    cost = {lab: 0.0 for lab in qs[a]}
    for k in range(a + 1, b + 1):
        cost = {
            lab: min(c + joint_jump(chain, qs[k - 1][p], q) for p, c in cost.items())
            for lab, q in qs[k].items()
        }
    return min(cost.values())


def _switch_windows(legal: list[tuple[str, ...]], a: int, b: int) -> tuple[int, list[int]]:
    """Fewest label changes over steps a..b, and the transitions where such a track changes."""
    fwd: list[dict[str, float]] = [{lab: 0 for lab in legal[a]}]
    for k in range(a + 1, b + 1):
        last = fwd[-1]
        low = min(last.values())
        fwd.append({lab: min(last.get(lab, math.inf), low + 1) for lab in legal[k]})
    bwd: list[dict[str, float]] = [{lab: 0 for lab in legal[b]}]
    for k in range(b - 1, a - 1, -1):
        nxt = bwd[0]
        low = min(nxt.values())
        bwd.insert(0, {lab: min(nxt.get(lab, math.inf), low + 1) for lab in legal[k]})
    need = int(min(fwd[-1].values()))
    at = []
    for k in range(a, b):
        f, g = fwd[k - a], bwd[k + 1 - a]
        if any(f[x] + 1 + g[y] == need for x in f for y in g if x != y):
            at.append(k)
    return need, at


def _group(transitions: list[int]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for k in transitions:
        if out and out[-1][1] == k - 1:
            out[-1] = (out[-1][0], k)
        else:
            out.append((k, k))
    return out


def _grid_states(chain: Chain, sol: Family) -> tuple[list[str], np.ndarray]:
    """The candidates of one family step: (elbow per state, q (S, 3)) on the φ grid."""
    labels: list[str] = []
    qs: list[np.ndarray] = []
    x, y = sol.target[0], sol.target[1]
    for fam in sol.family:
        ev = FamilyEval(chain, x, y, fam.elbow)
        for lo, hi in fam.legal:
            k = max(1, math.ceil((hi - lo) / PHI_STEP))
            q = ev.q(np.linspace(lo, hi, k + 1))
            q = q[np.all(np.isfinite(q), axis=1)]
            labels.extend([fam.elbow] * len(q))
            qs.append(q)
    return labels, (np.concatenate(qs) if qs else np.empty((0, chain.n)))


def _jumps(circle: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`joint_jump` of every pair of rows of ``a`` (S1, n) and ``b`` (S2, n): (S1, S2).

    Joint by joint on (S1, S2) arrays, the angle wrapped on full-circle joints only: the
    same values as the (S1, S2, n) difference, without it.
    """
    out = np.zeros((a.shape[0], b.shape[0]))
    for j in range(a.shape[1]):
        d = b[None, :, j] - a[:, j, None]
        if circle[j]:
            d = np.remainder(d + math.pi, 2.0 * math.pi) - math.pi
        np.maximum(out, np.abs(d), out=out)
    return out


def _family_track(chain: Chain, sols: Sequence[Solutions]) -> ExactTrack:
    """:func:`exact_track` on self-motion families, over the φ grid (see the module)."""
    states = [_grid_states(chain, s) for s in sols if isinstance(s, Family)]
    legal = [tuple(sorted(set(lab))) for lab, _ in states]
    out = ExactTrack(legal=legal, track=[""] * len(sols), q=[None] * len(sols), family=True)
    circle = np.array(chain.full_circle, dtype=bool)
    for a, b in _segments(legal):
        worst = np.zeros(len(states[a][0]))
        travel = np.zeros_like(worst)
        least = np.zeros_like(worst)
        back = []
        for k in range(a + 1, b + 1):
            jump = _jumps(circle, states[k - 1][1], states[k][1])
            new_worst = np.maximum(worst[:, None], jump)
            best = new_worst.min(axis=0)
            ties = np.where(new_worst <= best[None, :], travel[:, None] + jump, np.inf)
            prev = ties.argmin(axis=0)
            cols = np.arange(jump.shape[1])
            worst, travel = new_worst[prev, cols], ties[prev, cols]
            least = (least[:, None] + jump).min(axis=0)
            back.append(prev)
        end = int(np.lexsort((travel, worst))[0])
        out.max_jump = max(out.max_jump, float(worst[end]))
        out.travel += float(travel[end])
        out.least_travel += float(least.min())
        for k in range(b, a - 1, -1):
            out.track[k], out.q[k] = states[k][0][end], states[k][1][end]
            if k > a:
                end = int(back[k - a - 1][end])
        need, at = _switch_windows(legal, a, b)
        out.switches += need
        out.windows.extend(_group(at))
    return out


def exact_track(chain: Chain, sols: Sequence[Solutions], first: str = "") -> ExactTrack:
    """The legal branches at every step and the exact best track (see the module).

    ``first``: the branch the solvers start on (a ``--start`` label): the track starts
    there too, so that leaving it is a switch the track may need.
    """
    if any(not isinstance(s, Branches) for s in sols):
        return _family_track(chain, sols)
    qs = [
        {b.label: b.q for b in s.branches if b.within_limits}
        for s in sols
        if isinstance(s, Branches)
    ]
    out = ExactTrack(legal=[tuple(q) for q in qs], track=[""] * len(sols), q=[None] * len(sols))
    if first and first in qs[0]:
        qs[0] = {first: qs[0][first]}
    legal = [tuple(q) for q in qs]
    for a, b in _segments(legal):
        labels = _best_track(chain, qs, a, b)
        for k, lab in zip(range(a, b + 1), labels, strict=True):
            out.track[k], out.q[k] = lab, qs[k][lab]
        for k in range(a, b):
            j = joint_jump(chain, qs[k][labels[k - a]], qs[k + 1][labels[k + 1 - a]])
            out.max_jump = max(out.max_jump, j)
            out.travel += j
        out.least_travel += _least_travel(chain, qs, a, b)
        need, at = _switch_windows(legal, a, b)
        out.switches += need
        out.windows.extend(_group(at))
    return out
