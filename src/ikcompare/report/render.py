"""Render a report folder from its results files alone (no solver is imported here).

A report folder holds ``results.csv.gz`` (one row per target × initial guess ×
solver, deterministic for a seed), ``timings.csv`` (wall time per row, which
never repeats), ``branches.csv`` (every exact branch of every target), the
dense maps ``success_map.csv.gz`` and ``basin_<id>.csv.gz``, ``traces.csv``,
``intervals.csv`` and ``family.csv`` (RRR position targets), ``run.json``
(what was run, provenance); and, rendered from those files only:
``summary.json``, ``report.md``, ``report.html`` and the plots.

The verdict's tolerances and the solvers' configs are read from ``run.json``.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.forked import run_all
from ikcompare.models.arrays import FloatArray
from ikcompare.models.exceptions import ChainFileError
from ikcompare.models.tolerances import Tolerances
from ikcompare.provenance import provenance_lines
from ikcompare.report import plots
from ikcompare.report.agreement import qp_agreement
from ikcompare.report.atomic import write_atomic
from ikcompare.report.document import Doc, pct
from ikcompare.report.findings import failure_causes, findings
from ikcompare.report.recommend import TIME_TIE_PERCENT, recommendations
from ikcompare.report.summary import (
    MAIN_SETS,
    latency_summary,
    random_starts,
    success_probability,
    summarise,
)
from ikcompare.results.csv_io import RESULTS, read_csv, read_table, results_path
from ikcompare.results.map_data import MapData
from ikcompare.results.map_io import read_map
from ikcompare.results.rows import (
    BranchRow,
    FamilyRow,
    IntervalRow,
    ResultRow,
    TimingRow,
    TraceRow,
)
from ikcompare.results.table import Table


def _load(folder: Path, name: str, cls: type[Any]) -> list[Any]:
    path = folder / name
    return read_csv(path, cls)[0] if path.exists() else []


def _f(v: Any, fmt: str = ".3g") -> str:
    if v is None:
        return "–"
    return format(float(v), fmt)


def e_mode(run: dict[str, Any], solver: str) -> str:
    """How ``solver`` ran in this run: ``batch`` or ``scalar``."""
    for e in run["solvers"]:
        if e["solver"] == solver:
            return str(e.get("mode", "scalar"))
    return "scalar"


def _units(run: dict[str, Any]) -> tuple[str, str]:
    """The units of joints 1 and 2 (rad or m), for axis labels."""
    joints = run["chain"]["joints"]
    return tuple("rad" if j["type"] == "revolute" else "m" for j in joints[:2])  # type: ignore[return-value]


def _q(q: Any) -> str:
    return "–" if q is None else "[" + ", ".join(f"{float(v):.3g}" for v in q) + "]"


def _start_and_failure_tables(doc: Doc, per: dict[str, Any], solvers: list[str]) -> None:
    """Success by initial-guess kind, and how the feasible failures divide."""
    kinds = sorted({k for s in solvers for k in per[s].get("success_by_guess", {})})
    if kinds:
        doc.p(
            "Success on feasible targets by initial guess: `fixed` (mid-range, off a singular "
            "pose), `zero` (q = 0 clipped into the limits, when asked for), "
            "`random` (uniform legal), `near_legal` (a perturbed exact solution within the "
            "limits) and `near_illegal` (a perturbed exact solution that breaks a limit, "
            "clipped into the box: often next to a singular pose): runs per kind in brackets."
        )
        rows = []
        for s in solvers:
            by = per[s].get("success_by_guess", {})
            rows.append(
                [f"`{s}`"]
                + [
                    f"{pct(by[k]['success_rate'])} ({by[k]['runs']})" if k in by else "–"
                    for k in kinds
                ]
            )
        doc.table(["solver", *kinds], rows)
    doc.p(
        "Failures on feasible targets, and among them those whose every legal solution is "
        "across ±π from the start on a full-circle joint (a solver that treats ±π as a wall "
        "must go the long way round); limit violations: runs outside the limits by more than "
        "the limit tolerance, and the largest violation."
    )
    doc.table(
        ["solver", "feasible failures", "across ±π", "outside limits (runs)", "largest violation"],
        [
            [
                f"`{s}`",
                str(per[s].get("feasible_failures", "–")),
                str(per[s].get("seam_failures", "–")),
                str(per[s].get("violations_above_tol", "–")),
                _f(per[s].get("max_limit_violation"), ".1e"),
            ]
            for s in solvers
        ],
    )


def _peer_section(doc: Doc, run: dict[str, Any], per: dict[str, Any]) -> None:
    """How each peer library was configured, and its own claims beside the verdict."""
    peers = [e for e in run["solvers"] if e["config"].get("method") == "peer"]
    if not peers:
        return
    doc.h(2, "Peer libraries")
    doc.p(
        "Other IK libraries, each run on the URDF that ikcompare writes for this chain, with "
        "the same targets, initial guesses and limits, and judged by the same Pinocchio FK and "
        "limit check. Their own claim (a success flag where the library has one, else the "
        "adapter's stop test on the library's own FK) is kept beside the verdict. Its "
        "latency and time per solve are what the column *timed* says: a library called "
        "once per solve is charged that call alone, so no Python of ikcompare's around it "
        "counts against it; the presets are charged their whole `solve` call."
    )
    doc.table(
        [
            "solver",
            "version",
            "limits",
            "stop",
            "iteration cap",
            "failure signal",
            "on failure",
            "timed",
        ],
        [
            [
                f"`{e['solver']}`",
                str(e["config"].get("version", "")),
                e["config"]["adapter"]["limits"],
                e["config"]["adapter"]["stop"],
                e["config"]["adapter"]["iteration_cap"],
                e["config"]["adapter"]["failure_signal"],
                e["config"]["adapter"]["on_failure"],
                e["config"]["adapter"].get("timed", "the adapter's whole solve call"),
            ]
            for e in peers
        ],
        numeric=False,
    )
    doc.p("Configured differently from the library's defaults or from ikcompare, and why:")
    doc.bullets([f"`{e['solver']}`: {e['config']['adapter']['differs']}" for e in peers])
    doc.table(
        ["solver", "claimed, not verified", "verified, not claimed"],
        [
            [
                f"`{e['solver']}`",
                str(per[e["solver"]]["false_successes"]),
                str(per[e["solver"]].get("unclaimed_successes", "–")),
            ]
            for e in peers
        ],
    )


def _findings_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The findings section."""
    run = f.run
    doc.h(2, "Findings")
    doc.p(
        "Generated from the summary by stated rules (`ikcompare.report.findings`): the best "
        "candidate per criterion, ties named together (a baseline, a solver run on the "
        "sample only, or a solver with a false success or a run outside the limits, is never "
        "a candidate); every one-start solver more than 5 points below the best with its "
        "dominant failure cause; whether the other QP IK solvers agree with the exact box QP "
        "`qp`; the baselines; and every false success or limit violation."
    )
    doc.bullets(findings(summary, run["solvers"]))


