"""Joint-limit case suites: closed-form expectations, and every solver judged against them.

A case (TOML ``[[case]]`` table) names a chain (preset, robot, or file; with
optional ``lengths``, ``limits``, ``tip``), a ``target``, the expected target
class (``expect_class``), the expected branches within limits
(``expect_branches``; for RRR position targets, the elbows with legal φ
intervals), and optionally ``expect_boundary``, ``q0``, ``solvers`` and
``require_success``.

Checks: the closed form's class, legal branches (and boundary flag) equal the
expectations. Each numerical solver, from ``q0`` (default: the fixed start,
mid-range off a singular pose), must be *honest*: never a false success; a
success must land on an expected branch (for a family: on a legal φ interval); on a limit-blocked or
unreachable case it must not claim success. On a feasible case, the solvers in
``require_success`` (default: ``dls_restarts``) must succeed.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import Chain, load_chain
from ikcompare.models.exceptions import CaseFileError, IKCompareError
from ikcompare.models.tolerances import FAMILY_TOL, Tolerances, branch_fk_tol
from ikcompare.models.toml_fields import Fields, parse_toml, shortened
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import INFEASIBLE, TARGET_CLASSES, Family
from ikcompare.solvers.core.spec import check_spec_list
from ikcompare.solvers.core.targets import PHI_MAX, angle_in_range, check_q0
from ikcompare.solvers.solver import make_solver

DEFAULT_SOLVERS = ("dls", "dls_clamp", "dls_restarts", "qp", "qp_qpsolvers")
KEYS = {
    "name", "chain", "lengths", "limits", "tip", "target", "expect_class", "expect_branches",
    "expect_boundary", "q0", "solvers", "require_success",
}  # fmt: skip


@dataclass(frozen=True)
class Case:
    """One joint-limit case."""

    name: str
    chain: str
    target: tuple[float, ...]
    expect_class: str
    expect_branches: tuple[str, ...]
    lengths: tuple[float, ...] | None = None
    limits: tuple[tuple[float, float], ...] | None = None
    tip: str | None = None
    expect_boundary: bool | None = None
    q0: tuple[float, ...] | None = None
    solvers: tuple[str, ...] = DEFAULT_SOLVERS
    require_success: tuple[str, ...] = ("dls_restarts",)
    base_dir: str = "."


@dataclass
class CaseResult:
    """The outcome of one case."""

    case: Case
    passed: bool
    got_class: str = ""
    got_branches: tuple[str, ...] = ()
    failures: list[str] = field(default_factory=list)
    solvers: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready outcome."""
        return {
            "name": self.case.name,
            "chain": self.case.chain,
            "target": list(self.case.target),
            "passed": self.passed,
            "expect_class": self.case.expect_class,
            "got_class": self.got_class,
            "expect_branches": list(self.case.expect_branches),
            "got_branches": list(self.got_branches),
            "failures": self.failures,
            "solvers": self.solvers,
        }


def parse_cases(data: bytes | str, source: str, base_dir: str = ".") -> list[Case]:
    """Cases of a TOML document; :class:`CaseFileError` names the bad case, key and value.

    Every key is typed (CASES.md): a string where a list is expected, a number where a
    flag is expected, or an unknown key is an error, never read some other way.
    """
    raw_bytes = data.encode("utf-8") if isinstance(data, str) else data
    doc = parse_toml(raw_bytes, source, CaseFileError, "case file")
    top = Fields(doc, f"case file {source!r}", CaseFileError)
    top.allow(["case"])
    raw = doc.get("case")
    if not isinstance(raw, list) or not raw:
        raise CaseFileError(f"case file {source!r}: expected [[case]] tables", path=source)
    cases = []
    for i, c in enumerate(raw):
        name = c.get("name") if isinstance(c, dict) else None
        shown = f" ({shortened(name)!r})" if isinstance(name, str) else ""  # cut short
        where = f"{source}: case {i + 1}{shown}"
        f = Fields(c, where, CaseFileError)
        f.allow(KEYS)
        for key in ("name", "chain", "target", "expect_class"):
            f.require(key)
        target = f.numbers("target")
        assert target is not None
        if len(target) not in (2, 3):
            raise f.fail("target", "[x, y] or [x, y, phi]")
        if not angle_in_range(target):
            raise f.fail("target", f"|phi| <= {PHI_MAX:g} rad")
        solvers = f.strings("solvers")
        require = f.strings("require_success")
        try:
            for key, specs in (("solvers", solvers), ("require_success", require)):
                if specs is not None:
                    check_spec_list(specs, f"{where}: {key}")
        except IKCompareError as exc:
            raise CaseFileError(str(exc), path=source) from None
        cases.append(
            Case(
                name=f.label("name"),
                chain=f.string("chain"),
                target=target,
                expect_class=f.string("expect_class", choices=TARGET_CLASSES),
                expect_branches=f.strings("expect_branches") or (),
                lengths=f.numbers("lengths"),
                limits=f.pairs("limits"),
                tip=f.string("tip") if f.has("tip") else None,
                expect_boundary=f.boolean("expect_boundary"),
                q0=f.numbers("q0"),
                solvers=DEFAULT_SOLVERS if solvers is None else solvers,
                require_success=("dls_restarts",) if require is None else require,
                base_dir=base_dir,
            )
        )
        unknown = [r for r in cases[-1].require_success if r not in cases[-1].solvers]
        if unknown:
            raise CaseFileError(
                f"{where}: require_success names {unknown}, which the case does not run; "
                f"expected some of its solvers {list(cases[-1].solvers)}",
                path=source,
            )
    return cases


