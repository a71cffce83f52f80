"""Typed tables ↔ CSV: deterministic writing, validated reading, column by column.

Floats are written with ``repr`` (the shortest string that round-trips), NaN as
``nan``, booleans as ``true``/``false``, a missing value as an empty field. The
same rows give the same bytes. Reading checks the header against the row type
(and, with ``index``, that the index column counts 0, 1, …) and every value
against its column's type; :class:`ResultsFileError` names the file, line and
column of the first bad value.

A file whose name ends in ``.gz`` (``results.csv.gz``, :data:`RESULTS`) is gzip-compressed
deterministically: no file name and a zero time stamp in the header, so the same rows give
the same bytes (``gzip -dc``, or ``pandas.read_csv`` as it is, reads it).

Both directions work on whole columns (:class:`~ikcompare.results.table.Table`):
a value is formatted or parsed by one list comprehension or one numpy call per
column, never through a Python object per row.
"""

from __future__ import annotations

import csv
import gzip
import io
import itertools
import queue
import re
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from ikcompare.models.exceptions import ResultsFileError
from ikcompare.results.table import VECTOR, Table, column_array, fields

R = TypeVar("R")

__all__ = [
    "RESULTS",
    "ResultsFileError",
    "columns",
    "float_texts",
    "int_texts",
    "plain_fields",
    "read_csv",
    "read_table",
    "results_path",
    "save",
    "save_table",
    "to_csv",
    "write_table",
]

#: The results file of a report folder (one row per target × initial guess × solver).
RESULTS = "results.csv.gz"
#: The name it had before it was compressed (a folder made then still reads).
OLD_RESULTS = "results.csv"
#: gzip's level for results files: 3. On the 357 MB of text of a 1.24 M-row file, deflate
#: takes 1.7 s at 3 and 5.8 s at 6 (the default) for 16 % fewer bytes; 1 saves 0.2 s for
#: 3 % more, and 4 to 9 switch to deflate's slower lazy matching (DECISIONS.md).
LEVEL = 3
#: Rows formatted or parsed at a time (the text of one block is all that is held).
BLOCK = 1 << 15
#: Formatted blocks that may wait for the compressing thread (:func:`_write_behind`).
AHEAD = 2


def results_path(folder: Path) -> Path:
    """The results file of a report folder: :data:`RESULTS`, or an older :data:`OLD_RESULTS`."""
    path = Path(folder) / RESULTS
    old = Path(folder) / OLD_RESULTS
    return old if not path.exists() and old.exists() else path


def save(path: Path, text: str) -> None:
    """Write ``text`` to ``path``: gzip-compressed, deterministically, if it ends in ``.gz``."""
    data = text.encode("utf-8")
    if path.name.endswith(".gz"):
        out = io.BytesIO()
        with gzip.GzipFile(filename="", mode="wb", fileobj=out, mtime=0, compresslevel=LEVEL) as gz:
            gz.write(data)
        data = out.getvalue()
    path.write_bytes(data)


def columns(cls: type, n: int) -> list[str]:
    """The CSV columns of row type ``cls`` for ``n`` joints."""
    out: list[str] = []
    for name, typ in fields(cls):
        if typ == VECTOR:
            out.extend(f"{name}_{i + 1}" for i in range(n))
        else:
            out.append(name)
    return out


#: A float column of a block is formatted once per distinct value when at most this share
#: of its values are distinct (a target's x and y repeat on every guess and solver).
DISTINCT_SHARE = 0.75
#: A column is first judged by its first rows (about as many distinct as the column).
SAMPLE = 512


