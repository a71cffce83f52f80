"""``ikcompare solve``: one target, every exact branch and every solver's result."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ikcompare.compare.nearest_legal import nearest_legal
from ikcompare.compare.verify import default_q0, verify
from ikcompare.models import Chain
from ikcompare.models.exceptions import IKCompareWarning
from ikcompare.models.tolerances import LIMIT_TOL, Tolerances
from ikcompare.solvers import closed_form
from ikcompare.solvers.core.result import FloatArray, limit_violation
from ikcompare.solvers.core.task_space import task_space_of
from ikcompare.solvers.peers.registry import check_installed
from ikcompare.solvers.solver import make_solver


def solve_target(
    chain: Chain,
    target: Sequence[float],
    solvers: Sequence[str],
    q0: FloatArray | None,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
) -> dict[str, object]:
    """The ``solve --json`` object (``docs/JSON.md``) for one target."""
    tol = tolerances or Tolerances()
    model = chain.build()
    br = closed_form.solve(model, target)
    doc: dict[str, object] = {
        "chain": chain.to_dict(),
        "target": list(br.target),
        "target_class": br.target_class,
        "boundary": br.boundary,
    }
    doc.update(br.to_json())
    if br.note:
        doc["note"] = br.note
    if br.target_class in ("unreachable", "limit_blocked"):
        doc["nearest_legal"] = nearest_legal(chain, model, br.target)
    start = default_q0(chain) if q0 is None else np.asarray(q0, dtype=np.float64)
    doc["q0"] = [float(v) for v in start]
    doc["q0_given"] = q0 is not None
    outside = limit_violation(start, chain.lower, chain.upper)
    if outside > LIMIT_TOL:
        warnings.warn(
            f"q0 = {[round(float(v), 6) for v in start]} is {outside:.3g} outside the limits; "
            "limit-aware solvers start from it projected into them",
            IKCompareWarning,
            stacklevel=2,
        )
    doc["tolerances"] = tol.to_dict()
    check_installed(solvers)
    results, skipped = [], []
    for spec in solvers:
        solver = make_solver(model, spec, common)
        if len(br.target) not in solver.target_sizes:
            why = (
                "takes position targets (x, y) only, and the target is a pose (x, y, phi)"
                if len(br.target) == 3
                else "takes pose targets (x, y, phi) only, and the target is a position (x, y)"
            )
            skipped.append({"solver": spec, "why": why})
            continue
        res = solver.solve(br.target, start)
        entry = verify(model, br, res, br.target, start, tol).to_dict()
        entry["path"] = res.extras.get("path")  # which loop ran it (None: a peer's library)
        entry["config"] = solver.config.to_dict()
        results.append(entry)
    doc["results"] = results
    if skipped:
        doc["skipped"] = skipped
    return doc


def _header(
    doc: dict[str, object],
    revolute: list[bool],
    unit: str,
    target: Any,
    ang: Any,
    fmt_q: Any,
) -> list[str]:
    """The lines of ``solve``'s output before the branches: chain, target, what was used."""
    chain: Any = doc["chain"]
    lines = [
        f"chain  {chain['name']} ({chain['topology']}); plane: {chain['plane']}",
        f"target {target(doc['target'])}  class: {doc['target_class']}"
        + ("  (boundary: branches coincide)" if doc["boundary"] else ""),
    ]
    joints = chain["joints"]

    def _lim(v: float, rev: bool) -> str:
        return f"{ang(v) if rev else v:g}"

    lengths = ", ".join(f"{j['length']:g}" for j in joints)
    limits = ", ".join(
        f"{_lim(j['lower'], rev)}:{_lim(j['upper'], rev)}"
        for j, rev in zip(joints, revolute, strict=True)
    )
    lines.append(f"used   lengths [{lengths}] m; limits [{limits}] ({unit}; sliders in m)")
    if "q0" in doc:
        lines.append(
            f"q0     {fmt_q(doc['q0'])}"
            + ("" if doc.get("q0_given") else " (the fixed start: mid-range, off a singular pose)")
        )
    if doc.get("note"):
        lines.append(f"note   {doc['note']}")
    return lines