def _recommendation_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The recommendation section: the solver to use, per job, by stated rules."""
    doc.h(2, "Recommendation")
    doc.p(
        "Generated by stated rules (`ikcompare.report.recommend`) from candidates only (no "
        "baseline, no sample-only solver, no false success, no run outside the limits): the "
        "highest success on "
        "feasible targets, equal success broken by the lower latency (latencies whose 95 % "
        "intervals of the p50 overlap are equal: those solvers are named together); for "
        "throughput, the lowest time per target (its shifted geometric mean over the "
        "targets, the table's sh.geo before normalising) within 5 points of the best success "
        f"(times within {TIME_TIE_PERCENT} % of it are equal, the run-to-run "
        "spread: those solvers are named together)."
    )
    doc.bullets(recommendations(summary, f.run["solvers"]))


def _chain_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The chain section."""
    run = f.run
    chain = run["chain"]
    doc.h(2, "Chain")
    doc.p(
        f"`{chain['name']}` ({chain['topology']}), from {chain['source']}; plane: {chain['plane']}."
    )
    doc.table(
        ["joint", "type", "length [m]", "lower", "upper"],
        [
            [j["name"], j["type"], f"{j['length']:g}", f"{j['lower']:.6g}", f"{j['upper']:.6g}"]
            for j in chain["joints"]
        ],
    )
    for note in run.get("chain_notes", []):
        doc.p(f"Note: {note}")


