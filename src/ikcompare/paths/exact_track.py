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
steps × legal branches. Steps with no legal branch (the path leaves the reachable
set) split the path into *segments*, tracked independently.

**Switches.** The fewest branch changes a legal track needs, ``switches``, is a
second dynamic programme over the labels. A transition :math:`k \to k+1` is in a
*switch window* when some legal track with that fewest number of changes changes
branch there; consecutive such transitions form one window (a switch is rarely tied
to one step: where the branches overlap, every step of the overlap ties).

Self-motion families (RRR position targets) have no discrete branches: their exact
track is not computed here (:attr:`ExactTrack.family` is true).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ikcompare.models import Chain, ChainModel
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import Branches, Solutions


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
        switches: The fewest branch changes any legal track needs.
        windows: The switch windows, as (first, last) transitions k (k → k + 1).
        family: The targets are self-motion families (nothing above is computed).
    """

    legal: list[tuple[str, ...]]
    track: list[str] = field(default_factory=list)
    q: list[np.ndarray | None] = field(default_factory=list)
    max_jump: float = 0.0
    travel: float = 0.0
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


def exact_track(chain: Chain, sols: Sequence[Solutions], first: str = "") -> ExactTrack:
    """The legal branches at every step and the exact best track (see the module).

    ``first``: the branch the solvers start on (a ``--start`` label): the track starts
    there too, so that leaving it is a switch the track may need.
    """
    if any(not isinstance(s, Branches) for s in sols):
        return ExactTrack(legal=[() for _ in sols], family=True)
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
        need, at = _switch_windows(legal, a, b)
        out.switches += need
        out.windows.extend(_group(at))
    return out
