"""A report's figures drawn side by side: the same files, in order, and no process left."""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import run
from ikcompare.models import load_chain
from ikcompare.publish import publish
from ikcompare.report.figures import can_fork, draw_all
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


def test_draw_all_keeps_the_jobs_order_and_runs_each_once_in_a_child() -> None:
    jobs = [lambda k=k: (_square(k), os.getpid()) for k in range(7)]
    out = draw_all(jobs, workers=2)
    assert [v for v, _ in out] == [k * k for k in range(7)]
    assert os.getpid() not in {pid for _, pid in out}  # drawn in the forked processes
    serial = draw_all(jobs, workers=1)
    assert [v for v, _ in serial] == [k * k for k in range(7)]
    assert {pid for _, pid in serial} == {os.getpid()}


def test_a_failing_figure_raises_and_leaves_no_drawer() -> None:
    def broken() -> str:
        raise ValueError("figure 2 cannot be drawn")

    before = _children()
    with pytest.raises(ValueError, match="figure 2 cannot be drawn"):
        draw_all([lambda: "a.png", broken, lambda: "c.png"], workers=2)
    assert _children() <= before
    assert draw_all([lambda: "again.png"] * 3, workers=2) == ["again.png"] * 3  # usable again
