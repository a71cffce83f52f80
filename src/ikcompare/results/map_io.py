"""Dense map data ↔ gzip-compressed CSV: ``success_map``, ``basin_<id>``, ``random_starts``.

Files ``*.csv.gz``, one row per cell, ``iy``-major: ``ix, iy``, the cell's
coordinates (``x, y`` [m] of a success map's target; ``q1_0, q2_0`` of a basin
map's initial guess; ``target_id, start`` of the random starts; ``x, y`` of a
success-probability map's target, a row per (start ``ix``, target cell ``iy``)), the
success map's ``target_class`` and ``legal_branches`` (a probability map's
``target_class``), then one column per solver spec with the cell's outcome (empty where
that solver was not run on the cell).
Floats are written with ``repr``; the gzip header has no time stamp and no file
name, so the same map gives the same bytes. ``pandas.read_csv(path)`` reads it.
"""

from __future__ import annotations

import csv
import gzip
import io
from pathlib import Path

import numpy as np

from ikcompare.results.csv_io import ResultsFileError, float_texts, plain_fields
from ikcompare.results.map_data import MapData

#: Coordinate columns per map kind.
COORDS = {
    "success": ("x", "y"),
    "basin": ("q1_0", "q2_0"),
    "starts": ("target_id", "start"),
    "probability": ("x", "y"),
}
FIXED = {
    "success": ("target_class", "legal_branches"),
    "basin": (),
    "starts": (),
    "probability": ("target_class",),
}


def map_bytes(data: MapData) -> bytes:
    """The compressed CSV of ``data`` (deterministic)."""
    out = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=out, mtime=0, compresslevel=9) as gz:
        gz.write(map_text(data).encode())
    return out.getvalue()


def map_text(data: MapData) -> str:
    """The CSV text of ``data``: the text csv writes, formatted column by column.

    Each column is formatted once (a grid's coordinates repeat, so each distinct one is
    formatted once: :func:`~ikcompare.results.csv_io.float_texts`) and the rows are
    joined directly; where a field would need quoting (or is not a string), csv writes
    the rows instead (:func:`_csv_text`), with the same result.
    """
    fixed = FIXED[data.kind]
    head = io.StringIO()
    csv.writer(head, lineterminator="\n").writerow(_header(data))
    strings = [data.fixed[k] for k in fixed] + [data.outcomes[s] for s in data.outcomes]
    if not all(all(isinstance(t, str) for t in c) and plain_fields(c) for c in strings):
        return _csv_text(data)
    if data.kind == "starts":  # a target id and a start index
        u = list(map(str, data.u.astype(np.int64).tolist()))
        v = list(map(str, data.v.astype(np.int64).tolist()))
    else:
        u, v = (
            float_texts(np.asarray(data.u, np.float64)),
            float_texts(np.asarray(data.v, np.float64)),
        )
    cols = [list(map(str, data.ix.tolist())), list(map(str, data.iy.tolist())), u, v, *strings]
    if not data.ix.size:
        return head.getvalue()
    return head.getvalue() + "\n".join(map(",".join, zip(*cols, strict=True))) + "\n"


def _header(data: MapData) -> list[str]:
    """The map file's columns."""
    return ["ix", "iy", *COORDS[data.kind], *FIXED[data.kind], *data.outcomes]


def _csv_text(data: MapData) -> str:
    """:func:`map_text` written row by row by csv (any field, quoted where it must be)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_header(data))
    cols = [data.fixed[k] for k in FIXED[data.kind]] + [data.outcomes[s] for s in data.outcomes]
    ints = data.kind == "starts"
    for k in range(data.ix.size):
        u, v = float(data.u[k]), float(data.v[k])
        w.writerow(
            [
                int(data.ix[k]),
                int(data.iy[k]),
                int(u) if ints else repr(u),
                int(v) if ints else repr(v),
                *(c[k] for c in cols),
            ]
        )
    return buf.getvalue()


def read_map(path: Path, kind: str) -> MapData:
    """A map file back as :class:`MapData`; :class:`ResultsFileError` if malformed."""
    try:
        text = gzip.decompress(Path(path).read_bytes()).decode()
    except (OSError, EOFError, UnicodeDecodeError) as exc:
        raise ResultsFileError(f"{path}: not a gzip-compressed CSV map ({exc})") from exc
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise ResultsFileError(f"{path}: empty map file")
    head = rows[0]
    lead = ["ix", "iy", *COORDS[kind], *FIXED[kind]]
    if head[: len(lead)] != lead:
        raise ResultsFileError(f"{path}: header {head[: len(lead)]}; expected {lead}")
    solvers = head[len(lead) :]
    body = rows[1:]
    try:
        ix = np.array([int(r[0]) for r in body], dtype=np.int64)
        iy = np.array([int(r[1]) for r in body], dtype=np.int64)
        u = np.array([float(r[2]) for r in body])
        v = np.array([float(r[3]) for r in body])
    except (ValueError, IndexError) as exc:
        raise ResultsFileError(f"{path}: a malformed cell ({exc})") from exc
    if any(len(r) != len(head) for r in body):
        raise ResultsFileError(f"{path}: a row does not have {len(head)} columns")
    fixed = {k: [r[4 + j] for r in body] for j, k in enumerate(FIXED[kind])}
    off = len(lead)
    outcomes = {s: [r[off + j] for r in body] for j, s in enumerate(solvers)}
    return MapData(kind, ix, iy, u, v, fixed, outcomes)
