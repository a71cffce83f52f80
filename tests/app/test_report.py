"""Reports end to end, reproducibility, atomic writing; the case suite."""

from __future__ import annotations

import csv
import gzip
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from ikcompare.cases import builtin_cases, run_case
from ikcompare.cli.main import main
from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import run
from ikcompare.models import load_chain
from ikcompare.publish import publish as write_report
from ikcompare.report import plots
from ikcompare.results.csv_io import read_csv
from ikcompare.results.rows import ResultRow
from ikcompare.solvers import closed_form

SOLVERS = ("dls", "dls_nolimits", "qp")


def small_spec(name: str = "rr_limited", **kw) -> RunSpec:
    base = dict(n_legal=12, n_disc=12, grid=5, basin_grid=4, n_random=1, basin_targets=1,
                starts=4, start_targets=3)  # fmt: skip
    base.update(kw)
    return RunSpec(name, load_chain(name), SOLVERS, **base)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory) -> Path:
    spec = small_spec()
    out = run(spec, workers=1, progress=False)
    return write_report(spec, out, tmp_path_factory.mktemp("reports") / "rr_limited", ["test"])


def test_report_files_exist(report_dir: Path) -> None:
    names = (
        "results.csv.gz timings.csv branches.csv success_map.csv.gz traces.csv run.json "
        "summary.json report.md report.html workspace.png success_map.png branches.png "
        "errors.png times.png traces.png"
    ).split()
    for name in names:
        assert (report_dir / name).is_file(), name
    md = (report_dir / "report.md").read_text()
    assert "pin 4" in md or "pin " in md  # provenance
    assert "## Headline" in md and "seed 0" in md


def test_summary_agrees_with_results_csv(report_dir: Path) -> None:
    rows = read_csv(report_dir / "results.csv.gz", ResultRow, index="row")[0]
    summary = json.loads((report_dir / "summary.json").read_text())
    main_rows = [r for r in rows if r.target_set in ("legal", "disc", "special")]
    for solver in SOLVERS:
        feas = [r for r in main_rows if r.solver == solver and r.target_class == "feasible"]
        rate = sum(r.success for r in feas) / len(feas)
        assert summary["solvers"][solver]["success_rate_feasible"] == pytest.approx(rate)
        assert summary["solvers"][solver]["feasible_runs"] == len(feas)
        fs = sum(r.false_success for r in main_rows if r.solver == solver)
        assert summary["solvers"][solver]["false_successes"] == fs
    assert summary["solvers"]["dls_nolimits"]["false_successes"] > 0  # it breaks the q2 limit
    assert summary["solvers"]["qp"]["limit_violation_rate"] == 0.0


def test_classes_agree_with_closed_form(report_dir: Path) -> None:
    rows = read_csv(report_dir / "results.csv.gz", ResultRow, index="row")[0]
    chain = load_chain("rr_limited")
    summary = json.loads((report_dir / "summary.json").read_text())
    seen: dict[int, str] = {}
    for r in rows:
        if r.target_set in ("legal", "disc", "special"):
            seen[r.target_id] = r.target_class
            if len(seen) % 7 == 0:
                br = closed_form.solve(chain, (r.x, r.y), verify=False)
                assert br.target_class == r.target_class
    counts: dict[str, int] = {}
    for c in seen.values():
        counts[c] = counts.get(c, 0) + 1
    assert summary["target_classes"] == counts
    assert all(seen[t] == "feasible" for t in range(12))  # the "legal" set is reachable


def test_serial_and_parallel_results_are_byte_identical(tmp_path: Path) -> None:
    spec = small_spec("rrr", n_legal=8, n_disc=8, grid=3, basin_grid=3)
    a = write_report(spec, run(spec, workers=1, progress=False), tmp_path / "a", ["t"])
    b = write_report(spec, run(spec, workers=2, progress=False), tmp_path / "b", ["t"])
    assert sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
    maps = sorted(p.name for p in a.glob("*.csv.gz"))
    assert "success_map.csv.gz" in maps and any(m.startswith("basin_") for m in maps)
    for name in ("results.csv.gz", "family.csv", "intervals.csv", *maps):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    other = RunSpec("rrr", spec.chain, spec.solvers, n_legal=8, n_disc=8, grid=3, basin_grid=3,
                    seed=1, n_random=1, basin_targets=1)  # fmt: skip
    c = write_report(other, run(other, workers=1, progress=False), tmp_path / "c", ["t"])
    assert (a / "results.csv.gz").read_bytes() != (c / "results.csv.gz").read_bytes()


