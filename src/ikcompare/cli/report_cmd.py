"""``ikcompare report``: comparison reports (default: the committed set)."""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
import sys
import time
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from ikcompare.cli.common import (
    add_chain_args,
    add_solver_args,
    chain_from_args,
    common_from_args,
    positive,
    seed_from_args,
    solver_specs,
    tolerances_from_args,
)
from ikcompare.cli.values import ArgumentError
from ikcompare.folders import check_name, check_replaceable
from ikcompare.interrupt import checkpoint
from ikcompare.models.exceptions import PeerNotInstalledError
from ikcompare.report.document import counted
from ikcompare.solvers.peers.registry import check_installed

#: Upper bounds of the sizes a user can ask for.
MAX_TARGETS = 100_000
MAX_GRID = 400
MAX_WORKERS = 64
#: Largest number of result rows of one report (targets × initial guesses × solvers):
#: every row is held in memory until the report is written (about 1 kB each).
MAX_ROWS = 2_000_000


def estimated_rows(spec: Any) -> int:
    """Upper estimate of a report's result rows: (targets + 64 special) × guesses × solvers."""
    guesses = 1 + spec.n_random + 2  # fixed, random, near each of at most two branches
    return (spec.n_legal + spec.n_disc + 64) * guesses * len(spec.solvers) + (
        spec.sample_targets * guesses * len(spec.sampled)
    )


def add_parser(sub: Any) -> None:
    """Register ``report``."""
    p = sub.add_parser("report", help="comparison reports (default: the committed set)")
    add_chain_args(p, many=True)
    p.add_argument("--targets", type=int, help="targets per set (legal and disc) [200]")
    p.add_argument(
        "--out",
        help="output folder [reports for the committed set; ikcompare-reports for a CHAIN]",
    )
    p.add_argument(
        "--name",
        help="report name (folder) for one CHAIN [the chain, plus a hash of what differs]",
    )
    p.add_argument("--solvers", help="comma list of solver specs NAME[key=value,...]")
    p.add_argument(
        "--sample-solvers",
        help="comma list of solver specs run on the sample only (the first 10 targets; "
        "'' for none) [qp_qpsolvers[backend=osqp]; none with --solvers]",
    )
    p.add_argument("--pose", action="store_true", help="pose targets (x, y, phi) for RRR chains")
    p.add_argument(
        "--deg", action="store_true", help="revolute --limits in degrees (the report is in rad)"
    )
    p.add_argument("--workers", type=int, help="processes [all cores]")
    p.add_argument("--grid", type=int, help="side of the map grids (targets; basin starts) [200]")
    p.add_argument(
        "--scalar", action="store_true", help="solve per target even where batching applies"
    )
    p.add_argument(
        "--zero-start",
        action="store_true",
        help="add the start kind zero (q = 0 clipped into the limits) to every target",
    )
    p.add_argument(
        "--set",
        dest="report_set",
        choices=("default", "extended", "all"),
        help="which committed reports (no CHAIN): default, extended (QP backends, peer "
        "libraries) or all [default]",
    )
    add_solver_args(p)


def run(args: argparse.Namespace) -> int:
    """Run the comparisons and write the reports."""
    from ikcompare.report.atomic import write_atomic

    common = common_from_args(args)
    tolerances = tolerances_from_args(args)
    seed = seed_from_args(args)
    solvers: tuple[str, ...] | None = None
    if args.solvers is not None:  # "closed_form" alone: the closed form only
        solvers = tuple(solver_specs(args.solvers, common)[1])
    changes = _check_flags(args)
    if args.sample_solvers is not None:  # "": none
        text = args.sample_solvers.strip()
        changes["sampled"] = tuple(solver_specs(text, common)[1]) if text else ()
    elif solvers is not None:
        changes["sampled"] = ()  # the solvers asked for, and no others
    if args.chains:
        items = _chain_items(args, common, tolerances, seed, solvers)
    else:
        items = _set_items(args.report_set or "default", common, tolerances, seed)
        if solvers is not None:
            changes["solvers"] = solvers
    items = _adjusted(items, changes)
    out = Path(args.out or ("ikcompare-reports" if args.chains else "reports"))
    for line in check_folders(out, items):
        print(line, file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)  # fail before any work if it cannot be made
    started = time.perf_counter()
    _publish_cleanly(items, out, args.workers)
    if not args.chains:
        write_atomic(out / "README.md", _index(out))
    print(
        f"{counted(len(items), 'report', 'reports')} in {time.perf_counter() - started:.1f} s",
        file=sys.stderr,
    )
    return 0