def _targets_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The targets section."""
    run = f.run
    doc.h(2, "Targets")
    t = run["targets"]
    kind = "pose targets (x, y, φ)" if run["pose_targets"] else "position targets (x, y)"
    doc.p(
        f"{kind}: {t['legal']} reachable within limits (FK of uniform legal q), {t['disc']} "
        f"uniform over the disc of radius {run['reach']:.4g} m, the special targets (boundaries, "
        f"origin, joints at a limit). "
        f"Initial guesses per target: fixed (q0 = {_q(t.get('fixed_guess'))}: the middle of "
        "each range, moved off a singular pose"
        + (", which it is" if t.get("fixed_guess_singular") else "")
        + f"), {t['random_guesses']} random legal, one near each exact branch"
        + (
            f", and zero (q0 = {_q(t.get('zero_guess'))}, "
            + ("a singular start" if t.get("zero_guess_singular") else "not singular here")
            + ")"
            if t.get("zero_guess") is not None
            else ""
        )
        + ". "
        f"Maps: a {round(t['grid'] ** 0.5)}² grid of targets from the fixed guess, and "
        f"{t['basin_grid']}² grids of initial guesses for the basins; their cells are in "
        "the `.csv.gz` files, not in `results.csv.gz`."
    )
    doc.table(
        ["class", "targets"],
        [[k, str(v)] for k, v in summary["target_classes"].items()],
    )


def _headline_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The headline section."""
    solvers = f.solvers
    tol = f.tol
    per = summary["solvers"]
    doc.h(2, "Headline")
    doc.p(
        f"Success = verified FK error ≤ {tol.success:g} (m, rad) **and** every joint within its "
        f"limits (≤ {tol.limit:g}). The solvers' own stop tolerances (see Solvers) do not "
        "change this verdict. Correct rejection = no success claimed on a limit-blocked or "
        "unreachable target. A false success is claimed by the solver and not confirmed by "
        "FK and limits. "
        "Two time figures on this machine (noisy; compare rows, not machines; "
        "DEFINITIONS.md): **latency** = the wall time of one `solve` call on one target, "
        "timed call by call on the same sample for every solver (the first 50 targets with "
        "all their starts, the solvers taking turns; `latency.csv`); **throughput** = the "
        "time per target when the solver solves the whole set in its fastest mode (a batched "
        "call's time divided by its targets, or one solve timed on its own for a solver that "
        "runs per target), on the CPU clock: without the turns other processes of the run "
        "had on the core (`timings.csv`). Fastest means lowest latency. sh.geo = shifted "
        "geometric mean (shift 10 µs) of the throughput, normalised to the best."
    )
    head = [
        "solver",
        "success (feasible)",
        "correct rejection",
        "outside limits",
        "false successes",
        "error p50 / p95 / max (feasible runs)",
        "iterations p50 / p95 / max (all runs)",
        "latency µs p50 / p95 (one call)",
        "throughput µs per target p50 / p95",
        "sh.geo",
    ]
    table = []
    for s in solvers:
        v = per[s]
        e, it, tm = v["error_feasible"], v["iterations"], v["time_us"]
        lat = v.get("latency_us") or {"p50": None, "p95": None}
        table.append(
            [
                f"`{s}`",
                f"{pct(v['success_rate_feasible'])} of {v['feasible_runs']}",
                f"{pct(v['correct_rejection_rate'])} of {v['infeasible_runs']}",
                pct(v["limit_violation_rate"]),
                str(v["false_successes"]),
                f"{_f(e['p50'], '.1e')} / {_f(e['p95'], '.1e')} / {_f(e['max'], '.1e')}",
                f"{_f(it['p50'], '.0f')} / {_f(it['p95'], '.0f')} / {_f(it['max'], '.0f')}",
                f"{_f(lat['p50'], '.1f')} / {_f(lat['p95'], '.1f')}",
                f"{_f(tm['p50'], '.1f')} / {_f(tm['p95'], '.1f')}",
                _f(v["time_shgeom_normalised"], ".2f"),
            ]
        )
    doc.table(head, table)
    _start_and_failure_tables(doc, per, solvers)


