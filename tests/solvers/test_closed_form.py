"""The closed form: every branch reproduces its target; labels, classes, limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ikcompare.models import make_chain
from ikcompare.models.exceptions import TargetError
from ikcompare.solvers import closed_form
from ikcompare.solvers.core.angles import revolute_representatives

PI = math.pi


def polar(r: float, a: float) -> tuple[float, float]:
    return (r * math.cos(a), r * math.sin(a))


def test_thousands_of_reachable_targets_reproduced(rr, rr_model, rng) -> None:
    l1, l2 = rr.lengths
    n = 0
    for _ in range(3000):
        target = polar(rng.uniform(l1 - l2, l1 + l2), rng.uniform(-PI, PI))
        br = closed_form.solve(rr, target, model=rr_model)
        assert br.target_class == "feasible"
        for b in br.branches:
            assert b.fk_error <= 1e-12, (target, b)
            n += 1
    assert n >= 5990  # nearly every target has two branches


@settings(max_examples=400, deadline=None)
@given(
    which=st.sampled_from(["outer", "inner"]),
    offset=st.floats(-1e-9, 1e-9),
    angle=st.floats(-PI, PI),
)
def test_near_the_boundaries(rr, rr_model, which: str, offset: float, angle: float) -> None:
    l1, l2 = rr.lengths
    r = (l1 + l2 if which == "outer" else l1 - l2) + offset
    br = closed_form.solve(rr, polar(r, angle), model=rr_model)
    outward = offset if which == "outer" else -offset
    if outward > 1e-12:  # clearly outside (the boundary tolerance is 5e-13 m)
        assert br.target_class == "unreachable" and br.branches == ()
    elif outward < -1e-12:  # clearly inside: two distinct branches
        assert br.labels == ["elbow_down", "elbow_up"] and not br.boundary
    for b in br.branches:
        assert b.fk_error <= 1e-12
    if br.boundary:
        assert br.labels == (["straight"] if which == "outer" else ["folded"])


def test_interior_target_has_two_labelled_branches(rr) -> None:
    br = closed_form.solve(rr, (1.2, 0.4))
    assert br.target_class == "feasible" and not br.boundary
    assert br.labels == ["elbow_down", "elbow_up"]
    assert math.sin(br.branch("elbow_down").q[1]) > 0
    assert math.sin(br.branch("elbow_up").q[1]) < 0


def test_boundaries_coincide(rr) -> None:
    outer = closed_form.solve(rr, (1.7, 0.0))
    assert outer.boundary and outer.labels == ["straight"]
    assert outer.branches[0].q == pytest.approx([0.0, 0.0])
    inner = closed_form.solve(rr, polar(0.3, 1.0))
    assert inner.boundary and inner.labels == ["folded"]
    assert abs(inner.branches[0].q[1]) == pytest.approx(PI)
    assert inner.branches[0].fk_error <= 1e-12


@pytest.mark.parametrize("r", [1.7 + 1e-3, 1.7 + 1e-6, 0.3 - 1e-3, 0.3 - 1e-6, 0.0, 5.0])
def test_outside_the_annulus_is_unreachable(rr, r) -> None:
    br = closed_form.solve(rr, polar(r, 0.4))
    assert br.target_class == "unreachable" and br.branches == ()


def test_origin_singular_when_links_equal() -> None:
    chain = make_chain("eq", "RR", [0.8, 0.8])
    br = closed_form.solve(chain, (0.0, 0.0))
    assert br.target_class == "singular"
    assert br.labels == ["folded"]
    assert "free" in br.note
    assert br.branches[0].fk_error <= 1e-12


def _seed_eq8(x: float, y: float, l1: float, l2: float) -> tuple[float, float]:
    """The seed's equation 8, with atan(ry/rx) instead of atan2 (wrong in two quadrants)."""
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    q2 = math.acos(c2)
    q1 = math.atan(y / x) - math.atan(l2 * math.sin(q2) / (l1 + l2 * math.cos(q2)))
    return q1, q2


@pytest.mark.parametrize(("quadrant", "angle"), [(1, 0.6), (2, 2.4), (3, -2.4), (4, -0.6)])
def test_atan_vs_atan2_quadrants(rr, rr_model, quadrant: int, angle: float) -> None:
    target = polar(1.2, angle)
    seed = np.array(_seed_eq8(*target, 1.0, 0.7))
    x, y, _ = rr_model.fk(seed)
    seed_error = math.hypot(x - target[0], y - target[1])
    ours = closed_form.solve(rr, target, model=rr_model)
    assert all(b.fk_error <= 1e-12 for b in ours.branches)
    if quadrant in (2, 3):
        assert seed_error > 1.0  # atan puts the arm in the opposite half-plane
    else:
        assert seed_error <= 1e-12


