"""URDF chains: planarity, plane derivation, limit rule, and equality with presets."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from ikcompare.models import load_chain, make_chain
from ikcompare.models.exceptions import ChainFileError, IKCompareWarning, NotPlanarError
from ikcompare.models.robots import ROBOTS, robot_chain, robots_dir
from ikcompare.models.urdf_chain import urdf_chain
from ikcompare.solvers import closed_form
from tests.helpers import quiet_robot


def test_robots_found_without_loaders() -> None:
    for robot in ROBOTS.values():
        assert (robots_dir() / robot.urdf).is_file()


def test_double_pendulum_empty_range_warns_and_uses_rule() -> None:
    with pytest.warns(IKCompareWarning, match="empty range"):
        chain = robot_chain("double_pendulum_simple")
    assert chain.lower.tolist() == [-math.pi, -math.pi]
    assert chain.notes, "the rule applied is recorded on the chain"
    # the user can override the rule
    path = str(robots_dir() / ROBOTS["double_pendulum_simple"].urdf)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning when limits are given
        chain2 = urdf_chain(path, "link3", limits=[(-1.0, 1.0), (0.0, 2.0)])
    assert chain2.upper.tolist() == [1.0, 2.0]


def test_double_pendulum_plane_is_yz() -> None:
    chain = quiet_robot("double_pendulum_simple")
    assert np.allclose(np.abs(chain.plane.normal), [1.0, 0.0, 0.0])
    assert chain.lengths == pytest.approx([0.1, 0.2])
    x, y, _ = chain.build().fk(np.zeros(2))
    assert (x, y) == pytest.approx((0.0, 0.3))  # links along world +Z = 2-D y


@pytest.mark.parametrize("name", ["asr_twodof", "double_pendulum_simple"])
def test_urdf_rr_matches_equivalent_preset(name, rng) -> None:
    chain = quiet_robot(name)
    preset = make_chain("eq", "RR", chain.lengths.tolist())
    m, pm = chain.build(), preset.build()
    reach = float(sum(chain.lengths))
    checked = 0
    for _ in range(300):
        r = rng.uniform(0.0, reach)
        a = rng.uniform(-math.pi, math.pi)
        target = (r * math.cos(a), r * math.sin(a))
        b_urdf = closed_form.solve(chain, target, model=m)
        b_pre = closed_form.solve(preset, target, model=pm)
        assert b_urdf.target_class in (b_pre.target_class, "limit_blocked")
        assert sorted(b_urdf.labels) == sorted(b_pre.labels)
        for b in b_urdf.branches:
            assert b.fk_error <= 1e-12
            # same geometry: the standard angles agree with the preset's branch
            theta = chain.plane.to_standard(b.q, chain.revolute)
            ref = b_pre.branch(b.label).q
            assert math.remainder(theta[0] - ref[0], 2 * math.pi) == pytest.approx(0, abs=1e-9)
            assert math.remainder(theta[1] - ref[1], 2 * math.pi) == pytest.approx(0, abs=1e-9)
            checked += 1
    assert checked > 300


def test_ur5_subchain_matches_rrr_preset(rng) -> None:
    chain = quiet_robot("ur5")
    assert chain.topology == "RRR"
    assert chain.lengths == pytest.approx([0.425, 0.39225, 0.09465])
    preset = make_chain("eq", "RRR", chain.lengths.tolist(), [(-math.pi, math.pi)] * 3)
    m, pm = chain.build(), preset.build()
    for q in rng.uniform(-math.pi, math.pi, (100, 3)):
        x, y, phi = m.fk(q)
        b_urdf = closed_form.solve(chain, (x, y, phi), model=m)
        b_pre = closed_form.solve(preset, (x, y, phi), model=pm)
        assert sorted(b_urdf.labels) == sorted(b_pre.labels)
        assert all(b.fk_error <= 1e-12 for b in b_urdf.branches)


def test_non_planar_chain_rejected() -> None:
    path = str(robots_dir() / ROBOTS["ur5"].urdf)
    with pytest.raises(NotPlanarError, match="not parallel"):
        urdf_chain(path, "wrist_3_link", active=("shoulder_pan_joint", "shoulder_lift_joint"))
    with pytest.raises(NotPlanarError, match="6 active joints"):
        urdf_chain(path, "wrist_3_link")


def test_bad_urdf_inputs(tmp_path) -> None:
    with pytest.raises(ChainFileError, match="does not exist"):
        urdf_chain(str(tmp_path / "none.urdf"), "tip")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(ChainFileError, match="not a valid URDF"):
        urdf_chain(str(bad), "tip")
    path = str(robots_dir() / ROBOTS["asr_twodof"].urdf)
    with pytest.raises(ChainFileError, match="has no frame 'nope'"):
        urdf_chain(path, "nope")
    with pytest.raises(ChainFileError, match="needs a tip frame"):
        load_chain(path)


def test_continuous_pendulum_reads_its_joints_and_names_the_missing_tip() -> None:
    """Its continuous joints are read (one coordinate each); it has no tip frame beyond the
    last joint, which is refused by name, not as an nq = 2 joint."""
    path = str(robots_dir() / "double_pendulum_description/urdf/double_pendulum_continuous.urdf")
    with pytest.raises(NotPlanarError, match="in-plane length 0 m"):
        urdf_chain(path, "link2")
