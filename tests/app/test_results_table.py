"""The column table of the results files and its CSV reader and writer."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ikcompare.models.exceptions import ResultsFileError
from ikcompare.results.csv_io import read_table, to_csv, write_table
from ikcompare.results.rows import BranchRow, ResultRow
from ikcompare.results.table import Table


def _row(k: int, **changes) -> ResultRow:
    base = dict(
        target_id=k, target_set="legal", x=0.1 * k, y=-1 / 3, phi_target=None,
        target_class="feasible", boundary=False, legal_branches="elbow_down;elbow_up",
        n_branches=2, guess="random", guess_branch="elbow_up", across_seam=k % 2 == 1,
        q0=(0.5, math.pi), solver="qp[backend=osqp,defaults=true]", status="converged",
        claimed_success=True, converged=True, within_limits=True, success=True,
        false_success=False, error=1e-17 * k, max_limit_violation=0.0, iterations=k,
        restarts=0, branch=None if k % 3 == 0 else "elbow_up", phi=math.nan,
        on_legal_family=None if k % 2 else k % 4 == 0, q=(-0.0, 1e300),
    )  # fmt: skip
    base.update(changes)
    return ResultRow(**base)  # type: ignore[arg-type]


def test_a_table_round_trips_through_csv_bit_for_bit(tmp_path: Path) -> None:
    """Rows → table → CSV → table → rows gives the rows back; quoting, None, NaN, -0.0 kept."""
    rows = [_row(k) for k in range(7)] + [_row(7, phi_target=0.25, x=2.0)]
    text = write_table(Table.from_rows(ResultRow, rows, 2), index="row")
    assert '"qp[backend=osqp,defaults=true]"' in text  # the comma is quoted
    path = tmp_path / "results.csv"
    path.write_text(text)
    table = read_table(path, ResultRow, index="row")
    back = list(table.rows())
    for a, b in zip(rows, back, strict=True):
        assert repr(a) == repr(b)  # repr: NaN and -0.0 compared as written
    assert write_table(table, index="row") == text
    assert to_csv(rows, ResultRow, 2, index="row") == text


def test_take_and_concat_keep_rows_in_order() -> None:
    rows = [_row(k) for k in range(6)]
    table = Table.from_rows(ResultRow, rows, 2)
    odd = table.take(table["across_seam"])
    assert [r.target_id for r in odd.rows()] == [1, 3, 5]
    both = Table.concat(ResultRow, [odd, table.take(np.array([0]))], 2)
    assert both["target_id"].tolist() == [1, 3, 5, 0]
    assert len(Table.concat(ResultRow, [], 2)) == 0


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda lines: [*lines[:1], lines[1].replace(",7,", ",seven,", 1), *lines[2:]], "line 2"),
        (lambda lines: [lines[0].replace("target_id", "target"), *lines[1:]], "do not match"),
        (lambda lines: [*lines[:2], lines[2] + ",1", *lines[3:]], "line 3: 9 fields, expected 8"),
        (lambda lines: [*lines[:2], "5" + lines[2][1:], *lines[3:]], "target = '5', expected 1"),
        (lambda lines: [*lines[:3], lines[3].replace("true", "yes", 1), *lines[4:]], "line 4"),
        (lambda lines: [*lines[:2], lines[2].replace("0.5", "", 1), *lines[3:]], "line 3"),
    ],
)
def test_a_malformed_results_file_names_its_line_and_column(tmp_path, edit, match) -> None:
    rows = [BranchRow(7 + k, "elbow_up", True, 0.5, 1, (0.5, 1.5)) for k in range(3)]
    text = to_csv(rows, BranchRow, 2, index="target")
    lines = text.splitlines()
    path = tmp_path / "branches.csv"
    path.write_text("\n".join(edit(lines)) + "\n")
    with pytest.raises(ResultsFileError, match=match):
        read_table(path, BranchRow, index="target")


def test_a_missing_or_empty_file_is_a_results_file_error(tmp_path: Path) -> None:
    with pytest.raises(ResultsFileError, match="does not exist"):
        read_table(tmp_path / "none.csv", BranchRow)
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ResultsFileError, match="empty file"):
        read_table(tmp_path / "empty.csv", BranchRow)


def test_a_table_is_written_and_read_block_by_block_with_the_same_bytes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Blocks of 3 rows: the streamed file has the bytes of the whole text saved at once
    (gzip too), blocks with and without a quoted field mix, the table reads back equal,
    and a bad value in a later block is named by its line in the file."""
    from ikcompare.results import csv_io

    monkeypatch.setattr(csv_io, "BLOCK", 3)
    rows = [_row(k, solver="dls" if k < 4 else "qp[a=1,b=2]") for k in range(8)]
    table = Table.from_rows(ResultRow, rows, 2)
    text = write_table(table, index="row")
    monkeypatch.setattr(csv_io, "BLOCK", 1 << 15)
    assert write_table(table, index="row") == text  # the block size changes no byte
    monkeypatch.setattr(csv_io, "BLOCK", 3)
    assert text.count('"qp[a=1,b=2]"') == 4 and ",dls," in text
    for name in ("results.csv.gz", "results.csv"):
        streamed, whole = tmp_path / name, tmp_path / f"whole_{name}"
        csv_io.save_table(streamed, table, index="row")
        csv_io.save(whole, text)
        assert streamed.read_bytes() == whole.read_bytes()
        back = read_table(streamed, ResultRow, index="row")
        assert [repr(r) for r in back.rows()] == [repr(r) for r in rows]
        assert back["solver"][0] is back["solver"][1]  # a repeated label is one object
    lines = text.splitlines()
    lines[7] = lines[7].replace(",true,", ",maybe,", 1)  # row 6, in the third block
    (tmp_path / "bad.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ResultsFileError, match="line 8: column 'claimed_success' = 'maybe'"):
        read_table(tmp_path / "bad.csv", ResultRow, index="row")
    lines = text.splitlines()
    lines[6] = "9" + lines[6][1:]
    (tmp_path / "order.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ResultsFileError, match="line 7: row = '9', expected 5"):
        read_table(tmp_path / "order.csv", ResultRow, index="row")
    (tmp_path / "header.csv").write_text(lines[0] + "\n")
    assert len(read_table(tmp_path / "header.csv", ResultRow, index="row")) == 0


def test_float_columns_are_written_as_repr_whether_or_not_their_values_repeat() -> None:
    """The distinct-value shortcut gives repr's strings: repeats, NaN, ±inf, and a column
    with both zeros (which numpy.unique merges) or with unique values only."""
    from ikcompare.results.csv_io import float_texts

    rng = np.random.default_rng(3)
    few = rng.choice([0.1, -1 / 3, 1e300, 5e-324, math.nan, math.inf, -math.inf, 0.0], 500)
    cases = {
        "repeats": few,
        "both zeros": np.concatenate([few, [-0.0]]),
        "negative zero only": np.where(few == 0.0, -0.0, few),
        "unique": rng.normal(size=500),
        "short": few[:10],
    }
    for name, col in cases.items():
        assert float_texts(col) == [repr(v) for v in col.tolist()], name
    assert "-0.0" in float_texts(cases["both zeros"]) and "0.0" in float_texts(cases["both zeros"])
    assert "-0.0" in float_texts(cases["negative zero only"])


def test_int_columns_are_written_as_str_whether_or_not_their_span_is_short() -> None:
    """The short-span shortcut gives str's strings: counts, negative values, a repeated
    id, a wide span and a short column."""
    from ikcompare.results.csv_io import int_texts

    rng = np.random.default_rng(4)
    cases = {
        "counts": rng.integers(0, 1000, 5000),
        "negative": rng.integers(-40, 3, 500),
        "repeated id": np.repeat(np.arange(10_000, 10_100), 5),
        "wide": rng.integers(-(2**62), 2**62, 500),
        "short": np.arange(5),
        "one value": np.full(300, 7),
    }
    for name, col in cases.items():
        assert int_texts(col.astype(np.int64)) == [str(v) for v in col.tolist()], name


def test_rows_that_share_their_item_are_written_as_rows_that_do_not(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The item's fields formatted once per run of rows give the text of formatting every
    row: runs of solvers, a run broken by -0.0 against 0.0 (equal values, other text), by
    NaN, by None against a value, and a field that must be quoted (csv's path)."""
    rng = np.random.default_rng(8)
    rows = []
    for k in range(200):
        item = dict(
            target_id=k // 3, x=float(rng.normal()), y=-0.0 if k % 7 == 0 else 0.0,
            phi_target=None if k % 5 else 0.5,
            q0=(float(rng.normal()), math.nan if k % 9 == 0 else 1.0),
            guess_branch="elbow_up" if k % 2 else "",
        )  # fmt: skip
        for s in range(4):
            own = {**item, "y": 0.0} if k % 7 == 0 and s == 2 else item
            rows.append(_row(k, **own, solver=f"s{s}", error=float(rng.random())))
    table = Table.from_rows(ResultRow, rows, 2)
    quoted = Table.from_rows(ResultRow, [*rows[:50], _row(0, guess="a,b"), *rows[50:]], 2)
    for t in (table, quoted):
        shared = write_table(t, index="row")
        monkeypatch.setattr(ResultRow, "SHARED_LEAD", 0)
        assert write_table(t, index="row") == shared
        monkeypatch.undo()
    assert '"a,b"' in write_table(quoted, index="row")
    assert ",-0.0," in shared and ",nan," in shared


def test_the_compressing_thread_ends_when_writing_or_formatting_fails() -> None:
    """A failed write is raised to the caller; a failure while formatting stops the
    thread too; the bytes of the blocks before it were written in order."""
    import threading

    from ikcompare.results.csv_io import _write_behind

    def live() -> int:
        return sum(t.name == "ikcompare-gzip" for t in threading.enumerate())

    got: list[bytes] = []

    def disk_full(data: bytes) -> None:
        if len(got) == 3:
            raise OSError("No space left on device")
        got.append(data)

    with pytest.raises(OSError, match="No space"):
        _write_behind(disk_full, (f"block {k}\n" for k in range(1000)))
    assert got == [b"block 0\n", b"block 1\n", b"block 2\n"] and live() == 0

    def texts():
        yield "a"
        yield "b"
        raise RuntimeError("formatting failed")

    written: list[bytes] = []
    with pytest.raises(RuntimeError, match="formatting failed"):
        _write_behind(written.append, texts())
    assert written == [b"a", b"b"] and live() == 0


@pytest.mark.parametrize("kind", ["success", "basin", "starts", "probability"])
def test_a_map_is_the_text_csv_writes_row_by_row(kind: str) -> None:
    """The column-by-column map text equals csv's, row by row: repeated grid coordinates,
    -0.0, empty outcomes, a solver spec with a comma in the header, and a field that
    must be quoted (which takes csv's path)."""
    from ikcompare.results.map_data import MapData
    from ikcompare.results.map_io import FIXED, _csv_text, map_text

    rng = np.random.default_rng(7)
    side = 9
    ix, iy = np.meshgrid(np.arange(side), np.arange(side))
    grid = np.linspace(-1.7, 1.7, side)
    u, v = grid[ix.ravel()], grid[iy.ravel()]
    u[3] = -0.0
    if kind == "starts":
        u, v = ix.ravel().astype(float) * 7, iy.ravel().astype(float)
    words = ["converged", "failed", "", "elbow_up;elbow_down"]
    fixed = {k: list(rng.choice(words, side * side)) for k in FIXED[kind]}
    outcomes = {s: list(rng.choice(words, side * side)) for s in ("dls", "qp[a=1,b=2]")}
    data = MapData(kind, ix.ravel(), iy.ravel(), u, v, fixed, outcomes)
    text = map_text(data)
    assert text == _csv_text(data)
    assert '"qp[a=1,b=2]"' in text.splitlines()[0]
    outcomes["dls"][5] = 'a "quoted", field'
    assert map_text(data) == _csv_text(data)
    assert '"a ""quoted"", field"' in map_text(data)
    empty = MapData(kind, ix.ravel()[:0], iy.ravel()[:0], u[:0], v[:0],
                    {k: [] for k in fixed}, {s: [] for s in outcomes})  # fmt: skip
    assert map_text(empty) == _csv_text(empty)


def test_draining_parts_gives_their_concatenation_and_uses_them_up() -> None:
    parts = [Table.from_rows(ResultRow, [_row(k) for k in range(a, b)], 2) for a, b in
             ((0, 3), (3, 4), (4, 9))]  # fmt: skip
    whole = write_table(Table.concat(ResultRow, parts, 2))
    calls = []
    drained = Table.drain(ResultRow, parts, 2, lambda: calls.append(1))
    assert write_table(drained) == whole
    assert len(calls) == len(drained.columns)  # after every column
    assert all(not p.columns for p in parts)  # each part's columns let go


def test_equal_strings_of_a_column_are_one_object_and_signed_zeros_stay_apart() -> None:
    rows = [_row(k, status="".join(["conver", "ged"]), phi_target=-0.0 if k else 0.0)
            for k in range(4)]  # fmt: skip
    table = Table.from_rows(ResultRow, rows, 2)
    assert len({id(s) for s in table.columns["status"]}) == 1
    assert [math.copysign(1.0, v) for v in table.columns["phi_target"]] == [1.0, -1.0, -1.0, -1.0]


def test_freed_memory_is_handed_back_on_glibc_and_the_call_is_safe_everywhere() -> None:
    import platform

    from ikcompare import memory

    if platform.libc_ver()[0] == "glibc":
        assert memory._TRIM is not None  # malloc_trim found: the gathers hand memory back
    memory.release_freed_memory()  # never raises, found or not
