r"""One IK problem: a prepared model's limits, a target, an initial guess.

Task error of a configuration :math:`q` for a target :math:`t`:

.. math::

    e(q) = \begin{bmatrix} t_x - x(q) \\ t_y - y(q) \\ \operatorname{wrap}(t_\varphi - \varphi(q))
    \end{bmatrix}, \qquad \|e\|_{task} = \max(\|e_{xy}\|_2 [m],\ |e_\varphi| [rad])

(the angle row only for pose targets) with :math:`x, y, \varphi` and the
Jacobian from the chain's planar form (:class:`PlanarKinematics`) or from
Pinocchio (:meth:`ChainModel.fk_jacobian_lists`).

Limits: a box joint is clipped to :math:`[l, u]`; a full-circle joint (range
:math:`\ge 2\pi`, with ``wrap_full_circle``) is wrapped into :math:`[l, l + 2\pi)`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ikcompare.models.arrays import TWO_PI
from ikcompare.solvers.core.result import FloatArray
from ikcompare.solvers.core.targets import check_q0, check_target, target_sizes
from ikcompare.solvers.core.task_space import task_space_of

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


class JointBox:
    """A model's joint limits as the solvers use them, computed once per solver.

    Attributes:
        lower, upper: Limits [rad] or [m].
        circle: Per joint, whether it is wrapped (full circle and wrapping on).
        box: ``~circle``.
        mid: Middle of each range.
        crossable: Per joint (a list), whether a start may cross its range's gap: a
            revolute box joint whose range is narrower than 2π (:mod:`crossing`).
    """

    def __init__(self, model: ChainModel, wrap_full_circle: bool) -> None:
        """Limits of ``model``; full-circle joints wrapped if ``wrap_full_circle``."""
        self.lower = model.lower
        self.upper = model.upper
        circle = model.full_circle
        self.circle = circle if wrap_full_circle else np.zeros_like(circle)
        self.box = ~self.circle
        self.mid = 0.5 * (self.lower + self.upper)
        self.lo = self.lower.tolist()
        self.hi = self.upper.tolist()
        self.circ = self.circle.tolist()
        revolute = np.array(model.chain.revolute, dtype=bool)
        narrow = self.upper - self.lower < TWO_PI - 1e-9
        self.crossable: list[bool] = (revolute & self.box & narrow).tolist()
        self._lo_col = self.lower[:, None]
        self._hi_col = self.upper[:, None]
        self._circle_rows = [(k, self.lo[k]) for k, c in enumerate(self.circ) if c]

    def project_list(self, q: list[float]) -> list[float]:
        """Clip box joints to their limits; wrap full-circle joints into [l, l + 2π)."""
        out = []
        for v, lo, hi, circ in zip(q, self.lo, self.hi, self.circ, strict=True):
            if circ:
                out.append(lo + (v - lo) % TWO_PI)
            else:
                out.append(lo if v < lo else hi if v > hi else v)
        return out

    def wrap_list(self, q: list[float]) -> list[float]:
        """Wrap full-circle joints into [l, l + 2π); leave box joints as they are."""
        return [
            lo + (v - lo) % TWO_PI if circ else v
            for v, lo, circ in zip(q, self.lo, self.circ, strict=True)
        ]

    def project_columns(self, q: FloatArray) -> FloatArray:
        """:meth:`project_list` on configurations ``q`` (n, M), the batch axis last.

        Every box joint is clipped by one pair of calls (elementwise, so the same values
        as joint by joint; ``np.clip``'s values, a signed zero included, without its
        wrapper's cost); then each full-circle joint's row is wrapped.
        """
        out: FloatArray = np.minimum(np.maximum(q, self._lo_col), self._hi_col)
        for k, lo in self._circle_rows:
            out[k] = lo + np.remainder(q[k] - lo, TWO_PI)
        return out

    def project(self, q: FloatArray) -> FloatArray:
        """:meth:`project_list` on an array."""
        return np.array(self.project_list(q.tolist()))

    def random_legal(self, rng: np.random.Generator) -> FloatArray:
        """A uniformly random configuration within the limits."""
        hi = np.where(self.circle, self.lower + TWO_PI, self.upper)
        return self.lower + rng.random(self.lower.size) * (hi - self.lower)


Kinematics = Callable[[list[float]], tuple[list[float], list[list[float]]]]


def pinocchio_kinematics(model: ChainModel) -> Kinematics:
    """FK and Jacobian rows of a list ``q`` through Pinocchio."""

    def kin(q: list[float]) -> tuple[list[float], list[list[float]]]:
        return model.fk_jacobian_lists(np.array(q))

    return kin


class IKProblem:
    """One IK problem: model, limits, validated target and initial guess."""

    def __init__(
        self,
        model: ChainModel,
        limits: JointBox,
        target: Sequence[float],
        q0: Sequence[float] | FloatArray,
        kinematics: Kinematics | None = None,
    ) -> None:
        """Validate the target and ``q0``; raise a project exception on misuse.

        ``kinematics``: FK and Jacobian rows of a list ``q`` (default: Pinocchio's).
        """
        self.model = model
        self.kinematics = kinematics or pinocchio_kinematics(model)
        self.limits = limits
        self.target = check_target(target, target_sizes(model.chain.topology))
        q0_arr = check_q0(q0, model.nq, model.chain.name)
        self.q0 = q0_arr
        self.space = task_space_of(self.target)
        self.rows = self.space.dim

    def residual(self, q: list[float]) -> tuple[list[float], list[list[float]], float]:
        """Task error ``e`` (rows), Jacobian ``J`` (rows × n, lists) and ``‖e‖_task`` at ``q``."""
        return residual(self.kinematics, self.target, q)


def residual(
    kinematics: Kinematics, target: Sequence[float], q: list[float]
) -> tuple[list[float], list[list[float]], float]:
    """:meth:`IKProblem.residual` for a target of 2 (position) or 3 (pose) values."""
    fk, jac = kinematics(q)
    ex = target[0] - fk[0]
    ey = target[1] - fk[1]
    err = math.sqrt(ex * ex + ey * ey)  # the batched engine's arithmetic, bit for bit
    if len(target) == 3:
        d = target[2] - fk[2]
        ephi = d - TWO_PI * float(round(d / TWO_PI))
        err = max(err, abs(ephi))
        return [ex, ey, ephi], jac, err
    return [ex, ey], jac[:2], err
