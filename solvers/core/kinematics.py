r"""FK and Jacobian of a planar chain from its structure, for arrays of configurations.

Derived from the chain's Pinocchio model through its plane map
(:class:`~ikcompare.models.plane_map.PlaneMap`): standard coordinates
:math:`\theta_i = s_i q_i + o_i` (revolute) and :math:`d_i = q_i` (prismatic),
and with :math:`\Theta_k = \sum_{i \le k,\ i\ \mathrm{revolute}} \theta_i`

.. math::

    p = \sum_k (l_k + d_k)\,(\cos\Theta_k, \sin\Theta_k), \qquad \varphi = \Theta_n

(:math:`d_k = 0` for a revolute joint; :math:`l_k` [m] the link length, or a
slider's tip offset). The Jacobian columns, in model coordinates:

.. math::

    \frac{\partial (p, \varphi)}{\partial q_k} =
    \begin{cases} s_k\,(-(p_y - a_{k,y}),\ p_x - a_{k,x},\ 1) & \text{revolute} \\
    (\cos\Theta_k, \sin\Theta_k, 0) & \text{prismatic} \end{cases}

with :math:`a_k` the position of joint :math:`k`'s axis [m]. Construction
checks these against Pinocchio's FK and frame Jacobian at seeded random
configurations (to :data:`CHECK_TOL`): the batched solvers' kinematics are the
model's, and the verdict on their results still comes from Pinocchio.
"""

from __future__ import annotations

import math

import numpy as np

from ikcompare.models import ChainModel
from ikcompare.models.arrays import TWO_PI
from ikcompare.models.exceptions import SolverError
from ikcompare.solvers.core.result import FloatArray

#: Largest disagreement with Pinocchio accepted at construction [m], [rad].
CHECK_TOL = 1e-9
#: Configurations at which the derivation is checked.
CHECK_SAMPLES = 16