def _shares(v: dict[str, Any], keys: tuple[str, ...]) -> list[str]:
    """The shares ``v[k]`` for ``k`` in ``keys``, as percentages."""
    return [pct(v[k]) for k in keys]


def _random_starts_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The random starts section."""
    if "random_starts" in summary:
        rs = summary["random_starts"]
        doc.h(3, "Success from random starts, target by target")
        doc.p(
            f"The first {rs['targets']} targets reachable within limits, each from {rs['starts']} "
            "uniform random legal starts (seeded per target; `random_starts.csv.gz`): per target "
            "the share of starts that succeed, then over targets its mean and 10th percentile, "
            "and the targets solved from every start and from none. A solver that runs per "
            "target only gets the first starts of the first targets (columns targets, starts)."
        )
        doc.table(
            [
                "solver",
                "targets",
                "starts",
                "mean success",
                "p10 over targets",
                "every start",
                "no start",
            ],
            [
                [
                    f"`{s}`",
                    str(v.get("targets", rs["targets"])),
                    str(v.get("starts", rs["starts"])),
                    *_shares(v, ("mean_success", "p10_success", "all_starts", "no_start")),
                ]
                for s, v in rs["solvers"].items()
            ],
        )
    if "success_probability" in summary:
        sp = summary["success_probability"]
        doc.h(3, "Success probability over the workspace")
        doc.p(
            f"Each cell of a target grid over the workspace, from {sp['starts']} uniform random "
            "legal starts seeded per cell (`success_probability.csv.gz`, plot below): per solver, "
            "over the feasible cells it ran on, the mean share of starts that succeed, its 10th "
            "percentile, and the cells solved from every start and from none."
        )
        doc.table(
            ["solver", "cells", "mean success", "p10 over cells", "every start", "no start"],
            [
                [f"`{s}`", str(v["cells"]), *_shares(v, ("mean", "p10", "always", "never"))]
                for s, v in sp["solvers"].items()
            ],
        )


def _branches_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The branches section."""
    solvers = f.solvers
    per = summary["solvers"]
    doc.h(2, "Branches")
    doc.p(
        "Where both branches are legal: the share of successes landing on the branch nearest the "
        "initial guess. Where exactly one is legal: the shares that succeed (on the legal branch), "
        "converge onto the illegal branch, or fail."
    )
    doc.table(
        [
            "solver",
            "two legal: runs",
            "lands on nearest",
            "one legal: runs",
            "success",
            "illegal branch",
            "no convergence",
            "successes per branch",
        ],
        [
            [
                f"`{s}`",
                str(per[s]["two_legal_runs"]),
                pct(per[s]["nearest_branch_rate"]),
                str(per[s]["one_legal_runs"]),
                pct(per[s]["one_legal_success_rate"]),
                pct(per[s]["one_legal_illegal_branch_rate"]),
                pct(per[s]["one_legal_fail_rate"]),
                ", ".join(f"{k}: {n}" for k, n in per[s]["successes_per_branch"].items()) or "–",
            ]
            for s in solvers
        ],
    )
    statuses = sorted({k for s in solvers for k in per[s]["statuses"]})
    doc.p("How the runs ended (the solver's own status; `stalled` is a local minimum or a limit).")
    doc.table(
        ["solver", *statuses],
        [[f"`{s}`", *(str(per[s]["statuses"].get(k, 0)) for k in statuses)] for s in solvers],
    )


