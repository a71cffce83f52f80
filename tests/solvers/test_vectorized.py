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


def _edge_targets(chain, model, pose: bool, rng) -> np.ndarray:
    """Targets on every threshold of the classification: the workspace circles, the origin,
    and the FK of joint angles at a limit (or within 1e-12 of one), with grid targets."""
    l1, l2 = float(chain.lengths[0]), float(chain.lengths[1])
    ang = rng.uniform(-math.pi, math.pi, 200)
    radii = [l1 + l2, abs(l1 - l2), l1 + l2 + 1e-13, l1 + l2 - 1e-13, abs(l1 - l2) + 1e-13]
    pts = [np.column_stack([r * np.cos(ang), r * np.sin(ang)]) for r in radii]
    pts.append(np.zeros((1, 2)))
    q = rng.uniform(chain.lower, chain.upper, (300, chain.n))
    for j in range(chain.n):
        for edge in (chain.lower[j], chain.upper[j]):
            for eps in (0.0, 1e-12, -1e-12):
                qq = q.copy()
                qq[:, j] = edge + eps
                pts.append(model.fk_many(qq)[:, : 3 if pose else 2])
    side = np.linspace(-chain.reach, chain.reach, 61)
    gx, gy = np.meshgrid(side, side)
    pts.append(np.column_stack([gx.ravel(), gy.ravel()]))
    two = [p[:, :2] for p in pts]
    if not pose:
        return np.concatenate(two)
    phis = [p[:, 2] if p.shape[1] == 3 else rng.uniform(-math.pi, math.pi, len(p)) for p in pts]
    # a pose's wrist centre on the thresholds: shift the 2-D points by l3 u(φ)
    l3 = float(chain.lengths[2])
    out = []
    for p, phi in zip(pts, phis, strict=True):
        xy = p[:, :2] if p.shape[1] == 3 else p + l3 * np.column_stack([np.cos(phi), np.sin(phi)])
        out.append(np.column_stack([xy, phi]))
    return np.concatenate(out)


@pytest.mark.parametrize(
    ("name", "pose"),
    [("rr", False), ("rr_limited", False), ("double_pendulum_simple", False), ("rrr", True)],
)
def test_classify_matches_the_scalar_closed_form(name, pose) -> None:
    """The vectorised classification of a map's targets is the scalar one, target by target,
    on the thresholds (circles, origin, limits) as well as inside."""
    import warnings

    from ikcompare.models import load_chain

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = load_chain(name)
    model = chain.build()
    targets = _edge_targets(chain, model, pose, np.random.default_rng(4))
    classes, labels = closed_form.classify(model, targets)
    scalar = [closed_form.solve(model, t, verify=False) for t in targets.tolist()]
    assert classes == [s.target_class for s in scalar]
    assert labels == [";".join(s.legal_labels) for s in scalar]
    assert {"feasible", "unreachable"} <= set(classes)