def float_texts(col: np.ndarray) -> list[str]:
    """``repr`` of every value of a float column (``nan``, ``inf``: repr's spelling).

    ``repr`` is most of a million-row file's writing time, and many columns repeat their
    values, so a column with few distinct values formats each once (``numpy.unique``;
    one whose first :data:`SAMPLE` values are mostly distinct is not sorted).
    The strings are repr's either way; a column holding both 0.0 and -0.0, which unique
    would merge, is formatted value by value.
    """
    values = col.tolist()
    if col.size < 64:
        return list(map(repr, values))
    head = col[:SAMPLE]  # first rows, where a repeat sits beside its value (the solvers')
    if np.unique(head).size > DISTINCT_SHARE * head.size:
        return list(map(repr, values))  # sorting would not pay
    distinct, at = np.unique(col, return_inverse=True)
    if distinct.size > DISTINCT_SHARE * col.size:
        return list(map(repr, values))
    zero = col == 0.0
    if zero.any() and np.unique(np.signbit(col[zero])).size > 1:
        return list(map(repr, values))
    texts = np.array(list(map(repr, distinct.tolist())), dtype=object)
    out: list[str] = texts[at].tolist()
    return out


def int_texts(col: np.ndarray) -> list[str]:
    """``str`` of every value of an int column.

    A column whose values span fewer numbers than it has values (iteration counts, a
    target id repeated for every guess and solver) formats each number of the span once.
    """
    values = col.tolist()
    if col.size < 64:
        return list(map(str, values))
    lo, hi = int(col.min()), int(col.max())
    if hi - lo >= col.size:
        return list(map(str, values))
    texts = np.array(list(map(str, range(lo, hi + 1))), dtype=object)
    out: list[str] = texts[col - lo].tolist()
    return out


def _texts(typ: str, col: np.ndarray) -> list[str]:
    """The CSV fields of one column."""
    base = typ.removesuffix(" | None")
    if typ == "float":
        return float_texts(col)
    if typ == "int":
        return int_texts(col)
    values = col.tolist()
    if typ == "bool":
        return ["true" if v else "false" for v in values]
    if base == "str":
        return ["" if v is None else v for v in values]
    if base == "bool":
        return ["" if v is None else "true" if v else "false" for v in values]
    if base == "float":
        return ["" if v is None else repr(float(v)) for v in values]
    return ["" if v is None else str(int(v)) for v in values]


#: A field csv quotes (QUOTE_MINIMAL): one holding the delimiter, the quote or a line end.
_QUOTED = re.compile(r'[,"\r\n]')


def plain_fields(texts: Sequence[str]) -> bool:
    """Whether csv would write every one of ``texts`` as it is (none needs quoting).

    Only the distinct values are looked at: a column of labels has a few.
    """
    return not any(_QUOTED.search(t) for t in set(texts))


def _block_records(
    table: Table[Any], index: str | None, start: int, stop: int
) -> tuple[Iterator[tuple[str, ...]], bool]:
    """The CSV records of rows ``start`` to ``stop`` (each field formatted column by column).

    And whether no field needs quoting: numbers never do, so only the text columns'
    distinct values are looked at.
    """
    cols: list[list[str]] = [[str(i) for i in range(start, stop)]] if index else []
    plain = True
    for name, typ in fields(table.cls):
        texts, ok = _formatted(table, typ, table.columns[name][start:stop])
        cols.extend(texts)
        plain = plain and ok
    return zip(*cols, strict=True), plain and len(cols) > 1


def _formatted(table: Table[Any], typ: str, col: np.ndarray) -> tuple[list[list[str]], bool]:
    """The CSV fields of one field's rows (a vector's: a list per joint), and if all are plain.

    Plain: no field needs quoting (numbers never do).
    """
    if typ == VECTOR:
        return [float_texts(col[:, j]) for j in range(table.n)], True
    texts = _texts(typ, col)
    return [texts], not typ.startswith("str") or plain_fields(texts)