def load_cases(path: str) -> list[Case]:
    """Cases of a TOML file."""
    file = Path(path)
    if not file.is_file():
        raise CaseFileError(f"case file {path!r} does not exist", path=path)
    return parse_cases(file.read_bytes(), path, str(file.parent))


def builtin_cases() -> list[Case]:
    """The built-in suite shipped in the package."""
    text = importlib.resources.files("ikcompare").joinpath("data/builtin_cases.toml").read_text()
    return parse_cases(text, "builtin_cases.toml")


def _chain(case: Case) -> Chain:
    spec = case.chain
    if spec.endswith((".toml", ".urdf")) and not Path(spec).is_absolute():
        spec = str(Path(case.base_dir) / spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = load_chain(spec, tip=case.tip)
    if case.lengths is not None:
        chain = chain.with_lengths(list(case.lengths))
    if case.limits is not None:
        chain = chain.with_limits(list(case.limits))
    return chain


def in_radians(case: Case, revolute: list[bool]) -> Case:
    """``case`` with its angles read in degrees (revolute limits, φ, revolute q0) in radians."""
    rad = math.radians
    limits = case.limits
    if limits is not None and len(limits) == len(revolute):
        limits = tuple(
            (rad(lo), rad(hi)) if r else (lo, hi)
            for (lo, hi), r in zip(limits, revolute, strict=True)
        )
    target = case.target if len(case.target) == 2 else (*case.target[:2], rad(case.target[2]))
    q0 = case.q0
    if q0 is not None and len(q0) == len(revolute):
        q0 = tuple(rad(v) if r else v for v, r in zip(q0, revolute, strict=True))
    return dataclasses.replace(case, limits=limits, target=target, q0=q0)


@dataclass
class PreparedCase:
    """A case ready to run: its chain built, its closed form solved, its solvers made.

    Attributes:
        case: The case.
        model: The chain's built model.
        solutions: The closed form of the target.
        q0: The initial guess (validated).
        solvers: ``(name, solver, mode)`` for each of the case's solvers.
    """

    case: Case
    model: Any
    solutions: Any
    q0: np.ndarray
    solvers: list[tuple[str, Any, str]]


def prepare_case(
    case: Case, common: dict[str, Any] | None = None, scalar: bool = False, deg: bool = False
) -> PreparedCase:
    """Set ``case`` up; anything that stops it (bad input) is :class:`CaseFileError`.

    An unknown chain, a missing file, limits or a target the chain refuses, a ``q0`` of
    the wrong arity, a bad solver spec or common option: each names the case and is
    raised here, before any case runs, never recorded as a failed case. ``deg``: the
    case's angles are in degrees (:func:`in_radians`).
    """
    try:
        if deg:
            case = in_radians(case, _chain(dataclasses.replace(case, limits=None)).revolute)
        chain = _chain(case)
        model = chain.build()
        br = closed_form.solve(model, case.target)
        q0 = default_q0(chain) if case.q0 is None else check_q0(case.q0, chain.n, chain.name)
        solvers = []
        for name in case.solvers:
            solver = make_solver(model, name, common)
            mode = "scalar" if scalar or solver.batch_reason else "batch"
            solvers.append((name, solver, mode))
    except IKCompareError as exc:
        raise CaseFileError(f"case {case.name!r}: {exc}") from None
    return PreparedCase(case, model, br, q0, solvers)


def run_case(
    case: Case | PreparedCase,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    scalar: bool = False,
) -> CaseResult:
    """Check one case (:func:`prepare_case` first): a failed expectation is recorded.

    Each solver runs in the batched engine where it has a batched step (a batch of
    one), else per target; ``scalar`` forces the per-target path.
    """
    ready = case if isinstance(case, PreparedCase) else prepare_case(case, common, scalar)
    case, model, br = ready.case, ready.model, ready.solutions
    tol = tolerances or Tolerances()
    result = CaseResult(case, passed=False)
    result.got_class = br.target_class
    result.got_branches = br.legal_labels
    if br.target_class != case.expect_class:
        result.failures.append(f"class {br.target_class}, expected {case.expect_class}")
    if sorted(result.got_branches) != sorted(case.expect_branches):
        result.failures.append(
            f"legal branches {list(result.got_branches)}, expected {list(case.expect_branches)}"
        )
    if case.expect_boundary is not None and br.boundary != case.expect_boundary:
        result.failures.append(f"boundary {br.boundary}, expected {case.expect_boundary}")
    branches = [] if isinstance(br, Family) else br.branches
    fk_tol = branch_fk_tol(model.chain.reach)
    bad_fk = [b.label for b in branches if not math.isnan(b.fk_error) and b.fk_error > fk_tol]
    if bad_fk:
        result.failures.append(
            f"branches {bad_fk} do not reproduce the target (FK error > {fk_tol:.3g} m)"
        )
    for name, solver, mode in ready.solvers:
        entry: dict[str, Any] = {"solver": name, "mode": mode}
        problems = _judge(ready, solver, mode, tol, entry)
        if problems:
            entry["outcome"] += ": " + "; ".join(problems)
            result.failures.append(f"{name}: " + "; ".join(problems))
        result.solvers.append(entry)
    result.passed = not result.failures
    return result


def _judge(
    ready: PreparedCase, solver: Any, mode: str, tol: Tolerances, entry: dict[str, Any]
) -> list[str]:
    """Solve the case with one solver, fill ``entry`` and return what it did wrong."""
    case, model, br, q0 = ready.case, ready.model, ready.solutions, ready.q0
    res = solver.solve_batch([br.target], q0, mode=mode).result(0)
    v = verify(model, br, res, br.target, q0, tol)
    problems = []
    if v.false_success:
        problems.append("false success")
    if v.success and not br.lands_legally(v.branch, v.phi, FAMILY_TOL):
        problems.append(
            "landed off the legal family arcs"
            if isinstance(br, Family)
            else f"landed on {v.branch}, not a legal branch"
        )
    if br.target_class in INFEASIBLE and res.claimed_success:
        problems.append("claimed success on an infeasible case")
    name = entry["solver"]
    if br.target_class == "feasible" and name in case.require_success and not v.success:
        problems.append("required success missing")
    outcome = f"success on {v.branch}" if v.success else f"no success ({res.status})"
    entry.update(ok=not problems, outcome=outcome, status=res.status, branch=v.branch,
                 error=v.error)  # fmt: skip
    return problems


def format_results(results: list[CaseResult]) -> str:
    """A table of the outcomes."""
    lines = [f"{'':4} {'case':<62} {'class':<14} {'legal branches':<26} solvers"]
    for r in results:
        mark = "PASS" if r.passed else "FAIL"
        solvers = ", ".join(f"{s['solver']}:{'ok' if s.get('ok') else 'FAIL'}" for s in r.solvers)
        lines.append(
            f"{mark:4} {r.case.name[:62]:<62} {r.got_class:<14} "
            f"{','.join(r.got_branches) or '-':<26} {solvers}"
        )
        for f in r.failures:
            lines.append(f"{'':4}   ! {f}")
    n_pass = sum(r.passed for r in results)
    lines.append(f"{n_pass} passed, {len(results) - n_pass} failed")
    return "\n".join(lines)
