r"""Every tolerance that decides a verdict, named once.

Two kinds of number must never be confused:

* a solver's **stop tolerance** (``tol`` of its loop options, ``--tol``): when
  the solver itself decides that it has converged;
* the **verdict's tolerances** (:class:`Tolerances`, ``--success-tol``): when
  ikcompare, checking the result independently with Pinocchio FK and the
  limits, calls it a success. A loose stop tolerance never loosens the verdict.

:data:`LIMIT_TOL` is also the slack of the closed form's limit checks (a
representative this close to a limit is clipped into it) and of a solver's own
claim of being within its limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ikcompare.models.exceptions import IKCompareError

#: Largest distance outside a joint limit still called within it [rad] or [m].
LIMIT_TOL = 1e-9
#: Default largest verified task error of a success: position [m] and angle [rad].
SUCCESS_TOL = 1e-6
#: Slack [rad] when placing a numerical result's φ on a legal family interval: a
#: result verified to 1e-6 m sits within about that of the exact interval ends.
FAMILY_TOL = 1e-5
#: FK error [m] of an exact branch computed in floating point.
BRANCH_FK_TOL = 1e-12


def branch_fk_tol(reach: float) -> float:
    """Largest FK error [m] of an exact branch on a chain of reach ``reach`` [m].

    A joint whose exact value lies at most :data:`LIMIT_TOL` outside its limit is
    clipped onto it (the branch is legal); the tip then moves by at most
    ``reach × LIMIT_TOL``, so the branch reproduces its target within
    :data:`BRANCH_FK_TOL` ``+ reach × LIMIT_TOL``.
    """
    return BRANCH_FK_TOL + reach * LIMIT_TOL


#: Largest end-effector angle mismatch [rad] of a 2-DoF pose target's branches.
PHI_TOL = 1e-9


class ToleranceError(IKCompareError, ValueError):
    """A tolerance is not a positive finite number."""


def _positive(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ToleranceError(f"{name} = {value!r}: expected a positive number")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ToleranceError(f"{name} = {value!r}: expected a positive finite number")
    return v


@dataclass(frozen=True)
class Tolerances:
    """The verdict's tolerances, recorded in ``run.json`` and read by the report.

    Attributes:
        success: Largest verified task error of a success: max(position [m], angle [rad]).
        limit: Largest distance outside a joint limit still within it [rad] or [m].
    """

    success: float = SUCCESS_TOL
    limit: float = LIMIT_TOL

    def __post_init__(self) -> None:
        """Validate; raise :class:`ToleranceError` naming the bad value."""
        object.__setattr__(self, "success", _positive("success tolerance", self.success))
        object.__setattr__(self, "limit", _positive("limit tolerance", self.limit))

    def to_dict(self) -> dict[str, float]:
        """JSON-ready form (``run.json``'s ``tolerances``)."""
        return {"success": self.success, "limit": self.limit}

    @staticmethod
    def from_dict(doc: object) -> Tolerances:
        """Read :meth:`to_dict`'s form; defaults for a missing entry."""
        if not isinstance(doc, dict):
            return Tolerances()
        return Tolerances(
            success=doc.get("success", SUCCESS_TOL), limit=doc.get("limit", LIMIT_TOL)
        )