def _check_flags(args: argparse.Namespace) -> dict[str, Any]:
    """Refuse flags that do not fit together or exceed their bounds; the RunSpec changes."""
    if args.workers is not None:
        positive(args.workers, "--workers", MAX_WORKERS)
    if args.name is not None and len(args.chains) != 1:
        raise ArgumentError("--name names the report of one CHAIN; give exactly one")
    if args.name is not None:
        check_name(args.name, "--name")
    if args.chains and args.report_set:
        raise ArgumentError(
            f"--set {args.report_set} names the committed reports; give no CHAIN with it"
        )
    changes: dict[str, Any] = {}
    if args.targets is not None:
        positive(args.targets, "--targets", MAX_TARGETS)
        changes.update(n_legal=args.targets, n_disc=args.targets)
    if args.grid is not None:
        positive(args.grid, "--grid", MAX_GRID)
        changes.update(grid=args.grid, basin_grid=args.grid)
    if args.scalar:
        changes["scalar"] = True
    if args.zero_start:
        changes["zero_start"] = True
    return changes


def _chain_items(
    args: argparse.Namespace,
    common: dict[str, Any],
    tolerances: Any,
    seed: int,
    solvers: tuple[str, ...] | None,
) -> list[Any]:
    """The reports of the CHAIN arguments: study files, or chains with the chain flags."""
    from ikcompare.compare.plan import BASE_SAMPLED, BASE_SOLVERS, RunSpec
    from ikcompare.compare.study import is_study, load_study

    items: list[Any] = []
    for name in args.chains:
        if is_study(name) and _is_path_study(name):
            from ikcompare.paths.study import parse_path_study

            file = Path(name)
            items.append(parse_path_study(file.read_bytes(), name, file.parent))
            continue
        if is_study(name):
            if args.lengths or args.limits or args.tip or args.pose:
                raise ArgumentError(
                    f"{name} is a study file: its chain, lengths, limits and pose are in "
                    "it; --lengths, --limits, --tip and --pose do not apply"
                )
            study = load_study(name, common, tolerances)
            if solvers is not None:
                study = dataclasses.replace(study, solvers=solvers)
            if args.name:
                study = dataclasses.replace(study, name=args.name)
            items.append(study if args.seed is None else dataclasses.replace(study, seed=seed))
            continue
        chain = chain_from_args(name, args)
        chosen = solvers if solvers is not None else BASE_SOLVERS
        items.append(
            RunSpec(
                name=args.name or report_name(name, chain, chosen, args.pose),
                chain=chain,
                solvers=chosen,
                sampled=BASE_SAMPLED if solvers is None else (),
                common=common,
                tolerances=tolerances,
                pose=args.pose,
                seed=seed,
                title=f"{chain.describe()}{', pose targets' if args.pose else ''}; "
                f"solvers {', '.join(chosen) or 'none (closed form only)'}",
            )
        )
    return items


def _set_items(which: str, common: dict[str, Any], tolerances: Any, seed: int) -> list[Any]:
    """The committed reports of ``--set`` (default, extended or all)."""
    from ikcompare.compare.default_set import default_specs, extended_set

    items: list[Any] = []
    if which in ("default", "all"):
        items.extend(default_specs(seed, common, tolerances))
    if which in ("extended", "all"):
        extended, lines = extended_set(seed, common, tolerances)
        if lines:  # the peer reports are what the set is for: bad input, not a thin report
            raise PeerNotInstalledError(
                f"--set {which} runs the peer libraries (peers_rr, peers_rrr): {lines[0]}"
                + (f" (and {len(lines) - 1} more)" if len(lines) > 1 else ""),
                value=which,
            )
        items.extend(extended)
        from ikcompare.paths.study import default_path_studies

        items.extend(default_path_studies())  # the path reports (issue 21)
    return items


