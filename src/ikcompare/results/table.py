"""Rows of one row type held as columns: what the engine builds and the report reads.

A :class:`Table` holds the rows of a row type of :mod:`ikcompare.results.rows`
(a frozen dataclass) as one array per field, in field order:

* ``int`` → ``int64``, ``float`` → ``float64``, ``bool`` → ``bool``;
* ``str`` and every optional field (``T | None``) → an ``object`` array;
* ``tuple[float, ...]`` (``q``, ``q0``) → an (N, n) ``float64`` array, n the joints.

The row type stays the one definition of a file's columns; the table is how a
million rows are made, written, read and summarised without a Python object per
row (:mod:`ikcompare.results.csv_io`). :meth:`Table.row` gives one typed row back.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Generic, TypeVar

import numpy as np

R = TypeVar("R")

VECTOR = "tuple[float, ...]"
SCALARS = ("int", "float", "str", "bool")
_DTYPES = {"int": np.int64, "float": np.float64, "bool": np.bool_}


_FIELDS: dict[type, tuple[tuple[str, str], ...]] = {}


def fields(cls: type) -> tuple[tuple[str, str], ...]:
    """``(name, type text)`` of each field of row type ``cls`` (checked once)."""
    known = _FIELDS.get(cls)
    if known is not None:
        return known
    out = []
    for f in dataclasses.fields(cls):
        typ = str(f.type)
        base = typ.removesuffix(" | None")
        if base not in SCALARS and typ != VECTOR:
            raise TypeError(f"{cls.__name__}.{f.name}: unsupported column type {typ}")
        out.append((f.name, typ))
    _FIELDS[cls] = tuple(out)
    return _FIELDS[cls]


def column_array(typ: str, values: Sequence[Any]) -> np.ndarray:
    """One column's values as the array a :class:`Table` holds for type text ``typ``."""
    dtype = _DTYPES.get(typ)
    if dtype is None:  # str, optional, or a vector handled by the caller
        # equal strings made one object: a column repeats a few labels, and a string per
        # row costs about 58 bytes (a status column of 1.24 M rows: 72 MB, and its pickle)
        seen: dict[str, str] = {}
        arr = np.empty(len(values), dtype=object)
        arr[:] = [seen.setdefault(v, v) if isinstance(v, str) else v for v in values]
        return arr
    return np.asarray(values, dtype=dtype)


@dataclasses.dataclass(frozen=True)
class Table(Generic[R]):
    """Rows of row type ``cls`` as columns (see the module).

    Attributes:
        cls: The row type (a frozen dataclass of :mod:`ikcompare.results.rows`).
        n: Joints: the width of every vector column.
        columns: One array per field, in field order.
    """

    cls: type[R]
    n: int
    columns: dict[str, np.ndarray]

    def __post_init__(self) -> None:
        """Check that every field has a column and that all columns have one length."""
        names = [name for name, _ in fields(self.cls)]
        if list(self.columns) != names:
            raise ValueError(f"{self.cls.__name__} table: columns {list(self.columns)} != {names}")
        lengths = {len(c) for c in self.columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"{self.cls.__name__} table: columns of lengths {sorted(lengths)}")

    def __len__(self) -> int:
        """Number of rows."""
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        """The column ``name``."""
        return self.columns[name]

    @classmethod
    def empty(cls, row_type: type[R], n: int) -> Table[R]:
        """A table of no rows."""
        cols = {
            name: np.empty((0, n)) if typ == VECTOR else column_array(typ, [])
            for name, typ in fields(row_type)
        }
        return cls(row_type, n, cols)

    @classmethod
    def from_rows(cls, row_type: type[R], rows: Sequence[R], n: int) -> Table[R]:
        """The table of ``rows`` (instances of ``row_type``)."""
        cols: dict[str, np.ndarray] = {}
        for name, typ in fields(row_type):
            values = [getattr(r, name) for r in rows]
            if typ == VECTOR:
                if any(len(v) != n for v in values):
                    raise ValueError(f"{row_type.__name__}.{name}: a row has not {n} values")
                cols[name] = np.array(values, dtype=np.float64).reshape(len(rows), n)
            else:
                cols[name] = column_array(typ, values)
        return cls(row_type, n, cols)

    @classmethod
    def concat(cls, row_type: type[R], parts: Sequence[Table[R]], n: int) -> Table[R]:
        """The rows of ``parts``, one after the other."""
        if not parts:
            return cls.empty(row_type, n)
        cols = {
            name: np.concatenate([p.columns[name] for p in parts]) for name, _ in fields(row_type)
        }
        return cls(row_type, n, cols)

    @classmethod
    def drain(
        cls,
        row_type: type[R],
        parts: Sequence[Table[R]],
        n: int,
        after_column: Callable[[], None] = lambda: None,
    ) -> Table[R]:
        """:meth:`concat`, emptying ``parts`` column by column (the parts are used up).

        Each part's column is let go once it is copied, and ``after_column()`` runs after
        each column (to hand the freed memory back), so a large gather holds the whole
        table and one column of the parts, not the table twice.
        """
        if not parts:
            return cls.empty(row_type, n)
        cols = {}
        for name, _ in fields(row_type):
            cols[name] = np.concatenate([p.columns.pop(name) for p in parts])
            after_column()
        return cls(row_type, n, cols)

    def take(self, index: np.ndarray) -> Table[R]:
        """The rows selected by ``index`` (a boolean mask or row numbers), in order."""
        return Table(self.cls, self.n, {k: v[index] for k, v in self.columns.items()})

    def row(self, i: int) -> R:
        """Row ``i`` as its typed row."""
        values: dict[str, Any] = {}
        for name, typ in fields(self.cls):
            v = self.columns[name][i]
            if typ == VECTOR:
                values[name] = tuple(float(x) for x in v)
            elif v is None:
                values[name] = None
            else:
                values[name] = v.item() if isinstance(v, np.generic) else v
        return self.cls(**values)

    def rows(self) -> Iterator[R]:
        """Every row as its typed row (for small tables and tests)."""
        for i in range(len(self)):
            yield self.row(i)