class PlanarKinematics:
    """Vectorised (x, y, φ) and the 3 × n planar Jacobian of one chain.

    Attributes:
        n: Number of joints.
        revolute: Per joint, whether it is revolute.
        signs, offsets: :math:`s_i`, :math:`o_i` of the plane map.
        lengths: :math:`l_i` [m].
    """

    def __init__(self, model: ChainModel) -> None:
        """Derive the kinematics of ``model``; :class:`SolverError` if Pinocchio disagrees."""
        chain = model.chain
        self.n = chain.n
        self.revolute = tuple(chain.revolute)
        self.signs = np.array(chain.plane.signs, dtype=np.float64)
        self.offsets = np.array(chain.plane.offsets, dtype=np.float64)
        self.lengths = np.array(chain.lengths, dtype=np.float64)
        self._rev = [i for i, r in enumerate(self.revolute) if r]
        self._plain = [
            bool(r and sg == 1.0 and o == 0.0)
            for r, sg, o in zip(self.revolute, chain.plane.signs, chain.plane.offsets, strict=True)
        ]
        self._joints = list(
            zip(
                self.revolute,
                self._plain,
                [float(v) for v in self.signs],
                [float(v) for v in self.offsets],
                [float(v) for v in self.lengths],
                strict=True,
            )
        )
        self._all_revolute = all(self.revolute)
        self._all_plain = all(self._plain)
        self._unit_signs = bool(np.all(self.signs == 1.0))
        self._signs_col = self.signs[:, None]
        self._offsets_col = self.offsets[:, None]
        self._lengths_col = self.lengths[:, None]
        self._check(model)

    def fk_jacobian_lists(self, q: list[float]) -> tuple[list[float], list[list[float]]]:
        """FK ``[x, y, φ]`` and the Jacobian rows of one configuration, in plain floats.

        The same formulas as :meth:`fk_jacobian` (the per-target solvers' fast path).
        """
        cum = px = py = 0.0
        ax: list[float] = []
        ay: list[float] = []
        cs: list[float] = []
        sn: list[float] = []
        for v, (rev, plain, sign, off, length) in zip(q, self._joints, strict=True):
            if rev:
                cum += v if plain else sign * v + off
                reach = length
            else:
                reach = length + v
            ax.append(px)
            ay.append(py)
            c, s = math.cos(cum), math.sin(cum)
            cs.append(c)
            sn.append(s)
            px += reach * c
            py += reach * s
        row0, row1, row2 = [], [], []
        for k, (rev, _plain, sign, _off, _length) in enumerate(self._joints):
            if rev:
                row0.append(-sign * (py - ay[k]))
                row1.append(sign * (px - ax[k]))
                row2.append(sign)
            else:
                row0.append(cs[k])
                row1.append(sn[k])
                row2.append(0.0)
        return [px, py, (cum + math.pi) % TWO_PI - math.pi], [row0, row1, row2]

    def fk(self, q: FloatArray) -> FloatArray:
        """(N, 3) end-effector (x [m], y [m], φ [rad]) of (N, n) configurations ``q``."""
        return self.fk_jacobian(q)[0]

    def fk_jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(N, 3) FK and (N, 3, n) Jacobian d(x, y, φ)/dq of (N, n) configurations ``q``."""
        fk, jac = self.fk_jacobian_t(np.ascontiguousarray(np.asarray(q, dtype=np.float64).T))
        return fk.T, np.moveaxis(jac, -1, 0)

    def fk_jacobian_t(self, q: FloatArray, rows: int = 3) -> tuple[FloatArray, FloatArray]:
        """FK (rows, M) and Jacobian (rows, n, M) of ``q`` (n, M): the batch axis last.

        The batched engine's layout: every row is a contiguous (M,) array.
        ``rows = 2`` leaves out φ and its Jacobian row (position targets).
        """
        if self._all_revolute:
            return self._revolute_t(q, rows)
        m = q.shape[1]
        n = self.n
        jac = np.empty((rows, n, m))
        cum = np.zeros(m)
        px = np.zeros(m)
        py = np.zeros(m)
        c = np.empty(m)
        s = np.empty(m)
        tmp = np.empty(m)
        dirs: list[tuple[FloatArray, FloatArray]] = []
        for k in range(n):
            rev, plain, sign, off, length = self._joints[k]
            if rev:
                if plain:
                    np.add(cum, q[k], out=cum)
                else:
                    np.multiply(q[k], sign, out=tmp)
                    tmp += off
                    cum += tmp
            # the joint's axis (completed below)
            jac[0, k] = py
            jac[1, k] = px
            np.cos(cum, out=c)
            np.sin(cum, out=s)
            if rev:
                px += length * c
                py += length * s
            else:
                dirs.append((c.copy(), s.copy()))
                reach = q[k] + length
                px += reach * c
                py += reach * s
        d = 0
        for k in range(n):
            rev, _plain, sign, _off, _length = self._joints[k]
            if rev:
                np.subtract(jac[0, k], py, out=jac[0, k])  # -(p_y - a_y)
                np.subtract(px, jac[1, k], out=jac[1, k])  # p_x - a_x
                if sign != 1.0:
                    jac[0, k] *= sign
                    jac[1, k] *= sign
                if rows == 3:
                    jac[2, k] = sign
            else:
                jac[0, k], jac[1, k] = dirs[d]
                d += 1
                if rows == 3:
                    jac[2, k] = 0.0
        fk = np.empty((rows, m))
        fk[0] = px
        fk[1] = py
        if rows == 3:
            fk[2] = np.remainder(cum + math.pi, TWO_PI) - math.pi
        return fk, jac

    def _revolute_t(self, q: FloatArray, rows: int) -> tuple[FloatArray, FloatArray]:
        """:meth:`fk_jacobian_t` of an all-revolute chain, a few whole-array calls per joint.

        The same sums in the same order as the general loop (from 0.0, joint by joint);
        the cosines, sines and link vectors of all joints come from one call each.
        """
        n, m = self.n, q.shape[1]
        theta = q if self._all_plain else q * self._signs_col + self._offsets_col
        cum = np.empty((n, m))
        np.add(theta[0], 0.0, out=cum[0])
        for k in range(1, n):
            np.add(cum[k - 1], theta[k], out=cum[k])
        link = np.empty((2, n, m))  # per joint, its link's (y, x) components
        np.sin(cum, out=link[0])
        np.cos(cum, out=link[1])
        link *= self._lengths_col
        jac = np.empty((rows, n, m))
        axes = jac[:2]  # joint k's axis (a_y, a_x): the sums of the links before it
        axes[:, 0] = 0.0
        for k in range(1, n):
            np.add(axes[:, k - 1], link[:, k - 1], out=axes[:, k])
        fk = np.empty((rows, m))
        np.add(axes[:, n - 1], link[:, n - 1], out=fk[1::-1])  # (p_y, p_x)
        ay, ax, px, py = jac[0], jac[1], fk[0], fk[1]
        np.subtract(ay, py, out=ay)  # -(p_y - a_y)
        np.subtract(px, ax, out=ax)  # p_x - a_x
        if not self._unit_signs:
            jac[:2] *= self._signs_col
        if rows == 3:
            jac[2] = self._signs_col
            fk[2] = np.remainder(cum[n - 1] + math.pi, TWO_PI) - math.pi
        return fk, jac

    def _check(self, model: ChainModel) -> None:
        chain = model.chain
        rng = np.random.default_rng(12345)
        lo = np.maximum(chain.lower, -math.pi)
        hi = np.minimum(chain.upper, math.pi)
        hi = np.where(hi > lo, hi, lo + 1.0)
        qs = lo + rng.random((CHECK_SAMPLES, self.n)) * (hi - lo)
        fk, jac = self.fk_jacobian(qs)
        worst = 0.0
        for i, q in enumerate(qs):
            ref, ref_jac = model.fk_jacobian(q)
            fk_l, jac_l = self.fk_jacobian_lists(q.tolist())
            worst = max(worst, float(np.abs(np.array(fk_l) - fk[i]).max()))
            worst = max(worst, float(np.abs(np.array(jac_l) - jac[i]).max()))
            d = np.abs(np.array(ref[:2]) - fk[i, :2])
            dphi = abs(math.remainder(ref[2] - fk[i, 2], 2.0 * math.pi))
            worst = max(worst, float(d.max()), dphi, float(np.abs(ref_jac - jac[i]).max()))
        if not worst <= CHECK_TOL:
            raise SolverError(
                f"chain {chain.name!r}: its planar kinematics disagree with Pinocchio by "
                f"{worst:.3g}; expected <= {CHECK_TOL:g} (use the per-target path)"
            )


def planar_kinematics(model: ChainModel) -> PlanarKinematics:
    """The model's planar kinematics, derived and checked once per model."""
    kin = model.derived.get("planar_kinematics")
    if not isinstance(kin, PlanarKinematics):
        kin = PlanarKinematics(model)
        model.derived["planar_kinematics"] = kin
    return kin