def _solvers_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The solvers section."""
    run = f.run
    summaries = f.summaries
    per = summary["solvers"]
    doc.h(2, "Solvers")
    doc.p(
        "Each solver is a preset of a method and its options; the full resolved config of "
        "each (every option) is in `run.json`."
    )
    doc.table(
        ["solver", "what it is", "runs", "stop tol", "iterations per start", "restarts"],
        [
            [
                f"`{e['solver']}`",
                summaries[e["solver"]],
                e.get("mode", "scalar")
                + (
                    f", on the sample (the first {e['sample_targets']} targets)"
                    if e.get("sample_targets")
                    else ""
                ),
                str(e["config"]["loop"]["tol"]),
                str(e["config"]["loop"]["max_iterations"]),
                str(e["config"]["loop"]["restarts"]),
            ]
            for e in run["solvers"]
        ],
        numeric=False,
    )
    _peer_section(doc, run, per)


def _map_notes(run: dict[str, Any], solvers: list[str]) -> tuple[str, str]:
    """The captions' notes on solvers mapped on a sub-grid: (basin maps, success map)."""
    coarse = [s for s in solvers if e_mode(run, s) == "scalar"]
    coarse_note = (
        f" Solvers run per target ({', '.join(f'`{s}`' for s in coarse)}) are mapped on a "
        "coarser sub-grid, drawn at that resolution."
        if coarse
        else ""
    )
    multi = [
        e["solver"]
        for e in run["solvers"]
        if e["config"]["loop"].get("restarts", 0)
        and e["solver"] in solvers
        and e["solver"] not in coarse
    ]
    success_note = coarse_note + (
        f" Solvers with random restarts ({', '.join(f'`{s}`' for s in multi)}) are mapped on "
        "that sub-grid too here: on an infeasible target they run every restart."
        if multi
        else ""
    )
    return coarse_note, success_note


#: The success-probability map's caption.
PROBABILITY_CAPTION = (
    "Success probability: per target cell, the share of random legal starts (seeded per "
    "cell) from which the solver succeeds; grey: no legal solution; white: not run (a "
    "per-target or multi-start solver runs on a sub-grid)."
)


#: A joint this close to a limit [rad] at an interval's end is the one that cuts it.
CUT_TOL = 0.05


def _cutting_joint(f: ReportFiles, tid: int, elbow: str, phi: float) -> str:
    """The joint at a limit where a legal φ interval of ``elbow`` ends (from ``family.csv``)."""
    pts = [r for r in f.family if r.target_id == tid and r.elbow == elbow]
    if not pts:
        return "?"
    near = min(pts, key=lambda r: abs(math.remainder(r.phi - phi, 2 * math.pi)))
    joints = f.run["chain"]["joints"]
    best = ("?", math.inf)
    for j, (q, joint) in enumerate(zip(near.q, joints, strict=True)):
        for side, bound in (("lower", float(joint["lower"])), ("upper", float(joint["upper"]))):
            d = abs(q - bound)
            if d < best[1]:
                best = (f"q{j + 1} at its {side} limit {bound:.4g}", d)
    # the family is sampled every 0.5°: a joint farther than that from its limit cuts nothing
    return best[0] if best[1] <= CUT_TOL else "±π, no limit"


