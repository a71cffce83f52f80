"""Named solvers: presets of a method and the options they fix.

A preset is a method plus option values, never a code path of its own. The
options a preset fixes cannot be contradicted by a command-line flag (that is
an error); a spec string's own keys (``dls_restarts[restarts=5]``) override them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Preset:
    """A named solver.

    Attributes:
        method: Method name (a key of :data:`~ikcompare.solvers.methods.registry.METHODS`).
        fixed: Options this preset sets (method or loop options).
        summary: One line for help texts and reports.
        baseline: Why this preset is a baseline (a reference line that breaks a rule a
            usable solver keeps), or "" for a candidate. A report never calls a
            baseline "best", "fastest" or "recommended".
    """

    method: str
    fixed: dict[str, Any] = field(default_factory=dict)
    summary: str = ""
    baseline: str = ""


PRESETS: dict[str, Preset] = {
    "dls": Preset("dls", {}, "DLS, error-dependent damping (Sugihara), projected onto the limits"),
    "dls_fixed": Preset("dls", {"damping": "fixed"}, "DLS, fixed damping λ = 0.05, projected"),
    "dls_sigma": Preset(
        "dls",
        {"damping": "sigma"},
        "DLS, damping from the smallest singular value (Nakamura & Hanafusa), projected",
    ),
    "gn": Preset(
        "dls",
        {"damping": "none"},
        "undamped Gauss-Newton (DLS with λ = 0), projected; fails where J is singular",
        baseline="undamped: the step is unbounded where the Jacobian is singular",
    ),
    "lm": Preset(
        "lm",
        {},
        "Levenberg-Marquardt, Sugihara's rule (E + w), steps kept only if the error falls",
    ),
    "lm_chan": Preset(
        "lm",
        {"rule": "chan"},
        "Levenberg-Marquardt, Chan & Lawrence's error-damped rule (E), step acceptance",
    ),
    "lsq": Preset(
        "lsq",
        {},
        "bounded least squares: scipy.optimize.least_squares (TRF), limits as bounds, "
        "analytic Jacobian",
    ),
    "dls_restarts": Preset(
        "dls",
        {"restarts": 50, "budget": 2000},
        "DLS with up to 50 seeded random restarts (2000 iterations in all)",
    ),
    "dls_nolimits": Preset(
        "dls",
        {"limits": "ignore"},
        "DLS that ignores the joint limits (limit-unaware)",
        baseline="ignores the joint limits",
    ),
    "dls_midrange": Preset(
        "dls",
        {"secondary": "mid_range", "secondary_gain": 0.3},
        "DLS with a null-space pull to mid-range (redundant targets; Liégeois 1977)",
    ),
    "dls_box": Preset(
        "dls",
        {"wrap_full_circle": False},
        "DLS, projected, full-circle joints kept in their box (no wrapping across ±π)",
        baseline="keeps full-circle joints in their box: cannot cross ±π",
    ),
    "dls_clamp": Preset(
        "dls",
        {"limits": "clamp"},
        "DLS with the clamping loop: a joint the step would push past a limit is held on it "
        "and the step re-solved for the others (Baerlocher & Boulic 2004)",
    ),
    "qp": Preset(
        "qp",
        {},
        "QP IK, unconstrained-minimiser shortcut",
    ),
    "qp_osqp": Preset(
        "qp",
        {"backend": "osqp", "shortcut": False},
        "QP IK, a QP on every iteration (no shortcut)",
    ),
    "qp_box": Preset(
        "qp",
        {"wrap_full_circle": False},
        "QP IK, full-circle joints kept in their box (no wrapping across ±π)",
        baseline="keeps full-circle joints in their box: cannot cross ±π",
    ),
    "qp_qpsolvers": Preset(
        "qp",
        {"interface": "qpsolvers", "shortcut": False},
        "QP IK through qpsolvers.solve_problem on every iteration (no shortcut)",
    ),
}
