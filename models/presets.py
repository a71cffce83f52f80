"""The preset chains: ``rp``, ``rr``, ``rrr`` (and variants used by the reports)."""

from __future__ import annotations

import math
from collections.abc import Callable

from ikcompare.models.chain import Chain, make_chain

PI = math.pi


def rp() -> Chain:
    r"""Revolute + prismatic arm: :math:`\theta \in [-\pi, \pi]`, :math:`d \in [0, 2]` m."""
    return make_chain("rp", "RP", [0.0, 0.0], [(-PI, PI), (0.0, 2.0)])


def rr() -> Chain:
    """Two-link arm, l = (1.0, 0.7) m, both joints in [-π, π]."""
    return make_chain("rr", "RR", [1.0, 0.7], [(-PI, PI), (-PI, PI)])


def rr_limited() -> Chain:
    """The rr arm with q2 in [0.1, 2.6] rad: only ``elbow_down`` is ever legal."""
    return make_chain("rr_limited", "RR", [1.0, 0.7], [(-PI, PI), (0.1, 2.6)])


def rrr() -> Chain:
    """Three-link arm, l = (1.0, 0.7, 0.4) m, every joint in [-2.5, 2.5] rad."""
    return make_chain("rrr", "RRR", [1.0, 0.7, 0.4], [(-2.5, 2.5)] * 3)


PRESETS: dict[str, Callable[[], Chain]] = {
    "rp": rp,
    "rr": rr,
    "rr_limited": rr_limited,
    "rrr": rrr,
}
