r"""Whether a target's legal solutions lie across ±π from the start.

A revolute joint whose range spans 2π (e.g. [-π, π]) is a circle: the angles
:math:`l` and :math:`l + 2\pi` are the same pose. A solver that treats it as a
box (as a URDF's ``revolute`` limits say) can only reach a solution :math:`q^*`
by the long way round when the short way crosses the seam, i.e. when
:math:`|q^*_j - q_{0,j}| > \pi` on such a joint, both taken in
:math:`[l, l + 2\pi)`. A start is *across the seam* when that holds for every
legal solution (every legal branch, or every legal representative of a family):
a box-bound solver must then cross ±π, which it cannot.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ikcompare.compare.verify import normalise
from ikcompare.models import Chain
from ikcompare.solvers.closed_form.solutions import Branches, FloatArray, Solutions


def across_seam(chain: Chain, sol: Solutions, q0: FloatArray) -> bool:
    """Whether every legal solution of ``sol`` is across ±π from ``q0`` (see the module)."""
    start = normalise(chain, np.asarray(q0, dtype=np.float64).reshape(1, -1))
    return bool(seam_test(chain, sol)(start)[0])


def seam_test(chain: Chain, sol: Solutions) -> Callable[[FloatArray], np.ndarray]:
    """:func:`across_seam` of ``sol`` for many starts at once (the solutions wrapped once).

    The function takes (g, n) starts already normalised (:func:`~ikcompare.compare.verify.
    normalise`) and returns (g,) booleans.
    """
    circle = np.array(chain.full_circle, dtype=bool)
    if not circle.any():
        return _never
    if isinstance(sol, Branches):
        legal = [r for b in sol.legal for r in (b.representatives or (b.q,))]
    else:
        legal = [r for fam in sol.family for r in fam.representatives]
    if not legal:
        return _never
    wrapped = normalise(chain, np.array(legal, dtype=np.float64).reshape(len(legal), -1))

    def test(starts: FloatArray) -> np.ndarray:
        far = circle & (np.abs(wrapped[None, :, :] - starts[:, None, :]) > math.pi)  # (g, k, n)
        out: np.ndarray = far.any(axis=2).all(axis=1)
        return out

    return test


def _never(starts: FloatArray) -> np.ndarray:
    return np.zeros(len(starts), dtype=bool)
