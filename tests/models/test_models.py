"""Chains: validation, presets, chain files, Pinocchio FK against the seed's equations."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ikcompare.models import Joint, load_chain, make_chain
from ikcompare.models.chain_file import load_chain_file
from ikcompare.models.chain_model import EE_FRAME
from ikcompare.models.exceptions import ChainError, ChainFileError, UnknownChainError
from tests.helpers import quiet_robot

angles = st.floats(-10.0, 10.0, allow_nan=False)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"length": float("nan")}, "length = nan"),
        ({"length": float("inf")}, "length = inf"),
        ({"length": -0.5}, "length = -0.5"),
        ({"lower": 1.0, "upper": 0.0}, "lower limit 1.0 is above upper limit 0.0"),
        ({"lower": float("nan")}, "lower = nan"),
        ({"type": "spherical"}, "unknown type 'spherical'"),
        ({"length": "long"}, "is not a number"),
        ({"lower": -1e300, "upper": 1e300}, "more than 10 turns"),
        ({"length": 1e200}, "expected at most 1e+06 m"),
    ],
)
def test_joint_validation_names_value(kwargs: dict, fragment: str) -> None:
    base = {"name": "j", "type": "revolute", "length": 1.0, "lower": -1.0, "upper": 1.0}
    base.update(kwargs)
    with pytest.raises(ChainError) as info:
        Joint(**base)
    assert fragment in str(info.value)
    assert "'j'" in str(info.value)


def test_zero_length_revolute_rejected() -> None:
    with pytest.raises(ChainError, match=r"length = 0\.0 m must be positive"):
        make_chain("bad", "RR", [1.0, 0.0])


def test_unsupported_topology() -> None:
    with pytest.raises(ChainError, match="unsupported joint sequence 'PR'"):
        make_chain("pr", "PR", [0.0, 1.0], [(0.0, 1.0), (-1.0, 1.0)])


def test_presets() -> None:
    rp, rr, rrr = load_chain("rp"), load_chain("rr"), load_chain("rrr")
    assert rp.topology == "RP" and rp.joints[1].lower == 0.0 and rp.joints[1].upper == 2.0
    assert rr.lengths.tolist() == [1.0, 0.7]
    assert rrr.lengths.tolist() == [1.0, 0.7, 0.4]
    with pytest.raises(UnknownChainError, match=r"unknown chain 'nope'.*rr"):
        load_chain("nope")


def test_overrides_validate(rr) -> None:
    assert rr.with_lengths([2.0, 1.0]).lengths.tolist() == [2.0, 1.0]
    with pytest.raises(ChainError, match="3 lengths given"):
        rr.with_lengths([1.0, 1.0, 1.0])
    with pytest.raises(ChainError, match="1 limits given, expected 2"):
        rr.with_limits([(0.0, 1.0)])


def test_model_has_ee_frame_and_limits(rr_limited) -> None:
    m = rr_limited.build()
    assert m.model.existFrame(EE_FRAME)
    assert m.model.lowerPositionLimit.tolist() == [-3.1416, 0.1]
    assert m.model.upperPositionLimit.tolist() == [3.1416, 2.6]


@settings(max_examples=300, deadline=None)
@given(q1=angles, q2=angles)
def test_fk_rr_matches_seed_equation_4(rr_model, q1: float, q2: float) -> None:
    x, y, phi = rr_model.fk(np.array([q1, q2]))
    assert x == pytest.approx(1.0 * math.cos(q1) + 0.7 * math.cos(q1 + q2), abs=1e-12)
    assert y == pytest.approx(1.0 * math.sin(q1) + 0.7 * math.sin(q1 + q2), abs=1e-12)
    assert math.remainder(phi - (q1 + q2), 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(theta=angles, d=st.floats(-3.0, 3.0))
def test_fk_rp_matches_seed_equation_1(rp, theta: float, d: float) -> None:
    x, y, _ = rp.build().fk(np.array([theta, d]))
    assert x == pytest.approx(d * math.cos(theta), abs=1e-12)
    assert y == pytest.approx(d * math.sin(theta), abs=1e-12)


def test_rrr_fk(rrr, rng) -> None:
    m = rrr.build()
    for q in rng.uniform(-3, 3, (200, 3)):
        x, y, _ = m.fk(q)
        c = np.cumsum(q)
        assert x == pytest.approx(float(np.dot(rrr.lengths, np.cos(c))), abs=1e-12)
        assert y == pytest.approx(float(np.dot(rrr.lengths, np.sin(c))), abs=1e-12)


@pytest.mark.parametrize("name", ["rr", "rp", "rrr", "ur5", "double_pendulum_simple"])
def test_jacobian_matches_finite_differences(name, rng) -> None:
    from tests.helpers import quiet_robot

    chain = load_chain(name) if name in ("rr", "rp", "rrr") else quiet_robot(name)
    m = chain.build()
    h = 1e-7
    for q in rng.uniform(-2, 2, (20, chain.n)):
        if chain.topology == "RP":
            q[1] = abs(q[1])
        _, jac = m.fk_jacobian(q)
        _, jac_lists = m.fk_jacobian_lists(q)
        np.testing.assert_allclose(np.array(jac_lists), jac, atol=1e-14)
        for k in range(chain.n):
            dq = np.zeros(chain.n)
            dq[k] = h
            fp, fm = np.array(m.fk(q + dq)), np.array(m.fk(q - dq))
            diff = (fp - fm) / (2 * h)
            diff[2] = math.remainder(fp[2] - fm[2], 2 * math.pi) / (2 * h)
            np.testing.assert_allclose(jac[:, k], diff, atol=1e-6)


def test_chain_file_roundtrip(tmp_path) -> None:
    f = tmp_path / "arm.toml"
    f.write_text(
        'name = "arm"\n[[joint]]\ntype = "revolute"\nlength = 1.0\nlimits = [-3.1416, 3.1416]\n'
        '[[joint]]\ntype = "revolute"\nlength = 0.7\nlimits = [0.1, 2.6]\n'
    )
    chain = load_chain(str(f))
    assert chain.name == "arm" and chain.upper.tolist() == [3.1416, 2.6]
    assert chain.lengths.tolist() == [1.0, 0.7]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[[joint]\n", "not valid TOML"),
        ("name = 'x'\n", "expected [[joint]] tables"),
        ("[[joint]]\ntype = 'revolute'\n", "needs a length"),
        ("[[joint]]\nlength = 1.0\nlimits = [1]\n", "expected [lower, upper]"),
        ("[[joint]]\nlength = 1.0\ncolour = 'red'\n", "unknown key 'colour'"),
        ("[[joint]]\nlength = -1.0\n[[joint]]\nlength = 1.0\n", "length = -1.0"),
        ("[[joint]]\nlength = 1.0\nlimits = [2.0, 1.0]\n[[joint]]\nlength = 1.0\n", "above upper"),
    ],
)
def test_malformed_chain_files(tmp_path, text: str, fragment: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises((ChainFileError, ChainError)) as info:
        load_chain_file(str(f))
    assert fragment in str(info.value)


def test_missing_chain_file() -> None:
    with pytest.raises(ChainFileError, match="does not exist"):
        load_chain("/nonexistent/arm.toml")


def test_pinocchio_default_limits_trap_avoided(rr) -> None:
    # Pinocchio's default limits are ±DBL_MAX; ours are set from the chain.
    m = rr.build()
    assert np.all(np.isfinite(m.model.lowerPositionLimit))
    q = pin.randomConfiguration(m.model)
    assert np.all(np.isfinite(q))


@pytest.mark.parametrize("name", ["rr", "rrr", "rp", "double_pendulum_simple"])
def test_fk_in_floats_has_numpys_bits_on_a_plane_of_unit_axes(name: str) -> None:
    """``fk``'s float projection (signed unit axes) against the numpy one, bit for bit: random
    and special configurations (zeros, ±π/2, ±π), on the chain's plane and on 27 others with
    axes of either sign, a shifted origin and a signed-zero tip angle."""
    import dataclasses
    import itertools
    import struct

    from ikcompare.models.chain_model import ChainModel

    def bits(t: tuple[float, ...]) -> tuple[bytes, ...]:
        return tuple(struct.pack("<d", v) for v in t)

    chain = quiet_robot(name) if name.startswith("double") else load_chain(name)
    base = chain.build()
    rng = np.random.default_rng(4)
    special = [0.0, -0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi]
    qs = [*rng.uniform(chain.lower, chain.upper, (300, chain.n))]
    qs += [np.array(p) for p in itertools.product(special, repeat=chain.n)]
    unit = [np.array(v, dtype=float) for v in ([1, 0, 0], [0, -1, 0], [-0.0, 0, -1])]
    planes = [base.plane] + [
        dataclasses.replace(base.plane, e1=a, e2=b, tip_axis=u, origin=rng.normal(size=3),
                            tip_angle=float(rng.choice([0.0, -0.0, 1.2])))
        for a, b, u in itertools.product(unit, repeat=3)
    ]  # fmt: skip
    checked = 0
    for plane in planes:
        m = ChainModel(chain, base.model, base.data, base.frame_id, plane)
        assert m._axes
        for q in qs[:: 1 if plane is base.plane else 7]:
            pin.forwardKinematics(m.model, m.data, q)
            o = pin.updateFramePlacement(m.model, m.data, m.frame_id)
            assert bits(m.fk(q)) == bits(m._project(o.translation, o.rotation)), (plane, q)
            checked += 1
    assert checked > 1000


@pytest.mark.parametrize(
    ("q", "many"),
    [
        (np.zeros(3), False),  # a joint too many
        (np.zeros((1, 2)), False),  # a batch given to fk
        ("ab", False),
        (np.zeros(2), True),  # one configuration given to fk_many
        (np.zeros((3, 5)), True),
        ([["a", "b"]], True),
    ],
)
def test_fk_refuses_a_configuration_of_the_wrong_shape(q, many: bool) -> None:
    """A ChainError naming the shape and what was expected, not Pinocchio's C++ assertion."""
    model = load_chain("rr").build()
    with pytest.raises(ChainError, match=r"expected \((N, )?2,?\), one value per joint of 'rr'"):
        (model.fk_many if many else model.fk)(q)
    assert model.fk(np.zeros(2)) == pytest.approx((1.7, 0.0, 0.0))
    assert model.fk_many(np.zeros((4, 2))).shape == (4, 3)