def _is_path_study(name: str) -> bool:
    """A study file with ``[[path]]`` tables (a path report)."""
    import tomllib

    try:
        return "path" in tomllib.loads(Path(name).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False


def _adjusted(items: list[Any], changes: dict[str, Any]) -> list[Any]:
    """``items`` with the flags' changes, every solver resolved and every size checked."""
    from ikcompare.compare.default_set import Suite

    def adjust(spec: Any) -> Any:
        spec = dataclasses.replace(spec, **changes)
        check_installed(spec.all_solvers)  # a named peer that is missing: exit 2, before any work
        _ = spec.configs  # every solver of every report resolved before any work
        rows = estimated_rows(spec)
        if rows > MAX_ROWS:
            raise ArgumentError(
                f"report {spec.name}: about {rows} result rows ({spec.n_legal + spec.n_disc} "
                f"targets × up to {3 + spec.n_random} guesses × {len(spec.solvers)} solvers); "
                f"expected at most {MAX_ROWS}: lower --targets or the number of solvers"
            )
        return spec

    from ikcompare.paths.study import PathStudy

    def one(i: Any) -> Any:
        if isinstance(i, PathStudy):  # its solvers and paths are its own; --solvers applies
            check_installed(i.solvers)
            return dataclasses.replace(i, solvers=changes["solvers"]) if "solvers" in changes else i
        if isinstance(i, Suite):
            return dataclasses.replace(i, parts=tuple(adjust(p) for p in i.parts))
        return adjust(i)

    return [one(i) for i in items]


def _publish_cleanly(items: list[Any], out: Path, workers: int | None) -> None:
    """:func:`_publish_all`; on a Ctrl-C or an error, clear what a killed publisher left."""
    from ikcompare.compare.default_set import Suite
    from ikcompare.publish import clean_stale

    try:
        _publish_all(items, out, workers)
    except BaseException:
        for item in items:
            names = [f"{item.name}/{p.name}" for p in item.parts] if isinstance(item, Suite) else []
            for folder in [out / item.name, *(out / n for n in names)]:
                clean_stale(folder)
        raise


def _publish_all(items: list[Any], out: Path, workers: int | None) -> None:
    """Run every report; each is written and rendered in a second process while the next runs.

    The last one is written and rendered in this process: nothing runs beside it, and
    handing its rows to a second process would hold them twice; its figures are drawn by
    as many forked processes as the run has workers (:func:`ikcompare.forked.run_all`). The
    others' figures are drawn by their publisher alone, which runs beside the next report's
    latency sample: more processes there would take turns with the timed calls.
    """
    from ikcompare.compare.default_set import Suite
    from ikcompare.paths.report import publish_paths, run_study
    from ikcompare.paths.study import PathStudy
    from ikcompare.pool import pool
    from ikcompare.publish import publish

    units = [p for i in items for p in (i.parts if isinstance(i, Suite) else [i])]
    last = units[-1] if units and not isinstance(units[-1], PathStudy) else None
    drawers = workers if workers is not None else (os.cpu_count() or 1)
    with pool(1) as publisher:
        pending = []
        for item in items:
            if isinstance(item, PathStudy):
                checkpoint()
                print(f"report {item.name}: {item.title}", file=sys.stderr)
                started = time.perf_counter()
                docs = run_study(item)
                future = publisher.submit(publish_paths, item, docs, out / item.name, sys.argv[1:])
                pending.append((item, [(time.perf_counter() - started, future)]))
                continue
            if isinstance(item, Suite):
                parts = [(p, out / item.name / p.name) for p in item.parts]
            else:
                parts = [(item, out / item.name)]
            futures = []
            for spec, folder in parts:
                checkpoint()
                print(
                    f"report {folder.relative_to(out)}: {spec.title or spec.chain.describe()}",
                    file=sys.stderr,
                )
                output = _run_one(spec, workers)
                if spec is last:  # nothing runs after it: no copy to a second process
                    done: Future[Path] = Future()
                    done.set_result(publish(spec, output, folder, sys.argv[1:], drawers))
                    futures.append((output.wall_s, done))
                    continue
                # one process draws: the next run's latency sample is timed beside it
                job = publisher.submit(publish, spec, output, folder, sys.argv[1:], 1)
                futures.append((output.wall_s, job))
                del output  # the publisher's copy is the one kept
            pending.append((item, futures))
        for item, futures in pending:
            for wall_s, future in futures:
                checkpoint()
                folder = future.result()
                print(f"  wrote {folder} (run {wall_s:.1f} s)", file=sys.stderr)
            if isinstance(item, Suite):
                from ikcompare.report.suite_page import write_suite_page

                write_suite_page(
                    out / item.name, item.title, item.kind, [p.name for p in item.parts]
                )
                print(f"  wrote {out / item.name} (suite page)", file=sys.stderr)


def check_folders(out: Path, items: list[Any]) -> list[str]:
    """Refuse, before any work, a report that would replace what it did not write.

    Every report lands strictly inside ``out`` in a folder of its own name: two reports
    of one name in a run, or a folder that is not an ikcompare report (or suite), is
    bad input (:func:`ikcompare.folders.check_replaceable`). Returns one line per
    earlier report that a report of a different run will replace.
    """
    from ikcompare.compare.default_set import Suite
    from ikcompare.compare.plan import RunSpec
    from ikcompare.publish import replaced_run

    if out.exists() and not out.is_dir():  # else mkdir's "File exists" names no option
        raise ArgumentError(f"--out {str(out)!r} is a file; expected a folder (made if absent)")
    seen: set[str] = set()
    lines = []
    for item in items:
        if item.name in seen:
            raise ArgumentError(
                f"two reports named {item.name!r} in one run: the second would replace the "
                "first; give each its own name"
            )
        seen.add(item.name)
        folder = out / check_name(item.name, "report name")
        check_replaceable(folder, suite=isinstance(item, Suite))
        parts = (
            [(p, folder / check_name(p.name, "report name")) for p in item.parts]
            if isinstance(item, Suite)
            else [(item, folder)]
        )
        for spec, path in parts:
            check_replaceable(path)
            if not isinstance(spec, RunSpec):  # a path report: replaced as it is
                continue
            differs = replaced_run(spec, path)
            if differs:
                lines.append(
                    f"ikcompare: note: {path} holds an earlier report of a different run "
                    f"({', '.join(differs)} differ); it is replaced"
                )
    return lines


def report_name(given: str, chain: Any, solvers: tuple[str, ...], pose: bool) -> str:
    """A CHAIN report's default name: the chain's, and what differs from its preset.

    ``_pose`` for pose targets, and a short hash of the lengths, limits and solvers
    when they differ from the preset's (so no report overwrites another run's).
    """
    from ikcompare.compare.plan import BASE_SOLVERS
    from ikcompare.models import load_chain

    base = Path(given).stem if given.endswith((".toml", ".urdf")) else given
    name = check_name(
        base + ("_pose" if pose else ""), f"report name taken from CHAIN {given!r} (give --name)"
    )
    try:
        preset = load_chain(given) if not given.endswith(".urdf") else None
    except Exception:  # a file that only loads with --tip: compare nothing
        preset = None
    same_chain = preset is not None and (
        preset.lengths.tolist() == chain.lengths.tolist()
        and preset.lower.tolist() == chain.lower.tolist()
        and preset.upper.tolist() == chain.upper.tolist()
    )
    if same_chain and tuple(solvers) == BASE_SOLVERS:
        return name
    what = json.dumps(
        [chain.lengths.tolist(), chain.lower.tolist(), chain.upper.tolist(), list(solvers)]
    )
    return f"{name}-{hashlib.sha256(what.encode()).hexdigest()[:6]}"


def _run_one(spec: Any, workers: int | None) -> Any:
    from ikcompare.compare.run import run as run_comparison

    return run_comparison(spec, workers=workers)


def _index(out: Path) -> str:
    """``README.md`` of the committed set: every report of both sets found in ``out``."""
    from ikcompare.compare.default_set import committed_names
    from ikcompare.report.index import index

    entries = []
    for name, title in committed_names():
        path = out / name / "summary.json"
        if path.is_file():
            entries.append((name, title, json.loads(path.read_text())))
    return index(entries)
