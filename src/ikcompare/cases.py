"""Joint-limit case suites: closed-form expectations, and every solver judged against them.

A case (TOML ``[[case]]`` table) names a chain (preset, robot, or file; with
optional ``lengths``, ``limits``, ``tip``), a ``target``, the expected target
class (``expect_class``), the expected branches within limits
(``expect_branches``; for RRR position targets, the elbows with legal φ
intervals), and optionally ``expect_boundary``, ``q0``, ``solvers`` and
``require_success``.

Checks: the closed form's class, legal branches (and boundary flag) equal the
expectations. Each numerical solver, from ``q0`` (default: 0 clipped to the
limits), must be *honest*: never a false success; a success must land on an
expected branch (for a family: on a legal φ interval); on a limit-blocked or
unreachable case it must not claim success. On a feasible case, the solvers in
``require_success`` (default: ``dls_restarts``) must succeed.
"""

from __future__ import annotations

import importlib.resources
import math
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import Chain, load_chain
from ikcompare.models.exceptions import CaseFileError, IKCompareError
from ikcompare.models.tolerances import FAMILY_TOL, Tolerances
from ikcompare.solvers import closed_form
from ikcompare.solvers.solution_set import INFEASIBLE, TARGET_CLASSES, Family
from ikcompare.solvers.solver import make_solver

DEFAULT_SOLVERS = ("dls", "dls_restarts", "qp", "qp_qpsolvers")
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


def _numbers(value: Any, what: str, where: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
    ):
        raise CaseFileError(f"{where}: {what} = {value!r}, expected a list of numbers")
    return tuple(float(v) for v in value)


def parse_cases(text: str, source: str, base_dir: str = ".") -> list[Case]:
    """Cases of a TOML document; :class:`CaseFileError` names the bad case and field."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"case file {source!r} is not valid TOML: {exc}", path=source) from exc
    raw = doc.get("case")
    if not isinstance(raw, list) or not raw:
        raise CaseFileError(f"case file {source!r}: expected [[case]] tables", path=source)
    cases = []
    for i, c in enumerate(raw):
        where = f"{source}: case {i + 1}" + (f" ({c.get('name')!r})" if isinstance(c, dict) else "")
        if not isinstance(c, dict):
            raise CaseFileError(f"{where} is not a table", path=source)
        unknown = set(c) - KEYS
        if unknown:
            raise CaseFileError(
                f"{where}: unknown keys {sorted(unknown)}; expected some of {sorted(KEYS)}",
                path=source,
            )
        for key in ("name", "chain", "target", "expect_class"):
            if key not in c:
                raise CaseFileError(f"{where}: missing {key!r}", path=source)
        if c["expect_class"] not in TARGET_CLASSES:
            raise CaseFileError(
                f"{where}: expect_class = {c['expect_class']!r}, expected one of "
                f"{', '.join(TARGET_CLASSES)}",
                path=source,
            )
        limits = None
        if "limits" in c:
            if not isinstance(c["limits"], list):
                raise CaseFileError(f"{where}: limits must be a list of [lo, hi]", path=source)
            pairs = [_numbers(p, "limits entry", where) for p in c["limits"]]
            if any(len(p) != 2 for p in pairs):
                raise CaseFileError(f"{where}: each limits entry must be [lo, hi]", path=source)
            limits = tuple((p[0], p[1]) for p in pairs)
        cases.append(
            Case(
                name=str(c["name"]),
                chain=str(c["chain"]),
                target=_numbers(c["target"], "target", where),
                expect_class=str(c["expect_class"]),
                expect_branches=tuple(str(b) for b in c.get("expect_branches", [])),
                lengths=_numbers(c["lengths"], "lengths", where) if "lengths" in c else None,
                limits=limits,
                tip=str(c["tip"]) if "tip" in c else None,
                expect_boundary=bool(c["expect_boundary"]) if "expect_boundary" in c else None,
                q0=_numbers(c["q0"], "q0", where) if "q0" in c else None,
                solvers=tuple(c.get("solvers", DEFAULT_SOLVERS)),
                require_success=tuple(c.get("require_success", ("dls_restarts",))),
                base_dir=base_dir,
            )
        )
    return cases


def load_cases(path: str) -> list[Case]:
    """Cases of a TOML file."""
    file = Path(path)
    if not file.is_file():
        raise CaseFileError(f"case file {path!r} does not exist", path=path)
    return parse_cases(file.read_text(encoding="utf-8"), path, str(file.parent))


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


def run_case(
    case: Case,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    scalar: bool = False,
) -> CaseResult:
    """Check one case (never raises for a bad case: the failure is recorded).

    Each solver runs in the batched engine where it has a batched step (a batch of
    one), else per target; ``scalar`` forces the per-target path.
    """
    tol = tolerances or Tolerances()
    result = CaseResult(case, passed=False)
    try:
        chain = _chain(case)
        model = chain.build()
        br = closed_form.solve(model, case.target)
    except IKCompareError as exc:
        result.failures.append(f"could not set up the case: {exc}")
        return result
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
    bad_fk = [b.label for b in branches if not math.isnan(b.fk_error) and b.fk_error > 1e-12]
    if bad_fk:
        result.failures.append(f"branches {bad_fk} do not reproduce the target (FK error > 1e-12)")
    q0 = np.array(case.q0) if case.q0 is not None else default_q0(chain)
    infeasible = br.target_class in INFEASIBLE
    for name in case.solvers:
        entry: dict[str, Any] = {"solver": name}
        try:
            solver = make_solver(model, name, common)
            mode = "scalar" if scalar or solver.batch_reason else "batch"
            res = solver.solve_batch([br.target], q0, mode=mode).result(0)
            entry["mode"] = mode
        except IKCompareError as exc:
            entry.update(ok=False, outcome=f"error: {exc}")
            result.failures.append(f"{name}: {exc}")
            result.solvers.append(entry)
            continue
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
        if infeasible and res.claimed_success:
            problems.append("claimed success on an infeasible case")
        if br.target_class == "feasible" and name in case.require_success and not v.success:
            problems.append("required success missing")
        if v.success:
            outcome = f"success on {v.branch}"
        else:
            outcome = f"no success ({res.status})"
        entry.update(ok=not problems, outcome=outcome, status=res.status, branch=v.branch,
                     error=v.error)  # fmt: skip
        if problems:
            entry["outcome"] += ": " + "; ".join(problems)
            result.failures.append(f"{name}: " + "; ".join(problems))
        result.solvers.append(entry)
    result.passed = not result.failures
    return result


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
