"""Jobs in forked processes: a report's figures side by side, its results file beside the rest.

The same files, in order, and no process left."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

from ikcompare import publish as publish_module
from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import run
from ikcompare.forked import beside, can_fork, run_all
from ikcompare.models import load_chain
from ikcompare.publish import publish
from ikcompare.report.render import render

pytestmark = pytest.mark.skipif(not can_fork(), reason="figures are drawn in forked processes")


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _children() -> set[int]:
    me = os.getpid()
    out = set()
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == me and fields[0] != "Z":
                out.add(int(d.name))
    return out


def test_two_drawers_write_the_same_files_as_one(tmp_path: Path) -> None:
    spec = RunSpec(
        "rr_limited", load_chain("rr_limited"), ("dls", "qp"), n_legal=8, n_disc=8, grid=6,
        basin_grid=5, n_random=1, basin_targets=2, starts=3, start_targets=2, prob_grid=3,
    )  # fmt: skip
    one = publish(spec, run(spec, workers=1, progress=False), tmp_path / "one", ["test"], 1)
    two = tmp_path / "two"
    shutil.copytree(one, two)
    for png in two.glob("*.png"):
        png.unlink()
    before = _children()
    render(two, None, 2)
    assert _children() <= before  # the drawers are gone
    a, b = _digests(one), _digests(two)
    assert [n for n in a if n.endswith(".png")] == [n for n in b if n.endswith(".png")]
    assert len([n for n in a if n.endswith(".png")]) >= 6
    # every file, the timing histogram too: the same run's files, rendered again
    assert a == b


def _square(k: int) -> int:
    return k * k


def test_run_all_keeps_the_jobs_order_and_runs_each_once_in_a_child() -> None:
    jobs = [lambda k=k: (_square(k), os.getpid()) for k in range(7)]
    out = run_all(jobs, workers=2)
    assert [v for v, _ in out] == [k * k for k in range(7)]
    assert os.getpid() not in {pid for _, pid in out}  # drawn in the forked processes
    serial = run_all(jobs, workers=1)
    assert [v for v, _ in serial] == [k * k for k in range(7)]
    assert {pid for _, pid in serial} == {os.getpid()}


def test_a_failing_figure_raises_and_leaves_no_drawer() -> None:
    def broken() -> str:
        raise ValueError("figure 2 cannot be drawn")

    before = _children()
    with pytest.raises(ValueError, match="figure 2 cannot be drawn"):
        run_all([lambda: "a.png", broken, lambda: "c.png"], workers=2)
    assert _children() <= before
    assert run_all([lambda: "again.png"] * 3, workers=2) == ["again.png"] * 3  # usable again


def test_beside_runs_the_job_in_a_child_while_the_block_goes_on() -> None:
    before = _children()
    with beside(lambda: (_square(9), os.getpid())) as wait:
        assert _children() - before  # started before the block's own work
        value, pid = wait()
        assert wait() == (value, pid)  # waiting again gives the same result
    assert value == 81
    assert pid != os.getpid()
    assert _children() <= before
    with beside(lambda: (_square(4), os.getpid()), fork=False) as wait:
        assert not _children() - before
        assert wait() == (16, os.getpid())


def test_beside_raises_the_jobs_error_and_an_error_in_the_block_ends_the_job(
    tmp_path: Path,
) -> None:
    def broken() -> None:
        raise OSError("no space left on the disk")

    before = _children()
    with pytest.raises(OSError, match="no space left"), beside(broken) as wait:
        wait()
    assert _children() <= before
    flag = tmp_path / "flag"

    def slow() -> None:
        import time

        time.sleep(5)
        flag.write_text("the job outlived its block")

    with pytest.raises(KeyError), beside(slow):
        raise KeyError("the block failed")
    assert _children() <= before  # killed at once, not waited for
    assert not flag.exists()


def test_a_report_written_beside_equals_one_written_in_turn(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # one provenance for both: its date is to the minute, and the two may straddle one
    made = publish_module.provenance(["test"])
    monkeypatch.setattr(publish_module, "provenance", lambda argv=None: made)
    spec = RunSpec(
        "rr_limited", load_chain("rr_limited"), ("dls", "qp"), n_legal=8, n_disc=8, grid=6,
        basin_grid=5, n_random=1, basin_targets=2, starts=3, start_targets=2, prob_grid=3,
    )  # fmt: skip
    output = run(spec, workers=1, progress=False)
    one = publish(spec, output, tmp_path / "one", ["test"], 1)
    before = _children()
    two = publish(spec, output, tmp_path / "two", ["test"], 2)
    assert _children() <= before
    assert _digests(one) == _digests(two)  # results.csv.gz and the listing of the files too
