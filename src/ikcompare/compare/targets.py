r"""Seeded target sets and initial guesses for comparison runs.

Target sets (each target tagged with its set):

* ``legal``: :math:`t = FK(q)` with :math:`q` uniform within the limits —
  reachable within limits by construction;
* ``disc``: uniform over the disc of radius *reach* (:math:`r = R\sqrt{u}`),
  so unreachable and limit-blocked targets appear in their true proportion;
* ``grid``: a square grid over :math:`[-R, R]^2` for the maps;
* ``special``: both workspace boundaries, the origin, and targets with a
  joint exactly at a limit.

Pose targets (RRR with φ) draw φ from FK (``legal``) or uniformly (the others).

Initial guesses per target: ``fixed`` (the middle of each range, moved off a
singular pose: :func:`~ikcompare.compare.verify.default_q0`), ``random``
(uniform within the limits), ``near_<branch>`` (each exact branch plus
N(0, 0.05 rad) noise, projected into the limits) and, when asked for, ``zero``
(q = 0 clipped into the limits, often the singular stretched arm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ikcompare.compare.verify import default_q0, zero_q0
from ikcompare.models import Chain, ChainModel
from ikcompare.solvers.closed_form.solutions import FloatArray, Solutions

NEAR_NOISE = 0.05  # [rad] or [m]


@dataclass(frozen=True)
class Target:
    """A target and the set it belongs to."""

    id: int
    set: str
    values: tuple[float, ...]


def _legal_q(chain: Chain, rng: np.random.Generator, n: int) -> FloatArray:
    lo, hi = chain.lower, chain.upper
    return lo + rng.random((n, chain.n)) * (hi - lo)


def make_targets(
    chain: Chain,
    model: ChainModel,
    n_legal: int,
    n_disc: int,
    grid: int,
    pose: bool,
    seed: int,
) -> list[Target]:
    """The target sets of one run (ids are consecutive, in set order)."""
    rng = np.random.default_rng(seed)
    out: list[tuple[str, tuple[float, ...]]] = []
    for q in _legal_q(chain, rng, n_legal):
        fk = model.fk(q)
        out.append(("legal", fk if pose else fk[:2]))
    reach = chain.reach
    for _ in range(n_disc):
        r = reach * math.sqrt(rng.random())
        a = rng.uniform(-math.pi, math.pi)
        t: tuple[float, ...] = (r * math.cos(a), r * math.sin(a))
        if pose:
            t = (*t, rng.uniform(-math.pi, math.pi))
        out.append(("disc", t))
    if grid:
        axis = np.linspace(-reach, reach, grid)
        phi0 = 0.0
        for y in axis:
            for x in axis:
                out.append(("grid", (float(x), float(y), phi0) if pose else (float(x), float(y))))
    for t in special_targets(chain, model, pose):
        out.append(("special", t))
    return [Target(i, s, v) for i, (s, v) in enumerate(out)]


def special_targets(chain: Chain, model: ChainModel, pose: bool) -> list[tuple[float, ...]]:
    """Boundaries, origin, and targets with one joint exactly at a limit."""
    out: list[tuple[float, ...]] = [(0.0, 0.0, 0.0) if pose else (0.0, 0.0)]
    lengths = chain.lengths
    if chain.topology in ("RR", "RRR"):
        l1, l2 = float(lengths[0]), float(lengths[1])
        for r in (l1 + l2, abs(l1 - l2)):
            for a in (0.3, 2.0, -2.5):
                if pose:
                    l3 = float(lengths[2])
                    phi = a
                    out.append(
                        (
                            r * math.cos(a) + l3 * math.cos(phi),
                            r * math.sin(a) + l3 * math.sin(phi),
                            phi,
                        )
                    )
                else:
                    out.append((r * math.cos(a), r * math.sin(a)))
    mid = 0.5 * (chain.lower + chain.upper)
    for j in range(chain.n):
        for bound in (chain.lower[j], chain.upper[j]):
            q = mid.copy()
            q[j] = bound
            fk = model.fk(q)
            out.append(fk if pose else fk[:2])
    return out


def initial_guesses(
    chain: Chain,
    solutions: Solutions,
    n_random: int,
    rng: np.random.Generator,
    zero: bool = False,
) -> list[tuple[str, FloatArray]]:
    """The initial guesses of one target: fixed, random, near each branch (and zero).

    ``fixed`` is :func:`default_q0` (mid-range, off a singular pose); ``zero`` (q = 0
    clipped into the limits, often the singular stretched arm) is added when asked for,
    after the others, so that the other guesses do not depend on it.
    """
    guesses: list[tuple[str, FloatArray]] = [("fixed", default_q0(chain))]
    for q in _legal_q(chain, rng, n_random):
        guesses.append(("random", q))
    starts = solutions.starts()
    if starts:  # one draw of every start's noise: the numbers of one draw per start, in turn
        lo, hi = chain.lower, chain.upper
        circle = np.array(chain.full_circle)
        at = np.array([q for _, q in starts], dtype=np.float64).reshape(len(starts), chain.n)
        noisy = at + rng.normal(0.0, NEAR_NOISE, at.shape)
        noisy = np.where(circle, lo + np.mod(noisy - lo, 2 * math.pi), np.clip(noisy, lo, hi))
        guesses.extend((f"near_{label}", q) for (label, _), q in zip(starts, noisy, strict=True))
    if zero:
        guesses.append(("zero", zero_q0(chain)))
    return guesses