def _family_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The self-motion families of the example targets: legal φ intervals, what cuts each."""
    ids = sorted({int(r.target_id) for r in f.family})
    if not ids:
        return
    doc.h(2, "Self-motion families")
    doc.p(
        "An RRR arm reaches a position target along a family of poses, one per end-effector "
        "angle φ and elbow. The limits keep parts of it: the legal φ intervals of each elbow "
        "(`intervals.csv`), and the joint whose limit ends each one (from the sampled family, "
        "`family.csv`). The plots below draw them."
    )
    lines = []
    for tid in ids:
        at = np.flatnonzero(f.rows["target_id"] == tid)
        where = f"x = {f.rows['x'][at[0]]:.4g} m, y = {f.rows['y'][at[0]]:.4g} m" if at.size else ""
        for elbow in ("elbow_down", "elbow_up"):
            legal = [iv for iv in f.intervals if iv.target_id == tid and iv.elbow == elbow
                     and iv.kind == "legal"]  # fmt: skip
            if not legal:
                lines.append(f"target {tid} ({where}), {elbow}: no legal φ")
                continue
            parts = [
                f"[{iv.lo:.4g}, {iv.hi:.4g}] rad (from {_cutting_joint(f, tid, elbow, iv.lo)} "
                f"to {_cutting_joint(f, tid, elbow, iv.hi)})"
                for iv in legal
            ]
            lines.append(f"target {tid} ({where}), {elbow}: legal φ in " + "; ".join(parts))
    doc.bullets(lines)


#: A figure to draw: the drawing (the PNG file names it wrote, or None), and the caption of
#: a file it wrote.
Figure = tuple[Callable[[], str | list[str] | None], Callable[[str], str]]


def _figures(f: ReportFiles) -> list[Figure]:
    """The report's figures in the order shown (each drawn from the files alone)."""
    run, mapped, folder, tol = f.run, f.mapped, f.folder, f.tol
    maps = f.maps
    success = next((m for e, m in maps.values() if e["kind"] == "success"), None)
    prob = next((m for e, m in maps.values() if e["kind"] == "probability"), None)
    coarse_note, success_note = _map_notes(run, mapped)
    figs: list[Figure] = [
        (
            lambda: plots.workspace_map(success, folder, float(run["reach"])),
            lambda _: (
                "Workspace: target classes and the set of legal branches over the map's "
                "target grid (closed form)."
            ),
        ),
        (
            lambda: plots.success_map(success, mapped, folder),
            lambda _: (
                "Per solver: outcome on each grid target from the fixed initial guess."
                + success_note
            ),
        ),
        (
            lambda: plots.arm_drawings(f.branches, f.rows, run, folder),
            lambda _: (
                "Every exact branch of an example target, drawn as an arm; wedges: joint ranges."
            ),
        ),
        (lambda: plots.probability_map(prob, mapped, folder), lambda _: PROBABILITY_CAPTION),
    ]
    for entry, data in maps.values():
        if entry["kind"] == "basin":
            figs.append(
                (
                    functools.partial(plots.basin_map, data, entry, mapped, folder, _units(run)),
                    lambda _: (
                        "Basin of attraction: initial guess (q1, q2) → branch reached."
                        + coarse_note
                    ),
                )
            )
    figs += [
        (
            lambda: plots.family_plot(f.family, f.intervals, f.rows, f.solvers, folder),
            lambda _: (
                "Self-motion family of an example target: joint angles against φ for "
                "both elbows; bold and shaded: within limits; black: solver results."
            ),
        ),
        (
            lambda: plots.distributions(f.rows, f.timings, f.solvers, folder, tol.success),
            lambda name: (
                "Distribution of "
                + (
                    "the verified error of every run on a feasible target (legal, disc and "
                    "special sets)."
                    if "error" in name
                    else "the time per target of every run (legal, disc and special sets; "
                    "see Headline)."
                )
            ),
        ),
        (
            lambda: plots.traces(f.traces, mapped, folder, tol.success),
            lambda _: (
                f"Convergence traces on example targets; dashed: success tolerance {tol.success:g}."
            ),
        ),
    ]
    return figs


def _plots_section(doc: Doc, f: ReportFiles, summary: dict[str, Any], workers: int = 1) -> None:
    """The plots section: every figure, drawn by up to ``workers`` processes."""
    doc.h(2, "Plots")
    figs = _figures(f)
    drawn = run_all([draw for draw, _ in figs], workers)
    for names, (_, caption) in zip(drawn, figs, strict=True):
        for name in [names] if isinstance(names, str) else names or []:
            if name:
                doc.image(name, caption(name))


