"""The typed rows of the results files: each dataclass defines its file's columns.

Column order is field order; a ``tuple[float, ...]`` field ``q`` becomes the
columns ``q_1 … q_n`` (one per joint). :mod:`csv_io` writes and reads them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar


@dataclass(frozen=True, slots=True)
class ResultRow:
    """One numerical solve, verified (``results.csv.gz``, ``basins.csv``).

    Attributes:
        target_id: Target index in the run.
        target_set: ``legal``, ``disc``, ``grid``, ``special`` (or ``basin``'s target's set).
        x, y: Target position [m] in the chain's 2-D frame.
        phi_target: Target end-effector angle [rad] (pose targets only).
        target_class: ``feasible``, ``limit_blocked``, ``unreachable`` or ``singular``.
        boundary: Whether the target's branches coincide.
        legal_branches: Labels within limits, ``;``-separated (elbows for a family).
        n_branches: Number of exact branches (elbow families for a family).
        guess: Initial-guess kind: ``fixed``, ``random``, ``near_<label>``, ``basin_<i>_<j>``.
        guess_branch: The branch nearest the initial guess.
        across_seam: Every legal solution is across ±π from the initial guess on a
            full-circle joint (a solver treating that joint as a box must go the long
            way round; :mod:`ikcompare.compare.seam`).
        q0: Initial guess [rad] or [m].
        solver: The solver spec as given.
        status: The solver's status.
        claimed_success: The solver's own claim.
        converged: Verified task error ≤ the success tolerance.
        within_limits: Every joint within its limits (limit tolerance).
        success: ``converged and within_limits``.
        false_success: Claimed, not verified.
        error: Verified task error: max(position [m], angle [rad]).
        max_limit_violation: Largest limit violation [rad] or [m].
        iterations: Iterations used (all starts).
        restarts: Random restarts used.
        branch: Nearest exact branch (converged results only).
        phi: End-effector angle of the result [rad] (Pinocchio FK).
        on_legal_family: Family targets: whether (elbow, φ) is on a legal interval.
        q: Result configuration [rad] or [m].
    """

    #: The leading fields (``target_id`` … ``q0``) that describe the row's item, a target
    #: and an initial guess: every solver's row of an item follows the others and shares
    #: them, so the writer formats them once per run of rows (:mod:`csv_io`).
    SHARED_LEAD: ClassVar[int] = 13

    target_id: int
    target_set: str
    x: float
    y: float
    phi_target: float | None
    target_class: str
    boundary: bool
    legal_branches: str
    n_branches: int
    guess: str
    guess_branch: str
    across_seam: bool
    q0: tuple[float, ...]
    solver: str
    status: str
    claimed_success: bool
    converged: bool
    within_limits: bool
    success: bool
    false_success: bool
    error: float
    max_limit_violation: float
    iterations: int
    restarts: int
    branch: str | None
    phi: float
    on_legal_family: bool | None
    q: tuple[float, ...]

    @property
    def legal(self) -> list[str]:
        """The legal branch labels as a list."""
        return self.legal_branches.split(";") if self.legal_branches else []


@dataclass(frozen=True, slots=True)
class TimingRow:
    """Wall time [µs] of one row of ``results.csv.gz``; never repeats.

    ``timings.csv``: every row's *throughput* figure (the time per target in the solver's
    fastest mode); ``latency.csv``: the *latency* of the sampled rows (one ``solve``
    call, timed call by call; :mod:`ikcompare.compare.latency`).
    """

    row: int
    time_us: float


@dataclass(frozen=True, slots=True)
class BranchRow:
    """One exact branch of one target (``branches.csv``)."""

    target_id: int
    label: str
    within_limits: bool
    fk_error: float
    representatives: int
    q: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class IntervalRow:
    """One φ interval [rad] of a family target (``intervals.csv``): ``exists`` or ``legal``."""

    target_id: int
    elbow: str
    kind: str
    lo: float
    hi: float


@dataclass(frozen=True, slots=True)
class FamilyRow:
    """One sample q(φ) of a family target's elbow (``family.csv``)."""

    target_id: int
    elbow: str
    phi: float
    q: tuple[float, ...]
    legal: bool


@dataclass(frozen=True, slots=True)
class TraceRow:
    """Task error after one iteration of one solver on an example target (``traces.csv``)."""

    target_id: int
    solver: str
    step: int
    error: float