def _shared_records(
    table: Table[Any], index: str | None, start: int, stop: int, lead: int
) -> tuple[Iterator[tuple[str, ...]], bool]:
    """:func:`_block_records` of a table whose consecutive rows share its first ``lead`` fields.

    A results row's item (a target and a guess) is shared by every solver's row. Those
    fields are formatted and joined once per run of rows that agree on them, bit for
    bit (a float's bits, not its value: 0.0 and -0.0 are written differently; a text
    field's text), and each row's record is its index, that joined text and its own
    fields: the same text, in fewer pieces.
    """
    shared, own = fields(table.cls)[:lead], fields(table.cls)[lead:]
    m = stop - start
    new = np.zeros(m, dtype=bool)
    new[:1] = True
    texts: dict[str, np.ndarray] = {}
    plain = True
    for name, typ in shared:
        col = table.columns[name][start:stop]
        if col.dtype == object:
            words = _texts(typ, col)
            plain = plain and (not typ.startswith("str") or plain_fields(words))
            col = texts[name] = np.array(words, dtype=object)
        elif col.dtype == np.float64:
            col = col.view(np.int64)
        differs = col[1:] != col[:-1]
        new[1:] |= differs.any(axis=1) if differs.ndim > 1 else differs
    at = np.flatnonzero(new)
    lead_cols: list[list[str]] = []
    for name, typ in shared:
        if name in texts:
            lead_cols.append(texts[name][at].tolist())
        else:
            lead_cols.extend(_formatted(table, typ, table.columns[name][start:stop][at])[0])
    joined = np.array(list(map(",".join, zip(*lead_cols, strict=True))), dtype=object)
    cols: list[list[str]] = [[str(i) for i in range(start, stop)]] if index else []
    cols.append(joined[np.cumsum(new) - 1].tolist())
    for name, typ in own:
        parts, ok = _formatted(table, typ, table.columns[name][start:stop])
        cols.extend(parts)
        plain = plain and ok
    return zip(*cols, strict=True), plain


