"""Latency: what one call of ``solve`` costs, timed call by call, the same way for every solver.

The *latency sample* is the first :data:`LATENCY_TARGETS` targets of the run with all
their start kinds (the first rows of ``results.csv.gz``). After every other task of the run
has finished, in the main process alone, each item of the sample is solved by every
solver once more, one ``solve(target, q0)`` call each, timed with
:func:`time.perf_counter` (a peer whose adapter times its library's own call is charged
that call: :func:`~ikcompare.solvers.core.result.call_time_s`); the solvers take
turns item by item (their order rotates), so a slow phase of a shared machine falls on
all of them alike. The call gives the result already in ``results.csv.gz`` (batched and
per-target paths agree bit for bit), so only the time is kept: ``latency.csv``, one row
per sampled ``results.csv.gz`` row. A sample solver (:class:`~ikcompare.compare.plan.RunSpec`
``sampled``) takes its turns on the items it ran.

*Throughput* (``timings.csv``) is the other figure: the time per target when the solver
solves the whole target set in its fastest mode (a batched call's time divided by its
targets, or one solve timed on its own for a solver that runs per target).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping, Sequence

import numpy as np

from ikcompare.compare.plan import Chunk, RunSpec
from ikcompare.compare.worker import chunk_items, chunk_model, sample_chunk
from ikcompare.interrupt import checkpoint
from ikcompare.models.arrays import FloatArray
from ikcompare.solvers.closed_form.solutions import Solutions
from ikcompare.solvers.core.result import call_time_s

#: Targets of the latency sample (all their start kinds).
LATENCY_TARGETS = 50


def sample_chunks(chunks: Sequence[Chunk], exact: Mapping[int, Solutions]) -> list[Chunk]:
    """The first chunks, as many as hold the sample's targets, solved from ``exact``.

    ``exact``: the run's exact solutions, where the plan's examples are solved already.
    """
    out: list[Chunk] = []
    held = 0
    for chunk in chunks:
        if held >= LATENCY_TARGETS:
            break
        out.append(dataclasses.replace(chunk, solutions=tuple(exact[t.id] for t in chunk.targets)))
        held += len(chunk.targets)
    return out


def latency_sample(
    spec: RunSpec, chunks: Sequence[Chunk], n_main: int
) -> tuple[np.ndarray, FloatArray]:
    """``(results.csv.gz row numbers, latency [µs])`` of the sample (see the module).

    ``n_main``: the rows of the solvers run on every target; the sample solvers' rows
    follow them (item ``k`` of the sample, sample solver ``j``: row ``n_main + k · J + j``),
    and they take their turns with the others on the items of the sample.
    """
    model = chunk_model(spec)
    solvers = [spec.solver(model, s) for s in spec.solvers]
    extra = [spec.solver(model, s) for s in spec.sampled]
    n_s, n_x = len(solvers), len(extra)
    n_sample = len(chunk_items(spec, sample_chunk(spec, chunks[0]))) if chunks and n_x else 0
    rows: list[int] = []
    times: list[float] = []
    first = 0  # the results row of the chunk's first item
    left = LATENCY_TARGETS
    for chunk in chunks:
        if left <= 0 or not n_s + n_x:
            break
        items = chunk_items(spec, chunk)
        ids = {t.id for t in chunk.targets[:left]}
        left -= len(chunk.targets)
        for k, (target, _, _, q0) in enumerate(items):
            if target.id not in ids:
                continue
            checkpoint()
            turns = [(solvers[s], first + k * n_s + s) for s in range(n_s)]
            if first == 0 and k < n_sample:
                turns += [(extra[j], n_main + k * n_x + j) for j in range(n_x)]
            for turn in range(len(turns)):
                solver, row = turns[(k + turn) % len(turns)]  # the order rotates item by item
                start = time.perf_counter()
                res = solver.solve(target.values, q0)
                times.append(call_time_s(res.extras, time.perf_counter() - start) * 1e6)
                rows.append(row)
        first += len(items) * n_s
    order = np.argsort(np.array(rows, dtype=np.int64), kind="stable")
    return np.array(rows, dtype=np.int64)[order], np.array(times)[order]