def _solution_lines(
    doc: dict[str, object],
    unit: str,
    _ang: Callable[[float], float],
    _fmt_q: Callable[[Sequence[float]], str],
) -> list[str]:
    """The exact branches (or the self-motion family) of a ``solve`` object."""
    lines: list[str] = []
    if "branches" in doc:
        lines.append("")
        lines.append(f"{'branch':<12} {'within limits':<14} {'fk error':>10}  q")
        for b in doc["branches"]:  # type: ignore[attr-defined]
            lines.append(
                f"{b['label']:<12} {'yes' if b['within_limits'] else 'no':<14} "
                f"{b['fk_error']:>10.2e}  {_fmt_q(b['q'])}"
            )
        if not doc["branches"]:
            lines.append("(no exact solution)")
    else:
        lines.append("")
        for f in doc["family"]:  # type: ignore[attr-defined]
            ex = ", ".join(f"[{_ang(a):.4f}, {_ang(b):.4f}]" for a, b in f["phi_exists"])
            lg = ", ".join(f"[{_ang(a):.4f}, {_ang(b):.4f}]" for a, b in f["phi_legal"])
            lines.append(
                f"{f['elbow']:<11} phi [{unit}] exists on {ex or 'none'}; "
                f"within limits on {lg or 'none'}"
            )
            for rep in f["representatives"]:
                lines.append(f"{'':<11} phi = {_ang(rep['phi']): .4f}: q = {_fmt_q(rep['q'])}")
    return lines


def _result_lines(
    doc: dict[str, object],
    world: object,
    unit: str,
    _ang: Callable[[float], float],
    _fmt_q: Callable[[Sequence[float]], str],
) -> list[str]:
    """One line per numerical solver's verified result."""
    lines: list[str] = []
    results: list[Any] = list(doc.get("results") or [])  # type: ignore[call-overload]
    if results:
        lines.append("")
        lines.append(
            f"{'solver':<20} {'status':<15} {'claimed':<8} {'success':<8} {'error':>9} "
            f"{'viol':>8} {'iters':>5} {'time us':>9} {'path':<7}  branch"
        )
        tips = world["results"] if isinstance(world, dict) else [None] * len(results)
        for r, tip in zip(results, tips, strict=True):
            err = r["error"]
            lines.append(
                f"{r['solver']:<20} {r['status']:<15} {r['claimed_success']!s:<8} "
                f"{r['success']!s:<8} {err:>9.2e} {r['max_limit_violation']:>8.1e} "
                f"{r['iterations']:>5} {r['time_us']:>9.1f} {r.get('path') or '-':<7}  "
                f"{r['branch'] or '-'}"
                + (f"  q = {_fmt_q(r['q'])}" if not math.isnan(err) else "")
                + (
                    f"  phi = {_ang(r['phi']): .4f} {unit}"
                    + ("" if r.get("on_legal_family") else " (not on a legal interval)")
                    if "phi" in r and r["branch"]
                    else ""
                )
                + (
                    f"  tip (world) ({tip[0]:.6g}, {tip[1]:.6g}, {tip[2]:.6g}) m"
                    if tip is not None and not math.isnan(err)
                    else ""
                )
            )
    return lines


def format_solve(doc: dict[str, object], deg: bool = False) -> str:
    """Human-readable tables of a ``solve`` object (``deg``: angles in degrees)."""
    chain = doc["chain"]
    revolute = [j["type"] == "revolute" for j in chain["joints"]]  # type: ignore[index]
    unit = "deg" if deg else "rad"

    def _target(t: Any) -> str:
        vals = [float(v) for v in t]
        return task_space_of(vals).format(vals, deg)

    def _ang(v: float) -> float:
        return math.degrees(v) if deg else v

    def _fmt_q(q: Sequence[float]) -> str:
        vals = [math.degrees(v) if deg and rev else v for v, rev in zip(q, revolute, strict=True)]
        return "[" + ", ".join(f"{v: .6f}" for v in vals) + "]" + (" (deg, m)" if deg else "")

    lines = _header(doc, revolute, unit, _target, _ang, _fmt_q)
    near = doc.get("nearest_legal")
    if isinstance(near, dict):
        r_in, r_out = near["workspace_radii"]
        lines.append(
            f"reach  {near['outside_workspace']:.6g} m outside the workspace "
            f"(tip radius {r_in:.6g} to {r_out:.6g} m, limits ignored); the closest legal pose "
            f"is {near['closest_legal_distance']:.6g} m away: q = {_fmt_q(near['closest_legal_q'])}"
            f", tip ({near['closest_legal_tip'][0]:.6g}, {near['closest_legal_tip'][1]:.6g})"
        )
    lines += _solution_lines(doc, unit, _ang, _fmt_q)
    world = doc.get("world")
    if isinstance(world, dict):
        w = world["target"]
        lines.append(f"world  target ({w[0]:.6g}, {w[1]:.6g}, {w[2]:.6g}) m")
    lines += _result_lines(doc, world, unit, _ang, _fmt_q)
    return "\n".join(lines)