def _text_blocks(table: Table[Any], index: str | None = None) -> Iterator[str]:
    """The CSV text of ``table``: its header line, then :data:`BLOCK` rows at a time.

    Only one block's fields exist as text at once, so writing a million rows costs the
    memory of :data:`BLOCK` rows, not of the file. A block with no field to quote is
    joined directly (the text csv would write, without its per-row calls); else csv writes it.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(([index] if index else []) + columns(table.cls, table.n))
    yield buf.getvalue()
    lead = int(getattr(table.cls, "SHARED_LEAD", 0))
    for start in range(0, len(table), BLOCK):
        stop = min(start + BLOCK, len(table))
        if lead:
            records, plain = _shared_records(table, index, start, stop, lead)
            if plain:
                yield "\n".join(map(",".join, records)) + "\n"
                continue
        records, plain = _block_records(table, index, start, stop)
        if plain:
            yield "\n".join(map(",".join, records)) + "\n"
            continue
        buf.seek(0)
        buf.truncate()
        writer.writerows(records)
        yield buf.getvalue()


def write_table(table: Table[Any], index: str | None = None) -> str:
    """CSV text of ``table``, optionally with an index column (0, 1, …) first."""
    return "".join(_text_blocks(table, index))


def save_table(path: Path, table: Table[Any], index: str | None = None) -> None:
    """Write ``table`` to ``path`` as :func:`save` writes its text, streamed block by block.

    The bytes equal ``save(path, write_table(table, index))``: the same text, and for a
    ``.gz`` name the same deterministic gzip stream (no name, time stamp 0, :data:`LEVEL`;
    deflate's output does not depend on how its input is split, and nothing is flushed
    before the end). A ``.gz`` file is compressed by a second thread while the next
    block is formatted (:func:`_write_behind`).
    """
    path = Path(path)
    with path.open("wb") as raw:
        if path.name.endswith(".gz"):
            with gzip.GzipFile(
                filename="", mode="wb", fileobj=raw, mtime=0, compresslevel=LEVEL
            ) as gz:
                _write_behind(gz.write, _text_blocks(table, index))
        else:
            for text in _text_blocks(table, index):
                raw.write(text.encode("utf-8"))


def _write_behind(write: Callable[[bytes], Any], texts: Iterator[str]) -> None:
    """``write`` every text's UTF-8 bytes, in order, on a thread of its own.

    zlib releases the GIL while it compresses, so deflating a block overlaps formatting
    the next one (about half of a million-row file's writing time each). At most
    :data:`AHEAD` blocks wait. The thread has ended when this returns or raises: a
    failed write is raised here, and a failure or interrupt while formatting stops it.
    """
    pending: queue.Queue[bytes | None] = queue.Queue(maxsize=AHEAD)
    failed: list[BaseException] = []

    def drain() -> None:
        while (data := pending.get()) is not None:
            if failed:
                continue  # a write failed: take the rest unwritten, so no put blocks
            try:
                write(data)
            except BaseException as exc:  # raised again by the formatting thread
                failed.append(exc)

    worker = threading.Thread(target=drain, name="ikcompare-gzip", daemon=True)
    worker.start()
    try:
        for text in texts:
            if failed:
                break
            pending.put(text.encode("utf-8"))
    finally:
        pending.put(None)
        worker.join()
    if failed:
        raise failed[0]


def to_csv(rows: Sequence[Any], cls: type, n: int, index: str | None = None) -> str:
    """CSV text of ``rows`` (instances of ``cls``): :func:`write_table` of their table."""
    return write_table(Table.from_rows(cls, rows, n), index)


def _parse_one(typ: str, text: str) -> object:
    """One field's value (raises ValueError when it is not of type ``typ``)."""
    optional = typ.endswith(" | None")
    base = typ.removesuffix(" | None")
    if text == "":
        if optional or base == "str":
            return None if optional else ""
        raise ValueError("empty")
    if base == "bool":
        if text not in ("true", "false"):
            raise ValueError(text)
        return text == "true"
    if base == "int":
        return int(text)
    if base == "float":
        return float(text)
    return text


def _shared(texts: Sequence[str]) -> list[str]:
    """``texts`` with equal strings made one object (a column repeats a few labels)."""
    seen: dict[str, str] = {}
    return [seen.setdefault(t, t) for t in texts]


def _parse_column(typ: str, texts: Sequence[str]) -> np.ndarray:
    """One column's values (raises ValueError or KeyError at a bad field)."""
    if typ == "float" or typ == VECTOR:
        if "" in texts:
            raise ValueError("empty")
        return np.array(texts, dtype=np.float64)
    if typ == "int":
        return np.array([int(t) for t in texts], dtype=np.int64)
    if typ == "bool":
        arr = np.array(texts, dtype=object)
        true = arr == "true"
        if not np.all(true | (arr == "false")):
            raise ValueError("not a boolean")
        return true
    if typ == "str":
        return column_array(typ, _shared(texts))
    if typ == "str | None":
        return column_array(typ, [t or None for t in _shared(texts)])
    if typ == "bool | None":
        table = {"true": True, "false": False, "": None}
        return column_array(typ, [table[t] for t in texts])  # KeyError: not a boolean
    if typ == "float | None" and "" not in texts:
        return column_array(typ, np.array(texts, dtype=np.float64).tolist())
    if typ.endswith(" | None") and not any(texts):  # an empty column (φ of position targets)
        return column_array(typ, [None] * len(texts))
    return column_array(typ, [_parse_one(typ, t) for t in texts])


def _first_bad(typ: str, texts: Sequence[str]) -> int:
    """The position of the first field of ``texts`` that is not of type ``typ``."""
    one = "float" if typ == VECTOR else typ
    for k, t in enumerate(texts):
        try:
            _parse_one(one, t)
        except ValueError:
            return k
    return 0


def _open_text(path: Path) -> Any:
    """``path`` opened for reading as text (gunzipped if its name ends in ``.gz``)."""
    if path.name.endswith(".gz"):
        return gzip.open(path, mode="rt", newline="", encoding="utf-8")
    return path.open(newline="", encoding="utf-8")


def _header(reader: Any, path: Path, cls: Any, index: str | None) -> tuple[list[str], int]:
    """The checked header of a CSV file of row type ``cls``, and its number of joints."""
    where = str(path)
    header = next(reader, None)
    if header is None:
        raise ResultsFileError(f"{where}: empty file (no header)", path=where)
    vec = [name for name, typ in fields(cls) if typ == VECTOR]
    n = 0
    if vec:
        pat = re.compile(rf"^{re.escape(vec[0])}_(\d+)$")
        n = sum(1 for h in header if pat.match(h))
    expected = ([index] if index else []) + columns(cls, n)
    if header != expected:
        raise ResultsFileError(
            f"{where}: columns {header} do not match {cls.__name__} ({expected})", path=where
        )
    return header, n


def _parse_block(
    records: list[list[str]],
    header: list[str],
    cls: Any,
    n: int,
    index: str | None,
    start: int,
    where: str,
) -> dict[str, np.ndarray]:
    """The columns of the records of file lines ``start + 2``, … (checked field by field)."""
    for line, rec in enumerate(records, start=start + 2):
        if len(rec) != len(header):
            raise ResultsFileError(
                f"{where}, line {line}: {len(rec)} fields, expected {len(header)}", path=where
            )
    texts: list[Sequence[str]] = list(zip(*records, strict=True)) if records else [()] * len(header)
    k = 0
    if index:
        want = [str(i) for i in range(start, start + len(records))]
        if list(texts[0]) != want:
            bad = next(i for i, (a, b) in enumerate(zip(texts[0], want, strict=True)) if a != b)
            raise ResultsFileError(
                f"{where}, line {start + bad + 2}: {index} = {texts[0][bad]!r}, "
                f"expected {start + bad}",
                path=where,
            )
        k = 1
    cols: dict[str, np.ndarray] = {}
    errors: list[tuple[int, int, str]] = []  # (line, column, type): the first bad field of each
    for name, typ in fields(cls):
        width = n if typ == VECTOR else 1
        parts = []
        for j in range(k, k + width):
            try:
                parts.append(_parse_column(typ, texts[j]))
            except (ValueError, KeyError):
                errors.append((_first_bad(typ, texts[j]) + 2, j, typ))
        if typ == VECTOR and len(parts) == width:
            cols[name] = np.stack(parts, axis=1) if width else np.empty((len(records), 0))
        elif parts:
            cols[name] = parts[0]
        k += width
    if errors:
        line, j, typ = min(errors)
        raise ResultsFileError(
            f"{where}, line {start + line}: column {header[j]!r} = "
            f"{records[line - 2][j]!r} is not {typ}",
            path=where,
        )
    return cols


def read_table(path: Path, cls: type[R], index: str | None = None) -> Table[R]:
    """The rows of a CSV file of row type ``cls`` as a table (its ``n`` from the header).

    The file is parsed :data:`BLOCK` records at a time, so reading a million rows costs the
    memory of the table and of one block's text, not of the file's text.
    """
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ResultsFileError(f"results file {where!r} does not exist", path=where)
    blocks: list[dict[str, np.ndarray]] = []
    try:
        with _open_text(path) as f:
            reader = csv.reader(f)
            header, n = _header(reader, path, cls, index)
            start = 0
            while True:
                records = list(itertools.islice(reader, BLOCK))
                if not records and blocks:
                    break
                blocks.append(_parse_block(records, header, cls, n, index, start, where))
                if not records:
                    break
                start += len(records)
    except (UnicodeDecodeError, csv.Error, OSError, EOFError) as exc:
        raise ResultsFileError(f"{where}: not a CSV file ({exc})", path=where) from exc
    if len(blocks) == 1:
        return Table(cls, n, blocks[0])
    names = [name for name, _ in fields(cls)]
    return Table(cls, n, {k: np.concatenate([b[k] for b in blocks]) for k in names})


def read_csv(path: Path, cls: Any, index: str | None = None) -> tuple[list[Any], int]:
    """The rows of a CSV file of row type ``cls`` as typed rows, and its number of joints."""
    table = read_table(path, cls, index)
    return list(table.rows()), table.n
