"""One Ctrl-C ends a report within 2 s: exit 130, one line, no worker, the previous report intact.

A terminal sends SIGINT to the whole process group (workers included); ``kill -INT``
to the main process alone. Both, at seeded random moments: during start-up, the run
and the publishing of the report. A SIGTERM (``kill``, ``timeout``, a cancelled CI job)
ends it the same way, with exit 143.
"""

from __future__ import annotations

import hashlib
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ikcompare.cli.main import main

REPORT = ["report", "rr", "--name", "r", "--targets", "300", "--grid", "20", "--workers", "2",
          "--solvers", "dls,qp,lsq"]  # fmt: skip


def _foreground() -> None:
    """In the child: SIGINT at its default, as in a terminal's foreground job (a suite run
    as a shell's background job inherits it ignored, and the command would rightly keep
    ignoring it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _group_alive(pgid: int) -> list[str]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            found.append(stat.parent.name)
    return found


def _interrupt(
    proc: subprocess.Popen[bytes], group: bool, signum: int = signal.SIGINT
) -> tuple[bytes, float]:
    """SIGINT to ``proc``'s group (a terminal's Ctrl-C) or to it alone; ``(stderr, seconds)``."""
    sent = time.monotonic()
    if group:
        os.killpg(proc.pid, signum)
    else:
        os.kill(proc.pid, signum)
    try:
        _, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    return err, time.monotonic() - sent


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> Path:
    """An output folder holding an earlier report of another run under the same name."""
    out = tmp_path_factory.mktemp("out")
    argv = [*REPORT[:5], "3", "--grid", "2", "--workers", "1", "--solvers", "dls", "--out"]
    assert main([*argv, str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def run_time(tmp_path_factory) -> float:
    """The wall time [s] of the report run to its end on this machine (the signals fall in it)."""
    out = tmp_path_factory.mktemp("whole")
    began = time.monotonic()
    subprocess.run(
        [sys.executable, "-m", "ikcompare", *REPORT, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        check=True,
    )
    return time.monotonic() - began


@pytest.mark.parametrize(
    ("k", "signum"),
    [(k, signal.SIGINT) for k in range(10)] + [(k, signal.SIGTERM) for k in range(10, 16)],
)
def test_one_ctrl_c_or_sigterm_ends_a_report_cleanly(
    earlier: Path, run_time: float, k: int, signum: int
) -> None:
    before = _digest(earlier)
    # a seeded moment of the run: start-up, solving or publishing, on a fast machine or slow
    delay = random.Random(k).uniform(0.05, 0.8 * run_time)
    proc = subprocess.Popen(
        [sys.executable, "-m", "ikcompare", *REPORT, "--out", str(earlier)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group, as a terminal's foreground job
        preexec_fn=_foreground,
    )
    time.sleep(delay)
    err, took = _interrupt(proc, group=k % 2 == 0, signum=signum)
    text = err.decode()
    why = f"signal at {delay:.2f} s, exit {proc.returncode} after {took:.2f} s: {text}"
    assert proc.returncode == 128 + signum, why
    assert took < 2.0, why
    said = "interrupted" if signum == signal.SIGINT else "terminated"
    assert text.endswith(f"ikcompare: {said}\n") and "Traceback" not in text, why
    deadline = time.monotonic() + 2.0
    while _group_alive(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _group_alive(proc.pid)  # no live workers
    assert _digest(earlier) == before  # the previous report intact
    assert sorted(p.name for p in earlier.iterdir()) == ["r"]  # no debris


LONG = "dls[restarts=10000,budget=1000000,kinematics=pinocchio]"  # seconds: unreachable target
CASE = f"""[[case]]
name = "long"
chain = "rrr"
target = [9.0, 9.0]
expect_class = "unreachable"
expect_branches = []
solvers = ["{LONG}"]
require_success = []
"""


@pytest.mark.parametrize(
    "argv", [["bench", "rr", "rrr", "--targets", "200000"], ["cases", "CASE"],
             ["solve", "rrr", "--target", "9,9", "--solvers", LONG]],
    ids=["bench", "cases", "solve"],
)  # fmt: skip
def test_one_ctrl_c_ends_every_command(tmp_path: Path, argv: list[str]) -> None:
    case = tmp_path / "long.toml"
    case.write_text(CASE)
    proc = subprocess.Popen(
        [sys.executable, "-m", "ikcompare", *(str(case) if a == "CASE" else a for a in argv)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=_foreground,
    )
    time.sleep(1.5)
    err, took = _interrupt(proc, group=True)
    assert proc.returncode == 130 and took < 2.0
    assert err.decode().endswith("ikcompare: interrupted\n") and b"Traceback" not in err


def test_a_failed_pool_leaves_the_callers_sigint_handler_as_it_was() -> None:
    """An API user's session keeps its Ctrl-C after a run that failed inside a pool."""
    from ikcompare.pool import pool

    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(ZeroDivisionError), pool(2) as executor:
        list(executor.map(abs, [1, 2]))
        raise ZeroDivisionError
    assert signal.getsignal(signal.SIGINT) is before


def test_a_worker_is_forked_with_sigint_blocked(monkeypatch) -> None:
    """A Ctrl-C during ``os.fork`` waits until the worker is started (no at-fork traceback)."""
    import signal
    from concurrent.futures import ProcessPoolExecutor

    from ikcompare.pool import pool

    masks: list[set[int]] = []
    spawn = ProcessPoolExecutor._spawn_process  # type: ignore[attr-defined]

    def spy(self) -> None:
        masks.append(set(signal.pthread_sigmask(signal.SIG_BLOCK, [])))
        spawn(self)

    monkeypatch.setattr(ProcessPoolExecutor, "_spawn_process", spy)
    with pool(2) as executor:
        assert list(executor.map(abs, [-1, -2])) == [1, 2]
    assert len(masks) == 2 and all(signal.SIGINT in m for m in masks)
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])


def test_a_ctrl_c_that_python_cannot_raise_prints_no_traceback() -> None:
    """A Ctrl-C landing in a weakref callback (as in the import machinery's) cannot be
    raised; Python hands it to ``sys.unraisablehook``, which would print a traceback. It
    is recorded (a later checkpoint raises it) and dropped quietly; another error is not."""
    code = (
        "import os, signal, sys, weakref\n"
        "from ikcompare import interrupt\n"
        "interrupt.install()\n"
        "class A: pass\n"
        "def cb(_):\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    for _ in range(10**6): pass\n"  # the handler runs here, inside the callback
        "def bad(_): raise ValueError('kept')\n"
        "a = A(); r = weakref.ref(a, cb); del a\n"
        "print('received', interrupt.received(), flush=True)\n"
        "b = A(); s = weakref.ref(b, bad); del b\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False,
        preexec_fn=_foreground,  # a background job's child inherits SIGINT ignored
    )  # fmt: skip
    assert proc.stdout == "received True\n"
    assert "KeyboardInterrupt" not in proc.stderr
    assert "ValueError: kept" in proc.stderr  # other unraisable errors still printed
