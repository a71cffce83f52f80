"""The vectorised closed form agrees with the scalar reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.models import make_chain
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form import vectorized as cv
from ikcompare.solvers.closed_form.solutions import joint_distance


@pytest.mark.parametrize(
    "limits",
    [
        [(-math.pi, math.pi), (0.1, 2.6)],
        [(0.0, 2 * math.pi), (-2.0, 0.5)],
        [(-1.0, 1.0)] * 2,
        [(-2 * math.pi, 2 * math.pi), (0.0, 2 * math.pi)],  # ranges holding 2 representatives
    ],
)
def test_rr_vectorized_matches_scalar(limits, monkeypatch) -> None:
    monkeypatch.setattr(cv, "BLOCK", 256)  # exercise the block loop
    chain = make_chain("v", "RR", [1.0, 0.7], limits)
    rng = np.random.default_rng(9)
    x, y = rng.uniform(-1.8, 1.8, 1500), rng.uniform(-1.8, 1.8, 1500)
    vb = cv.rr_vectorized(chain, x, y)
    for i in range(x.size):
        br = closed_form.solve(chain, (x[i], y[i]), verify=False)
        assert vb.reachable[i] == (br.target_class != "unreachable")
        if br.target_class == "unreachable" or br.boundary:
            continue
        down, up = br.branch("elbow_down"), br.branch("elbow_up")
        assert vb.legal_down[i] == down.within_limits
        assert vb.legal_up[i] == up.within_limits
        assert joint_distance(chain, vb.q_down[i], down.q) < 1e-9
        assert joint_distance(chain, vb.q_up[i], up.q) < 1e-9
        # the same representative as the scalar closed form: inside the box when legal
        assert np.allclose(vb.q_down[i], down.q, rtol=0, atol=1e-9), (i, vb.q_down[i], down.q)
        assert np.allclose(vb.q_up[i], up.q, rtol=0, atol=1e-9), (i, vb.q_up[i], up.q)
        for q, ok in ((vb.q_down[i], vb.legal_down[i]), (vb.q_up[i], vb.legal_up[i])):
            if ok:
                assert np.all(q >= chain.lower) and np.all(q <= chain.upper)


def test_rrr_pose_vectorized_matches_scalar(rrr) -> None:
    model = rrr.build()
    rng = np.random.default_rng(2)
    poses = np.array([model.fk(q) for q in rng.uniform(-2.5, 2.5, (500, 3))])
    vb = cv.rr_vectorized(rrr, poses[:, 0], poses[:, 1], poses[:, 2])
    for i, pose in enumerate(poses):
        br = closed_form.solve(rrr, tuple(pose), verify=False)
        if br.boundary:
            continue
        assert vb.legal_down[i] == br.branch("elbow_down").within_limits
        assert vb.legal_up[i] == br.branch("elbow_up").within_limits