def _files_section(doc: Doc, f: ReportFiles, summary: dict[str, Any]) -> None:
    """The files section."""
    folder = f.folder
    doc.h(2, "Files")
    files = sorted(
        p.name for p in folder.iterdir() if p.suffix in (".csv", ".json") or p.name.endswith(".gz")
    )
    doc.bullets(
        [f"[{f}]({f})" for f in files if f != "summary.json"] + ["[summary.json](summary.json)"]
    )


@dataclass(frozen=True)
class ReportFiles:
    """A report folder's files, read (what every section draws from).

    Attributes:
        folder: The report folder.
        run: ``run.json``.
        rows: ``results.csv.gz`` as columns.
        timings: ``timings.csv``: wall time per row [µs].
        branches: ``branches.csv`` as columns.
        traces, intervals, family: the other results files (typed rows).
        maps: ``file → (run.json entry, map data)``.
    """

    folder: Path
    run: dict[str, Any]
    rows: Table[ResultRow]
    timings: FloatArray
    branches: Table[BranchRow]
    traces: list[TraceRow]
    intervals: list[IntervalRow]
    family: list[FamilyRow]
    maps: dict[str, tuple[dict[str, Any], MapData]]
    latency: Table[TimingRow] | None = None

    @property
    def solvers(self) -> list[str]:
        """The solver specs, in run order."""
        return [entry["solver"] for entry in self.run["solvers"]]

    @property
    def mapped(self) -> list[str]:
        """The solvers run on every target (in the maps and traces): not the sample solvers."""
        return [e["solver"] for e in self.run["solvers"] if not e.get("sample_targets")]

    @property
    def summaries(self) -> dict[str, str]:
        """Each solver's one-line description."""
        return {entry["solver"]: entry["summary"] for entry in self.run["solvers"]}

    @property
    def tol(self) -> Tolerances:
        """The verdict's tolerances."""
        return Tolerances.from_dict(self.run.get("tolerances"))


#: The files whose tables the writer may hand over (:func:`read_files`'s ``written``).
TABLE_FILES = (RESULTS, "timings.csv", "latency.csv", "branches.csv")


def read_files(
    folder: Path,
    written: Mapping[str, Table[Any]] | None = None,
    maps: Mapping[str, MapData] | None = None,
) -> ReportFiles:
    """Read a report folder's files (``ChainFileError`` when it is not one, or they disagree).

    ``written``: file name (of :data:`TABLE_FILES`) → the table just written to that file
    by the caller, used as it is instead of parsing the file again; ``maps``: map file
    name → the map just written to it, likewise. What a file is parsed into equals what
    was written (floats round-trip through ``repr``; a test renders both ways and compares
    every file, the figures included), so a report rendered while it is published and one
    rendered again from its folder are the same; the publisher is spared reading back a
    million rows and every map.
    """
    folder = Path(folder)
    run_path = folder / "run.json"
    if not run_path.is_file():
        raise ChainFileError(f"{str(run_path)!r} does not exist: not a report folder")
    run = json.loads(run_path.read_text())
    given = dict(written or {})
    rows = given.get(RESULTS)
    if rows is None:
        rows = read_table(results_path(folder), ResultRow, index="row")
    timing_rows = given.get("timings.csv")
    if timing_rows is None:
        timing_rows = read_table(folder / "timings.csv", TimingRow)
    if len(timing_rows) != len(rows):
        raise ChainFileError(
            f"{folder}: timings.csv has {len(timing_rows)} rows, results.csv.gz {len(rows)}"
        )
    given_maps = dict(maps or {})
    dense = {
        e["file"]: (e, given_maps.get(e["file"]) or read_map(folder / e["file"], e["kind"]))
        for e in run.get("maps", [])
    }
    return ReportFiles(
        folder,
        run,
        rows,
        timing_rows["time_us"],
        _branches(folder, len(run["chain"]["joints"]), given.get("branches.csv")),
        _load(folder, "traces.csv", TraceRow),
        _load(folder, "intervals.csv", IntervalRow),
        _load(folder, "family.csv", FamilyRow),
        dense,
        _latency(folder, len(rows), given.get("latency.csv")),
    )


