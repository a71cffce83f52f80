"""RRR position targets: the self-motion family against brute force and FK."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ikcompare.cli.main import main
from ikcompare.compare.verify import verify
from ikcompare.models import make_chain
from ikcompare.solvers import closed_form, run_solver
from ikcompare.solvers.closed_form.family import FamilyEval
from ikcompare.solvers.closed_form.solutions import elbow_label, joint_distance
from ikcompare.solvers.core.angles import legal_representatives
from tests.helpers import quiet_robot


def brute_force_legal(chain, target, elbow, phis):
    """Legality of q(φ) at each φ from the pose closed form, limits checked modulo 2π."""
    out = []
    for phi in phis:
        br = closed_form.solve(chain, (*target, float(phi)), verify=False)
        lab = [b for b in br.branches if b.label == elbow or br.boundary]
        out.append(bool(lab) and bool(legal_representatives(chain, lab[0].q)))
    return np.array(out)


def in_intervals(phi, intervals, tol=0.0):
    for lo, hi in intervals:
        p = lo + (phi - lo) % (2 * math.pi)
        if p <= hi + tol or (lo - phi) % (2 * math.pi) <= tol:
            return True
    return False


@pytest.mark.parametrize(
    ("chain_name", "target"),
    [("rrr", (1.2, 0.6)), ("rrr", (0.3, -0.2)), ("rrr", (-1.5, 0.9)), ("ur5", (0.5, 0.3)),
     ("ur5", (-0.2, 0.6))],
)  # fmt: skip
def test_legal_intervals_match_dense_brute_force(chain_name, target) -> None:
    chain = (
        quiet_robot(chain_name)
        if chain_name == "ur5"
        else make_chain("rrr", "RRR", [1.0, 0.7, 0.4], [(-2.5, 2.5)] * 3)
    )
    br = closed_form.solve(chain, target)
    phis = np.linspace(-math.pi, math.pi, 3001, endpoint=False)
    for fam in br.family:
        brute = brute_force_legal(chain, target, fam.elbow, phis)
        ours = np.array([in_intervals(p, fam.legal) for p in phis])
        # away from the interval ends (within 2e-3 rad) the two must agree exactly
        near_end = np.array(
            [any(min(abs(math.remainder(p - e, 2 * math.pi)) for e in iv) < 2e-3
                 for iv in (*fam.legal, *fam.exists)) for p in phis]
        )  # fmt: skip
        assert np.array_equal(brute[~near_end], ours[~near_end]), fam.elbow
        assert brute.any() == bool(fam.legal)


def test_interval_ends_are_refined_crossings(rrr) -> None:
    br = closed_form.solve(rrr, (1.2, 0.6))
    for fam in br.family:
        ev = FamilyEval(rrr, 1.2, 0.6, fam.elbow)
        exist_ends = [e for iv in fam.exists for e in iv]
        for lo, hi in fam.legal:
            for end in (lo, hi):
                if min(abs(end - e) for e in exist_ends) < 1e-9:
                    continue  # the interval ends where the family ends
                margin = float(ev.margin(np.array([end]))[0])
                assert abs(margin) <= 1e-9, (fam.elbow, end, margin)


def test_family_points_satisfy_fk(rrr, rng) -> None:
    model = rrr.build()
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, 3)
        x, y, _ = model.fk(q)
        br = closed_form.solve(rrr, (x, y), model=model)
        assert br.target_class == "feasible"
        for fam in br.family:
            assert all(e <= 1e-12 for e in fam.fk_errors)
            ev = FamilyEval(rrr, x, y, fam.elbow)
            for lo, hi in fam.exists:
                for phi in np.linspace(lo, hi, 25)[1:-1]:
                    qq = ev.q(np.array([phi]))[0]
                    fx, fy, fphi = model.fk(qq)
                    assert math.hypot(fx - x, fy - y) <= 1e-12
                    assert abs(math.remainder(fphi - phi, 2 * math.pi)) <= 1e-12
                    assert elbow_label(rrr, qq) in (fam.elbow, "straight", "folded")


def test_the_q_that_produced_a_target_is_on_a_legal_interval(rrr, rng) -> None:
    model = rrr.build()
    for q in rng.uniform(-2.5, 2.5, (30, 3)):
        x, y, phi = model.fk(q)
        br = closed_form.solve(rrr, (x, y), model=model)
        fam = next(f for f in br.family if f.elbow == elbow_label(rrr, q))
        assert fam.contains(phi, tol=1e-7)


@pytest.mark.parametrize("solver", ["dls", "qp"])
def test_numerical_solutions_lie_on_the_family(rrr, solver) -> None:
    model = rrr.build()
    rng = np.random.default_rng(4)
    on = 0
    for _ in range(25):
        q_star = rng.uniform(-2.3, 2.3, 3)
        target = model.fk(q_star)[:2]
        br = closed_form.solve(rrr, target, model=model)
        q0 = rng.uniform(-2.5, 2.5, 3)
        res = run_solver(solver, model, target, q0, None)
        v = verify(model, br, res, target, q0)
        if not v.success:
            continue
        assert v.on_legal_family
        # the family point with the result's elbow and φ is the result itself
        ev = FamilyEval(rrr, *target, v.branch)
        q_family = ev.q(np.array([v.phi]))[0]
        # a 1e-6 m task tolerance allows more joint error near the straight arm
        well_conditioned = abs(math.sin(v.q[1])) > 0.2
        assert joint_distance(rrr, q_family, v.q) < (1e-5 if well_conditioned else 1e-3)
        on += 1
    assert on >= 15


def test_unreachable_and_limit_blocked_positions(rrr) -> None:
    assert closed_form.solve(rrr, (2.2, 0.0)).target_class == "unreachable"
    tight = make_chain("t", "RRR", [1.0, 0.7, 0.4], [(-0.1, 0.1)] * 3)
    assert closed_form.solve(tight, (0.0, 1.5)).target_class == "limit_blocked"
    edge = closed_form.solve(rrr, (2.1, 0.0))
    assert edge.target_class == "feasible" and edge.boundary


def test_cli_family_and_pose(capsys) -> None:
    assert main(["solve", "rrr", "--target", "1.2,0.6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "branches" not in doc and len(doc["family"]) == 2
    for fam in doc["family"]:
        assert fam["phi_legal"] and fam["representatives"]
        for rep in fam["representatives"]:
            assert rep["fk_error"] <= 1e-12
    assert main(["solve", "rrr", "--target", "1.2,0.6,0.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [b["label"] for b in doc["branches"]] == ["elbow_down", "elbow_up"]
    assert all(b["fk_error"] <= 1e-12 for b in doc["branches"])


FAMILY_LIMITS = [
    [(-2.5, 2.5)] * 3,
    [(-0.5, 2.9), (0.2, 2.4), (-1.0, 1.0)],
    [(2.0, 4.5), (-2.0, -0.1), (-math.pi, math.pi)],  # joint 1 crosses π, joint 3 a full circle
    [(-0.3, 0.3), (0.5, 0.5008), (0.0, 2 * math.pi)],  # a range under 1e-3 rad
]


@pytest.mark.parametrize("limits", FAMILY_LIMITS, ids=["symmetric", "mixed", "across_pi", "narrow"])
def test_exact_family_matches_dense_brute_force(limits) -> None:
    """1e5 φ samples per target, legality from the vectorised pose closed form (other code)."""
    from ikcompare.solvers.closed_form.family import family_intervals
    from ikcompare.solvers.closed_form.vectorized import rr_vectorized

    chain = make_chain("f", "RRR", [1.0, 0.7, 0.4], limits)
    rng = np.random.default_rng(17)
    n = 60
    radius = rng.uniform(0.0, chain.reach, n) ** 0.5 * chain.reach**0.5
    ang = rng.uniform(-math.pi, math.pi, n)
    xs, ys = radius * np.cos(ang), radius * np.sin(ang)
    fi = family_intervals(chain, xs, ys)
    phi = np.linspace(-math.pi, math.pi, 100_001)
    legal_found = 0
    for i in range(n):
        vb = rr_vectorized(chain, np.full(phi.size, xs[i]), np.full(phi.size, ys[i]), phi)
        for e, brute in enumerate((vb.legal_down, vb.legal_up)):
            ivs = fi.intervals(i, e)
            inside = np.zeros(phi.size, dtype=bool)
            near = np.zeros(phi.size, dtype=bool)
            for lo, hi in ivs:
                inside |= lo + np.remainder(phi - lo, 2 * math.pi) <= hi
            for end in [v for iv in ivs for v in iv] + [v for a in fi.exists(i) for v in a]:
                near |= np.abs(np.remainder(phi - end + math.pi, 2 * math.pi) - math.pi) < 1e-6
            assert not np.any((brute != inside) & ~near), (i, e, ivs)
            legal_found += bool(ivs)
    assert legal_found >= 3  # the test sees legal families, not only empty ones


def test_exact_family_finds_a_legal_interval_the_grid_misses() -> None:
    """A joint range of 4e-4 rad: the legal φ interval is narrower than the grid's step."""
    from ikcompare.solvers.closed_form.family import family_intervals
    from ikcompare.solvers.closed_form.family_grid import grid_intervals

    chain = make_chain("f", "RRR", [1.0, 0.7, 0.4], [(-3.0, 3.0), (1.0, 1.0004), (-3.0, 3.0)])
    model = chain.build()
    missed = 0
    rng = np.random.default_rng(4)
    for _ in range(40):
        q = np.array([rng.uniform(-3, 3), 1.0002, rng.uniform(-3, 3)])
        x, y, _ = model.fk(q)
        fi = family_intervals(chain, np.array([x]), np.array([y]))
        exact = fi.intervals(0, 0)
        assert exact, "the target is legal by construction"
        assert any(
            lo <= model.fk(q)[2] + 2 * math.pi * k <= hi for lo, hi in exact for k in (-1, 0, 1)
        )
        missed += not grid_intervals(chain, x, y)["elbow_down"]
    assert missed > 0  # the grid oracle does miss some (which is why the exact method exists)