class _Refs(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.refs: list[str] = []
        self.tags = 0

    def handle_starttag(self, tag, attrs) -> None:
        self.tags += 1
        for k, v in attrs:
            if k in ("href", "src") and v:
                self.refs.append(v)


def test_html_parses_and_references_existing_files(report_dir: Path) -> None:
    parser = _Refs()
    parser.feed((report_dir / "report.html").read_text())
    parser.close()
    assert parser.tags > 20
    images = [r for r in parser.refs if r.startswith("data:image/png;base64,")]
    assert len(images) >= 5  # self-contained
    for ref in parser.refs:
        if not ref.startswith("data:"):
            assert (report_dir / ref).is_file(), ref


def test_markdown_references_existing_files(report_dir: Path) -> None:
    import re

    md = (report_dir / "report.md").read_text()
    for ref in re.findall(r"\]\(([^)]+)\)", md):
        assert (report_dir / ref).is_file(), ref


def test_failed_run_leaves_previous_report_intact(report_dir: Path, monkeypatch) -> None:
    before = {p.name: p.read_bytes() for p in report_dir.iterdir()}
    spec = small_spec(n_legal=3, n_disc=3, grid=3, basin_grid=0)
    out = run(spec, workers=1, progress=False)

    def boom(*a, **k):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(plots, "traces", boom)
    with pytest.raises(RuntimeError, match="plotting failed"):
        write_report(spec, out, report_dir, ["t"])
    after = {p.name: p.read_bytes() for p in report_dir.iterdir()}
    assert after == before
    leftovers = [p for p in report_dir.parent.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_results_csv_has_typed_columns(report_dir: Path) -> None:
    with gzip.open(report_dir / "results.csv.gz", "rt") as f:
        header = next(csv.reader(f))
    for col in ("target_id", "target_class", "guess", "guess_branch", "solver", "status",
                "claimed_success", "success", "false_success", "error", "max_limit_violation",
                "iterations", "branch", "q0_1", "q_1"):  # fmt: skip
        assert col in header
    rows = read_csv(report_dir / "results.csv.gz", ResultRow, index="row")[0]
    assert isinstance(rows[0].success, bool) and isinstance(rows[0].iterations, int)
    assert len(rows[0].q) == 2 and isinstance(rows[0].q[0], float)


def test_cli_report_small(tmp_path: Path, capsys) -> None:
    code = main(["report", "rp", "--targets", "4", "--grid", "3", "--out", str(tmp_path),
                 "--solvers", "dls,qp", "--workers", "1"])  # fmt: skip
    assert code == 0
    (folder,) = [p for p in tmp_path.iterdir() if p.name.startswith("rp-")]  # solvers differ
    assert (folder / "report.html").is_file()


def test_builtin_cases_pass() -> None:
    cases = builtin_cases()
    assert len(cases) >= 12
    results = [run_case(c) for c in cases]
    assert [r.case.name for r in results if not r.passed] == []


def test_wrong_expectation_fails_with_exit_1(tmp_path: Path, capsys) -> None:
    f = tmp_path / "cases.toml"
    f.write_text(
        '[[case]]\nname = "wrong"\nchain = "rr"\nlimits = [[-3.1416, 3.1416], [0.1, 2.6]]\n'
        'target = [1.2, 0.4]\nexpect_class = "feasible"\nexpect_branches = ["elbow_up"]\n'
    )
    assert main(["cases", str(f)]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "expected ['elbow_up']" in out


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[[case]]\nname = 'x'\n", "missing 'chain'"),
        ("[[case]\n", "not valid TOML"),
        ("[[case]]\nname='x'\nchain='rr'\ntarget=[1,1]\nexpect_class='maybe'\n", "expect_class"),
        ("[[case]]\nname='x'\nchain='rr'\ntarget=[1,1]\nexpect_class='feasible'\ncolour=1\n",
         "unknown key"),
    ],
)  # fmt: skip
def test_malformed_case_file_exits_2(tmp_path: Path, capsys, text: str, fragment: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert main(["cases", str(f)]) == 2
    assert fragment in capsys.readouterr().err


def test_dense_maps_are_read_by_pandas_and_agree_with_the_closed_form(report_dir: Path) -> None:
    import pandas as pd

    doc = json.loads((report_dir / "run.json").read_text())
    entries = {e["kind"]: e for e in doc["maps"]}
    df = pd.read_csv(report_dir / "success_map.csv.gz")
    assert len(df) == 25 and list(df.columns[:6]) == [
        "ix", "iy", "x", "y", "target_class", "legal_branches",
    ]  # fmt: skip
    assert entries["success"]["side"] == 5
    chain = load_chain("rr_limited")
    for _, r in df.iterrows():
        sol = closed_form.solve(chain, (r.x, r.y), verify=False)
        assert sol.target_class == r.target_class
        for s in SOLVERS:
            assert r[s] in ("success", "failed (feasible)", "outside limits", "infeasible")
            if r[s] == "success":
                assert r.target_class == "feasible"
    assert (df["qp"] != "outside limits").all()  # the QP never leaves the limits
    basin = entries["basin"]
    bf = pd.read_csv(report_dir / basin["file"])
    assert len(bf) == 16 and list(bf.columns[:4]) == ["ix", "iy", "q1_0", "q2_0"]
    legal = set(basin["legal_branches"].split(";"))
    for s in SOLVERS:
        reached = set(bf[s]) - {"failed", "outside limits"}
        assert reached <= {"elbow_down", "elbow_up", "straight", "folded"}
        if s != "dls_nolimits":
            assert reached <= legal


def test_map_files_are_deterministic_gzip(report_dir: Path) -> None:
    import gzip

    data = (report_dir / "success_map.csv.gz").read_bytes()
    assert data[4:8] == b"\0\0\0\0"  # no time stamp in the gzip header
    assert gzip.decompress(data).startswith(b"ix,iy,x,y,target_class,legal_branches,dls,")


def test_regenerating_keeps_files_whose_content_did_not_change(tmp_path: Path) -> None:
    spec = small_spec("rr_limited", grid=3, basin_grid=3)
    out = tmp_path / "r"
    write_report(spec, run(spec, workers=1, progress=False), out, ["t"])
    before = {p.name: p.stat().st_ino for p in out.iterdir()}
    write_report(spec, run(spec, workers=1, progress=False), out, ["t"])
    after = {p.name: p.stat().st_ino for p in out.iterdir()}
    assert set(before) == set(after)
    for name in ("results.csv.gz", "branches.csv", "success_map.csv.gz", "workspace.png"):
        assert after[name] == before[name], name  # same bytes: the same file, not rewritten
    assert after["timings.csv"] != before["timings.csv"]  # timings never repeat


def test_report_files_follow_the_umask(report_dir: Path) -> None:
    import os
    import stat

    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(report_dir.stat().st_mode) == 0o777 & ~mask
    for name in ("report.md", "report.html", "summary.json", "results.csv.gz"):
        assert stat.S_IMODE((report_dir / name).stat().st_mode) == 0o666 & ~mask, name


def test_random_starts_file_and_summary(report_dir: Path) -> None:
    import pandas as pd

    df = pd.read_csv(report_dir / "random_starts.csv.gz")
    assert list(df.columns[:4]) == ["ix", "iy", "target_id", "start"]
    assert len(df) == 3 * 4 and sorted(set(df["start"])) == [0, 1, 2, 3]
    rows = read_csv(report_dir / "results.csv.gz", ResultRow, index="row")[0]
    legal_ids = sorted({r.target_id for r in rows if r.target_set == "legal"})[:3]
    assert sorted(set(df["target_id"])) == legal_ids
    summary = json.loads((report_dir / "summary.json").read_text())["random_starts"]
    assert summary["targets"] == 3 and summary["starts"] == 4
    for s in SOLVERS:
        ok = ~df[s].isin(["failed", "outside limits"])
        assert summary["solvers"][s]["mean_success"] == pytest.approx(ok.mean())
    assert (df["qp"] != "outside limits").all()


def test_debris_of_a_dead_run_is_cleaned_and_a_half_swapped_report_restored(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    from ikcompare.publish import clean_stale

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    pid = int(dead.stdout)  # a process that has exited
    out = tmp_path / "rr"
    (tmp_path / f".rr.tmp-{pid}-abc").mkdir()
    (tmp_path / f".rr.tmp-{pid}-abc" / "results.csv.gz").write_text("x")
    backup = tmp_path / f".rr.old-{pid}"
    backup.mkdir()
    (backup / "report.md").write_text("previous")
    live = tmp_path / f".rr.tmp-{os.getpid()}-xyz"  # a live run's folder is left alone
    live.mkdir()
    clean_stale(out)
    assert (out / "report.md").read_text() == "previous"  # the swap is completed backwards
    assert not (tmp_path / f".rr.tmp-{pid}-abc").exists() and live.exists()


def test_pool_workers_die_with_their_parent(tmp_path: Path) -> None:
    """A parent killed with SIGKILL takes its pool's workers with it."""
    import signal
    import subprocess
    import sys
    import textwrap
    import time

    script = tmp_path / "p.py"
    script.write_text(
        textwrap.dedent(
            """
            import os, time
            from ikcompare.pool import pool

            def f(_):
                time.sleep(0.2)
                return os.getpid()

            if __name__ == "__main__":
                ex = pool(2)
                print(" ".join(str(p) for p in set(ex.map(f, range(8)))), flush=True)
                time.sleep(60)
            """
        )
    )
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    workers = [int(p) for p in proc.stdout.readline().split()]
    assert workers
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive_pid(p) for p in workers):
        time.sleep(0.1)
    assert not any(_alive_pid(p) for p in workers)


def _alive_pid(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_latency_is_one_call_per_sampled_row_and_an_old_report_still_renders(
    report_dir: Path, tmp_path: Path
) -> None:
    """``latency.csv`` names rows of ``results.csv`` (every solver on the same sample); a report
    folder made before it existed renders with throughput only."""
    import shutil

    from ikcompare.report.render import render
    from ikcompare.results.csv_io import read_table
    from ikcompare.results.rows import TimingRow

    rows = read_csv(report_dir / "results.csv.gz", ResultRow, index="row")[0]
    lat = read_table(report_dir / "latency.csv", TimingRow)
    sampled = [rows[i] for i in lat["row"].tolist()]
    per_solver = {s: {(r.target_id, r.guess) for r in sampled if r.solver == s} for s in SOLVERS}
    assert len({frozenset(v) for v in per_solver.values()}) == 1  # the same sample for all
    assert all(t > 0 for t in lat["time_us"].tolist())
    summary = json.loads((report_dir / "summary.json").read_text())
    assert all(summary["solvers"][s]["latency_samples"] == len(per_solver[s]) for s in SOLVERS)
    old = tmp_path / "old"
    shutil.copytree(report_dir, old)
    (old / "latency.csv").unlink()
    again = render(old)
    assert "latency_us" not in again["solvers"]["dls"]
    assert "per target (throughput" in (old / "report.md").read_text()


def test_results_are_compressed_deterministically_and_an_old_folder_still_reads(
    report_dir: Path, tmp_path: Path
) -> None:
    """``results.csv.gz``: a gzip header without a name or a time stamp, the same bytes for
    the same rows, readable by pandas; a folder with an uncompressed ``results.csv`` (made
    before 0.3) renders the same summary."""
    import shutil

    import pandas as pd

    from ikcompare.report.render import render
    from ikcompare.results.csv_io import save

    data = (report_dir / "results.csv.gz").read_bytes()
    assert data[:2] == b"\x1f\x8b" and data[3] == 0 and data[4:8] == b"\0\0\0\0"  # no name, mtime 0
    text = gzip.decompress(data).decode()
    again = tmp_path / "again.csv.gz"
    save(again, text)
    assert again.read_bytes() == data  # the same text, the same bytes
    frame = pd.read_csv(report_dir / "results.csv.gz")
    assert len(frame) == text.count("\n") - 1 and list(frame.columns)[:2] == ["row", "target_id"]
    old = tmp_path / "old"
    shutil.copytree(report_dir, old)
    (old / "results.csv").write_text(text)
    (old / "results.csv.gz").unlink()
    new_summary = json.loads((report_dir / "summary.json").read_text())
    old_summary = render(old)
    assert old_summary["solvers"] == new_summary["solvers"]


def test_the_report_rendered_at_publish_equals_one_rendered_from_its_files(
    report_dir: Path, tmp_path: Path
) -> None:
    """``publish`` renders from the tables and maps it has just written, not from the parsed
    files; rendering the folder again from its files alone gives the same summary, documents
    and figures."""
    import shutil

    from ikcompare.report.render import render

    again = tmp_path / "again"
    shutil.copytree(report_dir, again)
    for png in again.glob("*.png"):
        png.unlink()
    render(again)
    names = ["summary.json", "report.md", "report.html"]
    names += sorted(p.name for p in report_dir.glob("*.png"))
    assert any(n.startswith("basin_") for n in names) and "success_map.png" in names
    for name in names:
        assert (again / name).read_bytes() == (report_dir / name).read_bytes(), name
