"""Typed rows ↔ CSV: deterministic writing, validated reading.

Floats are written with ``repr`` (the shortest string that round-trips), NaN as
``nan``, booleans as ``true``/``false``, a missing value as an empty field. The
same rows give the same bytes. Reading checks the header against the row type
(and, with ``index``, that the index column counts 0, 1, …) and every value
against its column's type; :class:`ResultsFileError` names the file, line and column.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import re
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

from ikcompare.models.exceptions import ChainFileError

_VECTOR = "tuple[float, ...]"
_SCALARS = ("int", "float", "str", "bool")


class ResultsFileError(ChainFileError):
    """A results file is missing or does not match its row type."""


@cache
def _fields(cls: Any) -> tuple[tuple[str, str], ...]:
    """``(name, type text)`` of each field of row type ``cls``."""
    out = []
    for f in dataclasses.fields(cls):
        typ = str(f.type)
        base = typ.removesuffix(" | None")
        if base not in _SCALARS and typ != _VECTOR:
            raise TypeError(f"{cls.__name__}.{f.name}: unsupported column type {typ}")
        out.append((f.name, typ))
    return tuple(out)


def columns(cls: type, n: int) -> list[str]:
    """The CSV columns of row type ``cls`` for ``n`` joints."""
    out: list[str] = []
    for name, typ in _fields(cls):
        if typ == _VECTOR:
            out.extend(f"{name}_{i + 1}" for i in range(n))
        else:
            out.append(name)
    return out


def _fmt(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def to_csv(rows: Sequence[Any], cls: type, n: int, index: str | None = None) -> str:
    """CSV text of ``rows`` (instances of ``cls``), optionally with an index column first."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(([index] if index else []) + columns(cls, n))
    fields = _fields(cls)
    for i, row in enumerate(rows):
        out = [str(i)] if index else []
        for name, typ in fields:
            value = getattr(row, name)
            if typ == _VECTOR:
                if len(value) != n:
                    raise ValueError(f"{cls.__name__}.{name} has {len(value)} values, not {n}")
                out.extend(_fmt(float(v)) for v in value)
            else:
                out.append(_fmt(value))
        writer.writerow(out)
    return buf.getvalue()


def _parse(typ: str, text: str) -> object:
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


def read_csv(path: Path, cls: Any, index: str | None = None) -> tuple[list[Any], int]:
    """The rows of a CSV file of row type ``cls`` and the number of joints it has."""
    path = Path(path)
    if not path.is_file():
        raise ResultsFileError(f"results file {str(path)!r} does not exist", path=str(path))
    where = str(path)
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise ResultsFileError(f"{where}: empty file (no header)", path=where)
            vec = [name for name, typ in _fields(cls) if typ == _VECTOR]
            n = 0
            if vec:
                pat = re.compile(rf"^{re.escape(vec[0])}_(\d+)$")
                n = sum(1 for h in header if pat.match(h))
            expected = ([index] if index else []) + columns(cls, n)
            if header != expected:
                raise ResultsFileError(
                    f"{where}: columns {header} do not match {cls.__name__} ({expected})",
                    path=where,
                )
            rows = []
            fields = _fields(cls)
            for line, rec in enumerate(reader, start=2):
                if len(rec) != len(header):
                    raise ResultsFileError(
                        f"{where}, line {line}: {len(rec)} fields, expected {len(header)}",
                        path=where,
                    )
                k = 0
                if index:
                    if rec[0] != str(line - 2):
                        raise ResultsFileError(
                            f"{where}, line {line}: {index} = {rec[0]!r}, expected {line - 2}",
                            path=where,
                        )
                    k = 1
                values: dict[str, object] = {}
                for name, typ in fields:
                    try:
                        if typ == _VECTOR:
                            values[name] = tuple(float(v) for v in rec[k : k + n])
                            k += n
                        else:
                            values[name] = _parse(typ, rec[k])
                            k += 1
                    except ValueError:
                        col = header[min(k, len(header) - 1)]
                        raise ResultsFileError(
                            f"{where}, line {line}: column {col!r} = {rec[min(k, len(rec) - 1)]!r} "
                            f"is not {typ}",
                            path=where,
                        ) from None
                rows.append(cls(**values))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ResultsFileError(f"{where}: not a CSV file ({exc})", path=where) from exc
    return rows, n
