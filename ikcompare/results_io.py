"""Results files: CSV with typed columns, written deterministically, read back typed.

Floats are written with ``repr`` (the shortest string that round-trips), booleans
as ``true``/``false``, missing values as an empty field. The same rows give the
same bytes.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ikcompare.exceptions import ChainFileError

Row = dict[str, Any]

BOOL_COLUMNS = {
    "boundary",
    "claimed_success",
    "converged",
    "within_limits",
    "success",
    "false_success",
    "on_legal_family",
    "legal",
}
INT_COLUMNS = {
    "row",
    "target_id",
    "n_branches",
    "iterations",
    "restarts",
    "representatives",
    "step",
}
STR_COLUMNS = {
    "target_set",
    "target_class",
    "legal_branches",
    "guess",
    "guess_branch",
    "solver",
    "status",
    "branch",
    "label",
    "elbow",
    "kind",
}


def _fmt(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value)
    return str(value)


def to_csv(rows: Sequence[Row], columns: Sequence[str] | None = None) -> str:
    """CSV text of ``rows`` (columns: those of the first row unless given)."""
    cols = list(columns) if columns is not None else (list(rows[0]) if rows else [])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for r in rows:
        writer.writerow([_fmt(r.get(c)) for c in cols])
    return buf.getvalue()


def _parse(column: str, text: str) -> object:
    if text == "":
        return None
    if column in BOOL_COLUMNS:
        if text not in ("true", "false"):
            raise ValueError(f"column {column!r}: {text!r} is not true/false")
        return text == "true"
    if column in INT_COLUMNS:
        return int(text)
    if column in STR_COLUMNS:
        return text
    return float(text)


def read_csv(path: Path) -> list[Row]:
    """Rows of a results CSV with typed values; :class:`ChainFileError` if malformed."""
    if not path.is_file():
        raise ChainFileError(f"results file {str(path)!r} does not exist", path=str(path))
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            return [{k: _parse(k, v) for k, v in rec.items()} for rec in reader]
    except (ValueError, csv.Error) as exc:
        raise ChainFileError(
            f"results file {str(path)!r} is malformed: {exc}", path=str(path)
        ) from exc