def test_q2_limit_removes_one_elbow(rr_limited) -> None:
    br = closed_form.solve(rr_limited, (1.2, 0.4))
    assert br.target_class == "feasible"
    assert [b.label for b in br.legal] == ["elbow_down"]
    assert len(br.branches) == 2


def test_limits_that_remove_both_branches() -> None:
    chain = make_chain("tight", "RR", [1.0, 0.7], [(-0.1, 0.1), (-0.1, 0.1)])
    br = closed_form.solve(chain, (0.0, 1.2))
    assert br.target_class == "limit_blocked" and len(br.branches) == 2


def test_wrapped_range_zero_to_two_pi() -> None:
    chain = make_chain("wrap", "RR", [1.0, 0.7], [(0.0, 2 * PI), (-PI, PI)])
    br = closed_form.solve(chain, polar(1.2, -1.0))
    assert br.target_class == "feasible"
    for b in br.branches:
        assert b.within_limits
        assert 0.0 <= b.q[0] <= 2 * PI
        assert b.fk_error <= 1e-12


def test_multi_turn_range_has_several_representatives() -> None:
    chain = make_chain("multi", "RR", [1.0, 0.7], [(-3 * PI, 3 * PI), (-PI, PI)])
    br = closed_form.solve(chain, (1.2, 0.4))
    for b in br.branches:
        assert len(b.representatives) == 3
        firsts = sorted(r[0] for r in b.representatives)
        assert np.diff(firsts) == pytest.approx([2 * PI, 2 * PI])
    assert revolute_representatives(0.5, -3 * PI, 3 * PI) == pytest.approx(
        [0.5 - 2 * PI, 0.5, 0.5 + 2 * PI]
    )


def test_target_exactly_on_a_limit(rr_limited) -> None:
    model = rr_limited.build()
    q = np.array([0.4, 0.1])  # q2 exactly at its lower limit
    x, y, _ = model.fk(q)
    br = closed_form.solve(rr_limited, (x, y), model=model)
    down = br.branch("elbow_down")
    assert down.within_limits
    assert down.q[1] >= 0.1  # clipped into the range, not 1e-16 outside
    assert down.fk_error <= 1e-12


def test_rp_branches_and_limits(rp) -> None:
    br = closed_form.solve(rp, (-1.0, 0.5))
    assert br.labels == ["forward", "reverse"]
    assert [b.label for b in br.legal] == ["forward"]
    fwd = br.branch("forward")
    assert fwd.q[1] == pytest.approx(math.hypot(-1.0, 0.5))
    assert fwd.q[0] == pytest.approx(math.atan2(0.5, -1.0))
    assert br.branch("reverse").q[1] < 0
    # beyond the slider range: reachable kinematically, blocked by the limit
    assert closed_form.solve(rp, (2.5, 0.0)).target_class == "limit_blocked"
    # negative d allowed: both branches legal
    both = rp.with_limits([(-PI, PI), (-2.0, 2.0)])
    assert len(closed_form.solve(both, (0.3, -0.4)).legal) == 2
    assert closed_form.solve(rp, (0.0, 0.0)).target_class == "singular"


def test_rrr_pose_branches(rrr, rng) -> None:
    m = rrr.build()
    for q in rng.uniform(-2.5, 2.5, (2000, 3)):
        target = m.fk(q)
        br = closed_form.solve(rrr, target, model=m)
        assert br.target_class in ("feasible", "limit_blocked")
        assert 1 <= len(br.branches) <= 2
        for b in br.branches:
            assert b.fk_error <= 1e-12
    br = closed_form.solve(rrr, (1.2, 0.6, 0.5), model=m)
    assert br.labels == ["elbow_down", "elbow_up"]


def test_rrr_pose_unreachable_and_boundary(rrr) -> None:
    assert closed_form.solve(rrr, (5.0, 0.0, 0.0)).target_class == "unreachable"
    br = closed_form.solve(rrr, (2.1, 0.0, 0.0))
    assert br.boundary and br.labels == ["straight"]


@pytest.mark.parametrize(
    ("target", "fragment"),
    [
        ((1.0,), "has 1 values"),
        ((1.0, 2.0, 3.0, 4.0), "has 4 values"),
        ((float("nan"), 0.0), "x = nan"),
        ((0.0, float("inf")), "y = inf"),
        ("ab", "is a string"),
        ("12", "is a string"),
        ((True, 0.0), "holds True"),
        ({0.5, 0.6}, "is a set"),  # no order: which is x?
        ({"x": 0.5, "y": 0.6}, "is a mapping"),
        ((10**400, 0.0), "integer of 1329 bits"),
        (np.array([1.0, 0.0, 0.0, 0.0]), "has 4 values"),  # the plain-values path's arity
        ([1e308, 1e308, float("nan")], "phi = nan"),  # a sum that overflows, then a NaN
        ((0.5, 0.5, 1e300), "expected |phi| <= 1e+06 rad"),  # no precision left mod 2π
        (np.array([0.5, 0.5, -2e6]), "phi = -2000000.0 rad"),
    ],
)
def test_bad_targets(rr, target, fragment: str) -> None:
    with pytest.raises(TargetError) as info:
        closed_form.solve(rr, target)
    assert fragment in str(info.value)


