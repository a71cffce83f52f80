"""Publish a run: write its results files, render the report from them, swap it in atomically.

Everything goes to a temporary folder beside the target, which replaces the
previous report only once complete: a failed run leaves the previous report intact.
"""

from __future__ import annotations

import json
import os
import shutil
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import RunOutput, map_file, run_description, run_identity
from ikcompare.folders import check_name, check_replaceable
from ikcompare.forked import beside
from ikcompare.models.arrays import FloatArray
from ikcompare.provenance import provenance
from ikcompare.report.atomic import staged_folder
from ikcompare.report.render import render
from ikcompare.results.csv_io import RESULTS, save_table, to_csv, write_table
from ikcompare.results.map_data import MapData
from ikcompare.results.map_io import map_bytes
from ikcompare.results.rows import (
    BranchRow,
    FamilyRow,
    IntervalRow,
    TimingRow,
    TraceRow,
)
from ikcompare.results.table import Table


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def clean_stale(out_dir: Path) -> list[Path]:
    """Remove what a killed run left beside ``out_dir``; restore its report if it was mid-swap.

    A run writes ``.NAME.tmp-PID-*`` and, while swapping, ``.NAME.old-PID``. Those of a
    process that no longer exists are debris: a temp folder is removed; a backup is
    put back at ``out_dir`` if the run died between the two renames (``out_dir``
    missing), else removed. Returns the paths removed or restored.
    """
    done: list[Path] = []
    parent = out_dir.parent
    if not parent.is_dir():
        return done
    for kind in ("old", "tmp"):
        for path in sorted(parent.glob(f".{out_dir.name}.{kind}-*")):
            pid_text = path.name.rsplit(f".{kind}-", 1)[1].split("-", 1)[0]
            if not pid_text.isdigit() or _alive(int(pid_text)):
                continue
            if kind == "old" and not out_dir.exists():
                os.replace(path, out_dir)
            else:
                shutil.rmtree(path, ignore_errors=True)
            done.append(path)
    return done


def keep_unchanged(new: Path, old: Path) -> int:
    """Put the previous report's file in place of every new file with the same bytes.

    Each such file keeps its inode and time stamp: regenerating a report rewrites only
    the files whose content changed. Returns how many files were kept.
    """
    kept = 0
    if not old.is_dir():
        return kept
    for path in new.iterdir():
        prev = old / path.name
        if not prev.is_file() or prev.stat().st_size != path.stat().st_size:
            continue
        if prev.read_bytes() != path.read_bytes():
            continue
        link = path.with_name(path.name + ".same")
        try:
            os.link(prev, link)
        except OSError:
            continue  # another file system, or no hard links: the new copy stays
        os.replace(link, path)
        kept += 1
    return kept


#: The ``targets`` keys of ``run.json`` that say what a run did.
TARGET_KEYS = ("legal", "disc", "grid", "random_guesses", "basin_grid")


def replaced_run(spec: RunSpec, folder: Path) -> list[str]:
    """What differs between ``spec`` and the earlier report in ``folder`` (none: [])."""
    try:
        old = json.loads((Path(folder) / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(old, dict):
        return []
    new = run_identity(spec)
    differs = [k for k, v in new.items() if json.dumps(old.get(k)) != json.dumps(v)]
    old_solvers = [e.get("solver") for e in old.get("solvers", []) if isinstance(e, dict)]
    if old_solvers != list(spec.all_solvers):
        differs.append("solvers")
    targets = old.get("targets")
    targets = targets if isinstance(targets, dict) else {}
    now = {"legal": spec.n_legal, "disc": spec.n_disc, "grid": spec.grid**2}
    now.update(random_guesses=spec.n_random, basin_grid=spec.basin_grid)
    if any(targets.get(k) != now[k] for k in TARGET_KEYS):
        differs.append("targets")
    return differs


def timing_table(times_us: FloatArray, n: int, rows: np.ndarray | None = None) -> Table[TimingRow]:
    """``timings.csv`` or ``latency.csv``: ``results.csv.gz`` row and wall time [µs] (1 ns).

    A time is rounded to whole nanoseconds, k/1000 µs (the double nearest it, so its text
    is short); a time halfway between two nanoseconds may go either way.
    """
    times = np.rint(np.asarray(times_us, dtype=np.float64) * 1e3) / 1e3
    at = np.arange(times.size, dtype=np.int64) if rows is None else np.asarray(rows, np.int64)
    return Table(TimingRow, n, {"row": at, "time_us": times})


def publish(
    spec: RunSpec, output: RunOutput, out_dir: Path, argv: list[str], workers: int = 1
) -> Path:
    """Write the results files of ``output`` and render the report into ``out_dir``.

    ``out_dir`` is replaced only if it is absent, empty or an earlier report
    (:func:`ikcompare.folders.check_replaceable`); its name passes the report-name rule.
    ``workers``: processes that draw the figures (the same files for any number). With
    more than one, the results file is written by a process of its own while the other
    files and the report are made (:func:`ikcompare.forked.beside`): a million rows take
    seconds to format and compress.
    """
    out_dir = Path(out_dir)
    check_name(out_dir.name, "report folder")
    check_replaceable(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    n = spec.chain.n
    clean_stale(out_dir)
    with staged_folder(out_dir) as tmp:  # replaces out_dir at the end, or leaves it
        rows, latency = output.latency
        written: dict[str, Table[Any]] = {
            RESULTS: output.rows,
            "timings.csv": timing_table(output.timings, n),
            "latency.csv": timing_table(latency, n, rows),
        }
        maps = {map_file(dense): dense for dense in output.maps}
        (tmp / RESULTS).touch()  # listed by the report while it is being written
        results = partial(save_table, tmp / RESULTS, output.rows, index="row")
        with beside(results, fork=workers > 1) as results_written:
            _write_rest(spec, output, tmp, written, argv, workers, maps)
            results_written()
        keep_unchanged(tmp, out_dir)
    return out_dir


def _write_rest(
    spec: RunSpec,
    output: RunOutput,
    tmp: Path,
    written: dict[str, Table[Any]],
    argv: list[str],
    workers: int,
    maps: dict[str, MapData],
) -> None:
    """Every file of the report but its results file, and the rendered report."""
    n = spec.chain.n
    for name in ("timings.csv", "latency.csv"):
        save_table(tmp / name, written[name])
    if output.branches:
        written["branches.csv"] = Table.from_rows(BranchRow, output.branches, n)
        (tmp / "branches.csv").write_text(write_table(written["branches.csv"]))
    for name, data, cls in (
        ("traces.csv", output.traces, TraceRow),
        ("intervals.csv", output.intervals, IntervalRow),
        ("family.csv", output.family, FamilyRow),
    ):
        if data:
            (tmp / name).write_text(to_csv(data, cls, n))
    for name, dense in maps.items():
        (tmp / name).write_bytes(map_bytes(dense))
    doc = {**run_description(spec, output), "provenance": provenance(argv)}
    (tmp / "run.json").write_text(json.dumps(doc, indent=2) + "\n")
    render(tmp, written, workers, maps)  # the tables and maps as written, not parsed back