def _branches(folder: Path, n: int, table: Table[BranchRow] | None) -> Table[BranchRow]:
    """``branches.csv`` as columns (``table`` if given; no rows if the file is absent)."""
    if table is not None:
        return table
    path = folder / "branches.csv"
    return read_table(path, BranchRow) if path.exists() else Table.empty(BranchRow, n)


def _latency(
    folder: Path, n_rows: int, table: Table[TimingRow] | None = None
) -> Table[TimingRow] | None:
    """``latency.csv`` (None for a report made before it existed); rows checked."""
    path = folder / "latency.csv"
    if table is None:
        if not path.exists():
            return None
        table = read_table(path, TimingRow)
    at = table["row"]
    if at.size and (at.min() < 0 or at.max() >= n_rows or np.any(np.diff(at) <= 0)):
        raise ChainFileError(f"{path}: row numbers outside results.csv.gz or not increasing")
    return table


def report_summary(f: ReportFiles) -> dict[str, Any]:
    """``summary.json``: the metrics of the rows, the failure causes and the random starts."""
    run, solvers = f.run, f.solvers
    summary = summarise(f.rows, f.timings, solvers)
    for s, entry in latency_summary(f.rows, f.latency, solvers).items():
        summary["solvers"][s].update(entry)
    causes = failure_causes(f.rows, run, MAIN_SETS)
    for s in solvers:
        summary["solvers"][s]["failure_causes"] = dict(sorted(causes.get(s, {}).items()))
    starts = next((m for e, m in f.maps.values() if e["kind"] == "starts"), None)
    if starts is not None:
        summary["random_starts"] = random_starts(starts, f.mapped)
    prob = next((m for e, m in f.maps.values() if e["kind"] == "probability"), None)
    if prob is not None:
        summary["success_probability"] = success_probability(prob, f.mapped)
    agreement = qp_agreement(f.rows, run)
    if agreement:
        summary["qp_agreement"] = agreement
    summary["tolerances"] = f.tol.to_dict()
    summary["name"] = run["name"]
    summary["chain"] = run["chain"]["name"]
    summary["seed"] = run["seed"]
    summary["provenance"] = run["provenance"]
    return summary


#: The report's sections, in order (each writes its part of the document).
SECTIONS = (
    _findings_section,
    _recommendation_section,
    _chain_section,
    _targets_section,
    _headline_section,
    _random_starts_section,
    _branches_section,
    _solvers_section,
    _family_section,
    _plots_section,
    _files_section,
)


def render(
    folder: Path,
    written: Mapping[str, Table[Any]] | None = None,
    workers: int = 1,
    maps: Mapping[str, MapData] | None = None,
) -> dict[str, Any]:
    """Render ``summary.json``, ``report.md``, ``report.html`` and plots from the files alone.

    Read the files, summarise, write each section, write the documents. ``written``: the
    tables the caller has just written to the folder's table files, ``maps`` the maps
    (:func:`read_files`).
    ``workers``: processes that draw the figures (:func:`~ikcompare.forked.run_all`); the
    files are the same bytes for any number.
    """
    f = read_files(folder, written, maps)
    summary = report_summary(f)
    write_atomic(f.folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    run = f.run
    doc = Doc()
    doc.h(1, run["title"])
    doc.bullets(
        [
            *provenance_lines(run["provenance"]),
            f"seed {run['seed']}; wall time of the run {run['wall_s']} s",
        ]
    )
    for section in SECTIONS:
        if section is _plots_section:
            _plots_section(doc, f, summary, workers)
        else:
            section(doc, f, summary)
    write_atomic(f.folder / "report.md", doc.markdown())
    write_atomic(f.folder / "report.html", doc.html(f.folder, run["title"]))
    return summary
