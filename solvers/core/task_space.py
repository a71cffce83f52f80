r"""The task space: what a target is, how far a result is from it, how it is read and printed.

A :class:`TaskSpace` names its coordinates and their units, says which are
angles (compared modulo :math:`2\pi`), and defines the verified task error

.. math::
   E(t, p) = \max\bigl(\lVert (t_x - p_x,\ t_y - p_y) \rVert,
   \ |t_\varphi \ominus p_\varphi|\bigr)

[m, rad] (the angle term only in a pose space; :math:`\ominus` the difference
wrapped to :math:`[-\pi, \pi]`). Two instances exist:

* :data:`POSITION`: (x, y) [m], every chain;
* :data:`PLANAR_POSE`: (x, y, φ) [m, m, rad], RRR chains (three joints for three
  task coordinates).

A target's task space is given by its length (:func:`task_space_of`): that is
the one place where the length decides. The solvers' loops, the verdict, the
batched engine, the results rows and the reports ask the task space.

Adding a task space (for example a spatial pose (p, R) for a 6-joint arm) is a
new instance with its error (position norm and rotation angle of
:math:`R_t^T R`), its kinematics (FK and a 6-row Jacobian beside
:mod:`~ikcompare.solvers.core.kinematics`) and its closed form; ``docs/DESIGN.md``
lists the files it touches.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ikcompare.models.arrays import TWO_PI, FloatArray
from ikcompare.models.exceptions import TargetError


@dataclass(frozen=True)
class TaskSpace:
    """A task space (see the module).

    Attributes:
        name: ``position`` or ``planar_pose``.
        coordinates: Coordinate names, in order (``x``, ``y``, ``phi``).
        units: Their units (``m``, ``rad``).
    """

    name: str
    coordinates: tuple[str, ...]
    units: tuple[str, ...]

    @property
    def dim(self) -> int:
        """Number of coordinates (task rows of the Jacobian)."""
        return len(self.coordinates)

    @property
    def has_angle(self) -> bool:
        """Whether the last coordinate is an angle φ [rad], compared modulo 2π."""
        return self.units[-1] == "rad"

    def error(self, target: Sequence[float], actual: Sequence[float]) -> float:
        """Verified task error E(target, actual) [m, rad] of one result (Python floats)."""
        err = math.hypot(actual[0] - target[0], actual[1] - target[1])
        if self.has_angle:
            err = max(err, abs(math.remainder(actual[2] - target[2], TWO_PI)))
        return err

    def errors(self, targets: FloatArray, actual: FloatArray) -> FloatArray:
        """(N,) :meth:`error` of (N, dim) targets and (N, ≥ dim) results, vectorised."""
        err: FloatArray = np.hypot(actual[:, 0] - targets[:, 0], actual[:, 1] - targets[:, 1])
        if self.has_angle:
            d = np.abs(np.remainder(targets[:, 2] - actual[:, 2] + math.pi, TWO_PI) - math.pi)
            err = np.maximum(err, d)
        return err

    def angle(self, target: Sequence[float]) -> float | None:
        """The target's angle φ [rad], or None in a position space."""
        return float(target[2]) if self.has_angle else None

    def format(self, target: Sequence[float], deg: bool = False) -> str:
        """``(x, y m, phi φ rad|deg)``: a target as printed."""
        text = ", ".join(f"{float(v):g}" for v in target[:2]) + " m"
        if self.has_angle:
            phi = math.degrees(target[2]) if deg else float(target[2])
            text += f", phi {phi:g} {'deg' if deg else 'rad'}"
        return f"({text})"


POSITION = TaskSpace("position", ("x", "y"), ("m", "m"))
PLANAR_POSE = TaskSpace("planar_pose", ("x", "y", "phi"), ("m", "m", "rad"))
#: Every task space, by dimension.
TASK_SPACES = {s.dim: s for s in (POSITION, PLANAR_POSE)}


def task_space_of(target: Sequence[float] | FloatArray) -> TaskSpace:
    """The task space of a target by its length (2: position, 3: planar pose)."""
    n = len(target)
    space = TASK_SPACES.get(n)
    if space is None:
        raise TargetError(f"a target has {n} values; expected 2 (x, y) or 3 (x, y, phi)", value=n)
    return space
