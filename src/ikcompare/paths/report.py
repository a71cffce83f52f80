"""Path reports: a path study run, written atomically, with Findings and pictures.

A path report folder holds ``run.json`` (what was run), ``path_steps.csv.gz`` (one row
per path × step × solver: the :class:`~ikcompare.paths.tracking.PathStep` fields but the
time, deterministic for a seed), ``path_timings.csv`` (the time of each row's call, which
never repeats), ``summary.json`` (per path the exact track and the solver summaries),
``report.md``, ``report.html`` and per path two pictures.

**Findings** (per path, by stated rules): the switches the exact track needs and their
windows; the solvers that complete the path, named together; each one that fails, with
its first failed s; every avoidable flip; the forced flips; every solver whose largest
jump exceeds the exact track's by more than the jump threshold. **Recommendation**: among
the candidates (no baseline: ``run.json`` ``solvers[].baseline``), the highest mean
completion over the paths, then the fewest avoidable flips, then the lowest median
latency per step; ties (equal completion and flips) named together, and among them every
one whose latency per step is within :data:`~ikcompare.report.recommend.TIME_TIE`
of the lowest named as fast: a median of one solver's calls has no interval here, and
two candidates' per-step latencies are often within a few per cent.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.folders import check_name, check_replaceable
from ikcompare.paths.compare import compare_path
from ikcompare.paths.plots import joint_trajectories, path_panels
from ikcompare.paths.study import PathStudy
from ikcompare.provenance import provenance, provenance_lines
from ikcompare.report.atomic import staged_folder
from ikcompare.report.document import Doc, counted, pct
from ikcompare.report.recommend import TIME_TIE_PERCENT, as_fast
from ikcompare.results.csv_io import save
from ikcompare.solvers.config.resolve import resolve

STEP_COLUMNS = ("path", "step", "s", "x", "y", "phi", "solver", "status", "success", "error",
                "violation", "branch", "flip", "jump")  # fmt: skip


def run_study(study: PathStudy) -> list[dict[str, Any]]:
    """Every path of the study with every solver (:func:`compare_path`)."""
    pose = study.pose
    return [
        compare_path(study.chain, case.spec, study.solvers, case.start, pose)
        for case in study.paths
    ]


def _steps_csv(study: PathStudy, docs: list[dict[str, Any]]) -> tuple[str, str]:
    """``path_steps.csv`` and ``path_timings.csv`` as text (floats by ``repr``)."""
    n = study.chain.n
    a, b = io.StringIO(), io.StringIO()
    steps, times = csv.writer(a, lineterminator="\n"), csv.writer(b, lineterminator="\n")
    steps.writerow([*STEP_COLUMNS, *(f"q_{j + 1}" for j in range(n))])
    times.writerow(["row", "time_us"])
    row = 0
    for case, doc in zip(study.paths, docs, strict=True):
        for st in doc["steps"]:
            jump = "" if st["jump"] is None else repr(st["jump"])
            t = doc["targets"][st["step"]]
            phi = repr(t[2]) if len(t) == 3 else ""
            steps.writerow([
                case.spec.name, st["step"], repr(st["s"]), repr(t[0]), repr(t[1]), phi,
                st["solver"], st["status"],
                str(st["success"]).lower(), repr(st["error"]), repr(st["violation"]),
                st["branch"], str(st["flip"]).lower(), jump, *(repr(v) for v in st["q"]),
            ])  # fmt: skip
            times.writerow([row, f"{st['time_us']:.3f}"])
            row += 1
    return a.getvalue(), b.getvalue()


def _names(solvers: list[str]) -> str:
    return ", ".join(f"`{s}`" for s in solvers)


def path_findings(doc: dict[str, Any], about: str) -> list[str]:
    """The findings of one path (see the module)."""
    e, per = doc["exact"], doc["solvers"]
    out = [f"What a correct solver does: {about}."] if about else []
    windows = ", ".join(f"s ∈ [{a:.3g}, {b:.3g}] m" for a, b in e["windows_s"])
    gaps = len(e["steps_without_legal_branch"])
    out.append(
        f"The exact track needs {counted(e['switches'], 'branch switch', 'branch switches')}"
        + (f" (windows {windows})" if windows else "")
        + f"; its largest joint jump is {e['max_jump']:.3g}"
        + (f"; {counted(gaps, 'step has', 'steps have')} no legal solution" if gaps else "")
        + " (`summary.json` exact)."
    )
    full = [r["solver"] for r in per if r["completion"] == 1.0]
    if full:
        out.append(f"Complete the path: {_names(full)}.")
    for r in per:
        if r["completion"] < 1.0:
            out.append(
                f"`{r['solver']}` solves {pct(r['completion'])} of the steps, first failing "
                f"at s = {r['first_failure_s']:.3g} m."
            )
        if r["flips_avoidable"]:
            flips = _flips(r["flips_avoidable"])
            out.append(f"`{r['solver']}`: {flips}.")
        if r["flips_forced"]:
            flips = counted(r["flips_forced"], "forced flip", "forced flips")
            out.append(f"`{r['solver']}`: {flips}, inside a window.")
        exact_jump = r["exact_max_jump"]
        if exact_jump is not None and r["max_jump"] > exact_jump + doc["jump_threshold"]:
            out.append(
                f"`{r['solver']}` jumps by up to {r['max_jump']:.3g}, where the exact track's "
                f"largest jump is {exact_jump:.3g}."
            )
    return out


def _flips(n: int) -> str:
    return counted(n, "avoidable flip", "avoidable flips")


def recommendation(docs: list[dict[str, Any]], baselines: dict[str, str]) -> str:
    """The solver to track paths with on this chain (see the module)."""
    names = [r["solver"] for r in docs[0]["solvers"]] if docs else []
    candidates = [s for s in names if not baselines.get(s)]
    if not candidates:
        return "No candidate: every solver is a baseline."

    def figures(s: str) -> tuple[float, int, float]:
        rows = [r for d in docs for r in d["solvers"] if r["solver"] == s]
        completion = float(np.mean([r["completion"] for r in rows]))
        avoidable = sum(int(r["flips_avoidable"] or 0) for r in rows)
        latency = float(np.median([r["latency_us_p50"] for r in rows]))
        return completion, avoidable, latency

    ranked = sorted(candidates, key=lambda s: (-figures(s)[0], figures(s)[1], figures(s)[2]))
    best = ranked[0]
    c, a, lat = figures(best)
    ties = [s for s in ranked if figures(s)[:2] == (c, a)]
    fast = as_fast(lat, ties[1:], lambda s: figures(s)[2])
    text = (
        f"**Tracking paths on this chain:** {_names(ties)}: mean completion {pct(c)} over "
        f"{counted(len(docs), 'path', 'paths')}, {_flips(a)}; `{best}` the fastest of them at "
        f"{lat:.1f} µs per step"
    )
    if fast:
        text += f"; as fast (within {TIME_TIE_PERCENT} %): " + ", ".join(
            f"`{s}` ({figures(s)[2]:.1f} µs)" for s in fast
        )
    text += "."
    rest = [s for s in ranked if s not in ties]
    if rest:
        c2, a2, _ = figures(rest[0])
        text += f" Runner-up `{rest[0]}`: {pct(c2)}, {_flips(a2)}."
    return text


TABLE_HEAD = [
    "solver",
    "completion",
    "first failed s",
    "flips (avoidable / forced)",
    "largest jump (exact)",
    "jumps",
    "travel ÷ least",
    "µs per step",
]


def _g(v: Any, fmt: str = ".3g") -> str:
    return "–" if v is None else format(v, fmt)


def _table_row(r: dict[str, Any]) -> list[str]:
    """One solver's row of a path's table."""
    return [
        f"`{r['solver']}`",
        pct(r["completion"]),
        _g(r["first_failure_s"]),
        f"{r['flips']} ({_g(r['flips_avoidable'], 'd')} / {_g(r['flips_forced'], 'd')})",
        f"{r['max_jump']:.3g} ({_g(r['exact_max_jump'])})",
        str(r["jumps"]),
        _g(r["travel_ratio"]),
        _g(r["latency_us_p50"], ".1f"),
    ]


def _render(study: PathStudy, docs: list[dict[str, Any]], tmp: Path, run: dict[str, Any]) -> None:
    doc = Doc()
    doc.h(1, study.title)
    doc.bullets([*provenance_lines(run["provenance"]), f"seed {study.seed}"])
    baselines = {e["solver"]: e["baseline"] for e in run["solvers"] if e["baseline"]}
    doc.h(2, "Recommendation")
    doc.p(
        "Generated by stated rules (`ikcompare.paths.report`) from candidates only (no "
        "baseline): the highest mean completion, then the fewest avoidable flips, then the "
        "lowest latency per step (latencies within "
        f"{TIME_TIE_PERCENT} % of it are equal: named together)."
    )
    doc.bullets([recommendation(docs, baselines)])
    skipped = {k["solver"]: k["why"] for d in docs for k in d.get("skipped", [])}
    if skipped:
        doc.p("Not run: " + "; ".join(f"`{s}` ({why})" for s, why in skipped.items()) + ".")
    doc.p(
        "Each solver tracks every path warm started from its last success (DEFINITIONS.md, "
        "Paths); every step is verified by Pinocchio FK and the limits. Flips are branch "
        "changes between successive successes: forced inside a switch window of the exact "
        "track (up to the switches it needs), avoidable elsewhere. Jumps: full-circle "
        "joints modulo 2π, box joints plainly."
    )
    for k, (case, d) in enumerate(zip(study.paths, docs, strict=True)):
        p = d["path"]
        doc.h(2, f"Path `{case.spec.name}`: {p['kind']}, {p['steps']} steps, {p['length']:.3g} m")
        doc.bullets(path_findings(d, case.about))
        doc.table(TABLE_HEAD, [_table_row(r) for r in d["solvers"]])
        doc.image(
            path_panels(d, tmp, f"path_{k + 1}_{case.spec.name}.png"),
            "The path per solver, each step coloured by the branch reached; x: failed; "
            "star: flip; first panel: the exact best track.",
        )
        doc.image(
            joint_trajectories(d, tmp, f"joints_{k + 1}_{case.spec.name}.png"),
            "Joints over s: every legal exact branch (thin), the exact best track (thick "
            "grey), each solver's solved steps.",
        )
    (tmp / "report.md").write_text(doc.markdown())
    (tmp / "report.html").write_text(doc.html(tmp, study.title))


def publish_paths(
    study: PathStudy, docs: list[dict[str, Any]], out_dir: Path, argv: list[str]
) -> Path:
    """Write the path report of ``docs`` into ``out_dir``, atomically (see the module)."""
    out_dir = Path(out_dir)
    check_name(out_dir.name, "report folder")
    check_replaceable(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    with staged_folder(out_dir) as tmp:  # replaces out_dir at the end, or leaves it
        steps, times = _steps_csv(study, docs)
        save(tmp / "path_steps.csv.gz", steps)
        (tmp / "path_timings.csv").write_text(times)
        configs = {s: resolve(s) for s in study.solvers}
        run = {
            "name": study.name,
            "title": study.title,
            "kind": "paths",
            "chain": study.chain.describe(),
            "pose_targets": study.pose,
            "seed": study.seed,
            "solvers": [
                {"solver": s, "summary": c.summary, "baseline": c.baseline or None}
                for s, c in configs.items()
            ],
            "paths": [
                {
                    "name": c.spec.name,
                    "kind": c.spec.kind,
                    "about": c.about,
                    "start": c.start if isinstance(c.start, str) else list(c.start),
                }
                for c in study.paths
            ],
            "provenance": provenance(argv),
        }
        (tmp / "run.json").write_text(json.dumps(run, indent=2) + "\n")
        summary = {
            "name": study.name,
            "paths": {
                c.spec.name: {"path": d["path"], "exact": {k: v for k, v in d["exact"].items()
                              if k not in ("track", "q")}, "solvers": d["solvers"]}
                for c, d in zip(study.paths, docs, strict=True)
            },
        }  # fmt: skip
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        _render(study, docs, tmp, run)
    return out_dir
