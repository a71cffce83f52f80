"""The task space type: its two instances, its error, and who asks it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ikcompare.models import load_chain
from ikcompare.models.exceptions import TargetError
from ikcompare.solvers.closed_form.exact import fk_error
from ikcompare.solvers.core.problem import IKProblem, JointBox
from ikcompare.solvers.core.task_space import (
    PLANAR_POSE,
    POSITION,
    TASK_SPACES,
    task_space_of,
)


def test_two_instances_by_dimension_with_names_and_units() -> None:
    assert TASK_SPACES == {2: POSITION, 3: PLANAR_POSE}
    assert POSITION.coordinates == ("x", "y") and POSITION.units == ("m", "m")
    assert PLANAR_POSE.units[-1] == "rad" and PLANAR_POSE.has_angle and not POSITION.has_angle
    for bad in ([], [1.0], [1.0, 2.0, 3.0, 4.0]):
        with pytest.raises(TargetError, match="expected 2"):
            task_space_of(bad)


def test_the_error_is_the_position_norm_and_the_wrapped_angle() -> None:
    """E = max(|Δp|, |Δφ| mod 2π): an angle 2π away is no error, an angle of π is π."""
    assert POSITION.error((1.0, 2.0), (4.0, 6.0, 9.0)) == 5.0  # φ of the result ignored
    assert PLANAR_POSE.error((0.0, 0.0, math.pi - 0.1), (0.0, 0.0, -math.pi + 0.1)) == (
        pytest.approx(0.2)
    )
    assert PLANAR_POSE.error((0.0, 0.0, 0.3), (3e-7, 4e-7, 0.3 + 2 * math.pi)) < 1e-6
    assert PLANAR_POSE.error((0.0, 0.0, 0.0), (0.0, 0.0, math.pi)) == pytest.approx(math.pi)


@pytest.mark.parametrize("space", [POSITION, PLANAR_POSE])
def test_the_vectorised_error_agrees_with_the_scalar_one(space) -> None:
    rng = np.random.default_rng(4)
    targets = rng.uniform(-8, 8, (500, space.dim))
    actual = targets[:, :] + rng.normal(0, 1e-3, (500, space.dim))
    actual = np.c_[actual, np.zeros((500, 3 - space.dim))]
    actual[:100, -1] += 2 * math.pi
    vec = space.errors(targets, actual)
    one = np.array([space.error(t, a) for t, a in zip(targets, actual, strict=True)])
    assert np.allclose(vec, one, rtol=0, atol=1e-12)


def test_the_verdict_and_the_loop_ask_the_task_space() -> None:
    model = load_chain("rrr").build()
    q = np.array([0.3, -0.4, 0.5])
    x, y, phi = model.fk(q)
    assert fk_error(model, q, (x, y)) == POSITION.error((x, y), (x, y, phi)) == 0.0
    assert fk_error(model, q, (x, y, phi + 0.25)) == pytest.approx(0.25)
    box = JointBox(model, True)
    assert IKProblem(model, box, (x, y), q).space is POSITION
    assert IKProblem(model, box, (x, y, phi), q).rows == PLANAR_POSE.dim == 3


def test_a_target_prints_in_its_units() -> None:
    assert POSITION.format((1.0, -0.5)) == "(1, -0.5 m)"
    assert PLANAR_POSE.format((1.0, 0.0, math.pi / 2), deg=True) == "(1, 0 m, phi 90 deg)"
    assert PLANAR_POSE.format((1.0, 0.0, 0.5)) == "(1, 0 m, phi 0.5 rad)"
