r"""Cartesian paths in the chain's plane, sampled by arc length.

Kinds (:class:`PathSpec`):

* ``line``: from :math:`A` to :math:`B`;
* ``arc``: centre :math:`c`, radius :math:`r`, from angle :math:`\alpha_0` to
  :math:`\alpha_1` [rad] (either way round, by the sign of :math:`\alpha_1 - \alpha_0`);
* ``circle``: centre, radius and start angle, one full turn back to the start;
* ``polyline``: through its points in order;
* ``points``: the given points as they are (no resampling).

A path of length :math:`L` is sampled at ``steps`` points :math:`s_k = L\,k/(N-1)`
[m], :math:`k = 0 … N-1` (both ends included). For pose targets (RRR ``--pose``),
:math:`\varphi` is constant, linear in :math:`s` from :math:`\varphi_0` to
:math:`\varphi_1`, or given per point (``points`` only).

Bounds: 2 to :data:`MAX_STEPS` steps; every coordinate finite and within
:data:`SPAN` × the chain's reach of the base, every angle within ±1e6 rad; a radius in
(0, that bound]; a line, an arc or a polyline of non-zero length. Anything else is a
:class:`PathError` (exit 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ikcompare.models.exceptions import IKCompareError
from ikcompare.solvers.core.targets import PHI_MAX

KINDS = ("line", "arc", "circle", "polyline", "points")
#: Largest number of steps of one path.
MAX_STEPS = 5000
#: Default number of steps.
STEPS = 100
#: Every point within this many reaches of the base.
SPAN = 10.0
#: Most points of a polyline or a list of points.
MAX_POINTS = 5000


class PathError(IKCompareError, ValueError):
    """A path is malformed or out of its bounds."""


@dataclass(frozen=True)
class PathSpec:
    """One path, as data.

    Attributes:
        kind: One of :data:`KINDS`.
        points: ``line``: (A, B); ``polyline``/``points``: every point (x, y [, φ]) [m, rad];
            ``arc``/``circle``: ((cx, cy),).
        radius: Arc or circle radius [m].
        angles: (α0, α1) of an arc, (α0,) of a circle [rad].
        steps: Samples (ignored by ``points``).
        phi: Pose targets only: (φ,) constant, (φ0, φ1) linear in s, or () for none
            (position targets, or φ per point).
        name: A label for tables and files.
    """

    kind: str
    points: tuple[tuple[float, ...], ...]
    radius: float = 0.0
    angles: tuple[float, ...] = ()
    steps: int = STEPS
    phi: tuple[float, ...] = ()
    name: str = "path"


@dataclass(frozen=True)
class SampledPath:
    """A path's targets and arc length.

    Attributes:
        spec: What was sampled.
        s: (N,) arc length at each step [m].
        targets: (N, 2) positions or (N, 3) poses (x, y, φ).
    """

    spec: PathSpec
    s: np.ndarray
    targets: np.ndarray

    @property
    def length(self) -> float:
        """The path's length [m]."""
        return float(self.s[-1])


def _check_point(p: Sequence[float], bound: float, what: str) -> None:
    for v in p:
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise PathError(f"{what} {list(p)}: expected finite numbers")
    if math.hypot(p[0], p[1]) > bound:
        raise PathError(
            f"{what} ({p[0]:g}, {p[1]:g}) is {math.hypot(p[0], p[1]):.3g} m from the base; "
            f"expected at most {bound:g} m ({SPAN:g} × the reach)"
        )


def _polyline(points: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points along the polyline, equally spaced in arc length, and their s."""
    seg = np.hypot(*np.diff(points[:, :2], axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.linspace(0.0, cum[-1], n)
    xy = np.stack([np.interp(s, cum, points[:, i]) for i in range(2)], axis=1)
    return s, xy


def sample(spec: PathSpec, reach: float, pose: bool) -> SampledPath:
    """The path's targets at its steps (see the module); :class:`PathError` if malformed."""
    if spec.kind not in KINDS:
        raise PathError(f"path kind {spec.kind!r}: expected one of {', '.join(KINDS)}")
    if spec.kind != "points" and not 2 <= spec.steps <= MAX_STEPS:
        raise PathError(f"steps {spec.steps}: expected an integer from 2 to {MAX_STEPS}")
    bound = SPAN * reach
    pts = spec.points
    if len(pts) > MAX_POINTS:
        raise PathError(f"{len(pts)} points: expected at most {MAX_POINTS}")
    for k, p in enumerate(pts):
        size = 3 if pose and spec.kind == "points" and not spec.phi else 2
        if len(p) != size:
            raise PathError(f"point {k + 1} {list(p)}: expected {size} coordinates")
        _check_point(p, bound, f"point {k + 1}")
    for v in (*spec.phi, *spec.angles, spec.radius):
        if not math.isfinite(v):
            raise PathError(f"path value {v}: expected a finite number")
    for v in (*spec.phi, *spec.angles, *(p[2] for p in pts if len(p) == 3)):
        if not abs(v) <= PHI_MAX:
            raise PathError(f"path angle {v:g} rad: expected |angle| <= {PHI_MAX:g} rad")
    if pose and spec.kind != "points" and not spec.phi:
        raise PathError("pose targets: give phi (one value, or phi0:phi1 along the path)")
    if not pose and spec.phi:
        raise PathError("phi applies to pose targets only (--pose, an RRR chain)")
    n = spec.steps
    if spec.kind in ("line", "polyline", "points"):
        need = 2
        if len(pts) < need:
            what = "a path of points" if spec.kind == "points" else f"a {spec.kind}"
            raise PathError(f"{what} needs at least {need} points; got {len(pts)}")
        arr = np.array(pts, dtype=np.float64)
        if spec.kind == "line" and len(pts) != 2:
            raise PathError(f"a line has two points (A:B); got {len(pts)}")
        if spec.kind == "points":
            seg = np.hypot(*np.diff(arr[:, :2], axis=0).T)
            s = np.concatenate([[0.0], np.cumsum(seg)])
            xy = arr[:, :2]
        else:
            s, xy = _polyline(arr, n)
        if s[-1] <= 0.0:
            raise PathError(f"the {spec.kind} has zero length: its points coincide")
        per_point_phi = arr[:, 2] if arr.shape[1] == 3 else None
    else:
        if len(pts) != 1 or len(pts[0]) != 2:
            raise PathError(f"an {spec.kind} has one centre (cx, cy)")
        if not 0.0 < spec.radius <= bound:
            raise PathError(f"radius {spec.radius:g}: expected a value in (0, {bound:g}] m")
        a0 = spec.angles[0] if spec.angles else 0.0
        a1 = spec.angles[1] if spec.kind == "arc" else a0 + 2.0 * math.pi
        if spec.kind == "arc" and (len(spec.angles) != 2 or a0 == a1):
            raise PathError("an arc needs two different angles a0:a1 [rad]")
        a = np.linspace(a0, a1, n)
        cx, cy = pts[0]
        xy = np.stack([cx + spec.radius * np.cos(a), cy + spec.radius * np.sin(a)], axis=1)
        s = np.abs(a - a0) * spec.radius
        for k, p in enumerate(xy):
            _check_point(p.tolist(), bound, f"the {spec.kind}'s point {k + 1}")
        per_point_phi = None
    if not pose:
        return SampledPath(spec, s, xy)
    if spec.phi:
        length = s[-1]
        phi0, phi1 = spec.phi[0], spec.phi[-1]
        phi = phi0 + (phi1 - phi0) * (s / length)
    else:
        assert per_point_phi is not None
        phi = per_point_phi
    return SampledPath(spec, s, np.column_stack([xy, phi]))