def test_pose_target_for_two_link_chain(rr) -> None:
    with pytest.raises(TargetError, match="cannot be met"):
        closed_form.solve(rr, (1.2, 0.4, 3.0))
    down = closed_form.solve(rr, (1.2, 0.4)).branch("elbow_down")
    phi = float(down.q.sum())
    br = closed_form.solve(rr, (1.2, 0.4, phi))
    assert br.labels == ["elbow_down"]


def test_a_chain_without_a_model_is_built_once_and_a_changed_chain_is_not_served_stale(
    monkeypatch,
) -> None:
    from ikcompare.models import Chain
    from ikcompare.solvers.closed_form import exact

    builds: list[str] = []
    real = Chain.build

    def counted(self):
        builds.append(self.name)
        return real(self)

    monkeypatch.setattr(Chain, "build", counted)
    monkeypatch.setattr(exact, "_PREPARED", {})
    a = make_chain("same_name", "RR", [1.0, 0.7], [(-3.0, 3.0), (0.1, 2.6)])
    for _ in range(5):
        sol = closed_form.solve(a, (1.2, 0.4))
    assert builds == ["same_name"]
    assert all(b.fk_error < 1e-12 for b in sol.branches)
    b = make_chain("same_name", "RR", [0.9, 0.8], [(-3.0, 3.0), (0.1, 2.6)])  # same name
    other = closed_form.solve(b, (1.2, 0.4))
    assert builds == ["same_name", "same_name"]  # a new model for the new value
    assert all(br.fk_error < 1e-12 for br in other.branches)  # verified on its own model
    c = make_chain("same_name", "RR", [0.9, 0.8], [(-3.0, 3.0), (0.2, 2.6)])  # other limits
    closed_form.solve(c, (1.2, 0.4))
    assert len(builds) == 3 and a.key != b.key != c.key
    # the RRR family (position targets) is verified on the prepared model too
    r = make_chain("arm3", "RRR", [1.0, 0.7, 0.4], [(-2.5, 2.5)] * 3)
    fams = [closed_form.solve(r, (1.1, 0.6)) for _ in range(3)]
    assert builds[3:] == ["arm3"]
    errs = [e for f in fams[-1].family for e in f.fk_errors]
    assert errs and all(e < 1e-12 for e in errs)
    longer = make_chain("arm3", "RRR", [1.0, 0.7, 0.5], [(-2.5, 2.5)] * 3)  # same name
    other = closed_form.solve(longer, (1.1, 0.6))
    assert builds[3:] == ["arm3", "arm3"]
    assert all(e < 1e-12 for f in other.family for e in f.fk_errors)


@pytest.mark.parametrize("name", ["rr", "rr_limited", "rp"])
def test_the_nearest_branch_of_two_joints_is_the_first_at_the_least_joint_distance(
    name: str,
) -> None:
    """``Branches.nearest`` (written out for two joints) gives the label and distance of the
    first branch at the least :func:`joint_distance`, bit for bit: random configurations,
    signed zeros, a branch itself (distance 0), NaN (no branch) and a tie (the first)."""
    from ikcompare.models import load_chain
    from ikcompare.solvers.closed_form.solutions import Branch, Branches, joint_distance

    chain = load_chain(name)
    model = chain.build()
    rng = np.random.default_rng(6)
    a, b = Branch("one", np.array([0.3, 1.0]), True), Branch("two", np.array([-0.3, 1.0]), True)
    tie = Branches((0.0, 0.0), "feasible", False, (a, b))
    sols = [tie]
    for _ in range(400):
        q_t = chain.lower + rng.random(2) * (chain.upper - chain.lower)
        sols.append(closed_form.solve(model, model.fk(q_t)[:2]))
    checked = 0
    for sol in sols:
        assert isinstance(sol, Branches)
        qs = [rng.normal(size=2) * 4, np.array([-0.0, 1.0]), np.array([0.0, math.nan])]
        for q in qs + [br.q.copy() for br in sol.branches]:
            best: tuple[str | None, float] = (None, math.inf)
            for br in sol.branches:
                d = joint_distance(chain, q, br.q)
                if d < best[1]:
                    best = (br.label, d)
            assert sol.nearest(chain, q) == best
            checked += 1
    assert tie.nearest(chain, np.array([0.0, 1.0]))[0] == "one"
    assert checked > 1500
