"""``ikcompare bench``: time per target of every solver, batched and per target (a benchmark).

It is the project's speed record: per solver its **latency** (one ``solve`` call, p50
and p95, the solvers interleaved target by target, as the reports define it), its
**throughput** (time per target in its fastest mode) and its latency's ratio to
``peer:rtb_ik_LM``'s when that peer is installed: roboticstoolbox's C++ ``ik_LM``, its
library call alone, timed inside the adapter on the same targets and starts in the same
interleaved pass (:func:`speed_record`); its whole call through ikcompare's adapter is
given beside it.

Per chain, on seeded targets reachable within the limits (:math:`t = FK(q^*)`,
:math:`q^*` uniform in the limits) from uniform random legal starts:

* ``batch`` rows: one call of the batched engine (or of a vectorised closed
  form) on all N targets; the time per target is the call's wall time over N,
  the median of :data:`REPEATS` calls when N ≤ :data:`REPEAT_MAX`;
* ``scalar`` rows: one call per target on the first K targets (``--scalar-targets``),
  each timed, the solvers taking turns (:func:`latency_pass`); the median and p95.

Success = verified by Pinocchio FK (error ≤ the success tolerance) and the
limits, for every row; a batch row also gives its success on the K targets of
the scalar rows, to compare the two paths on the same work. Every figure of one
invocation comes from one process and one run: compare rows of one run, never
runs of different machines (shared machines are noisy).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ikcompare.compare.clock import charged, on_cpu
from ikcompare.compare.verify import verify_many
from ikcompare.models import Chain, ChainModel, load_chain
from ikcompare.models.exceptions import ChainError
from ikcompare.models.tolerances import Tolerances
from ikcompare.provenance import provenance, provenance_lines
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.vectorized import rr_vectorized
from ikcompare.solvers.config.presets import PRESETS
from ikcompare.solvers.core.result import LIBRARY_CALL_S, call_time_s
from ikcompare.solvers.qp.registry import DIRECT_BACKENDS, EXACT
from ikcompare.solvers.solver import make_solver

DEFAULT_CHAINS = ("rr_limited", "rrr")
#: The default solvers, from the registries (a new preset or direct backend is benchmarked
#: without a list to edit): every preset, ``dls`` with Pinocchio's FK and Jacobian in its
#: loop (per target only), and ``qp`` on every direct backend; the installed peer libraries
#: are appended by :func:`bench_solvers`.
BENCH_SOLVERS = (
    *PRESETS,
    "dls[kinematics=pinocchio]",
    *(f"qp[backend={b}]" for b in DIRECT_BACKENDS if b != EXACT),
)
#: A per-target solver slower than SLOW_US per solve (median of its first PROBE solves)
#: runs on SLOW_FRACTION of the scalar targets (qpsolvers rebuilds its matrices on every
#: call, SciPy and the peers cost milliseconds per solve).
SLOW_FRACTION = 0.2
SLOW_US = 500.0
PROBE = 20
#: Batched calls repeated (median taken) up to this many targets.
REPEAT_MAX = 20_000
REPEATS = 3
#: Targets of the grid family row (about 3 ms each).
GRID_TARGETS = 100
#: Largest N, and K.
MAX_TARGETS = 1_000_000
MAX_SCALAR_TARGETS = 100_000

Row = dict[str, Any]


def bench_targets(
    chain: Chain, n: int, seed: int, pose: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` targets reachable within limits and ``n`` random legal starts, (n, ·).

    The targets are (x, y) [m], or (x, y, φ) [m, m, rad] when ``pose`` (the FK of
    the same q*: the pose targets' positions are the position targets).
    """
    model = chain.build()
    rng = np.random.default_rng(seed)
    lo, hi = chain.lower, chain.upper
    q_star = lo + rng.random((n, chain.n)) * (hi - lo)
    targets = model.fk_many(q_star)[:, : 3 if pose else 2]
    q0 = lo + rng.random((n, chain.n)) * (hi - lo)
    return targets, q0


def _timed_batch(fn: Any, n: int) -> float:
    """Median time per target [µs] of ``fn()`` over n targets, the reports' throughput clock.

    Each call is charged its wall time, at most its CPU time (:func:`charged`), as
    ``timings.csv``.
    """
    times = []
    for _ in range(REPEATS if n <= REPEAT_MAX else 1):
        start = time.perf_counter()
        _, cpu = on_cpu(fn)
        times.append(charged(time.perf_counter() - start, cpu) / max(1, n) * 1e6)
    return float(np.median(times))


def _scalar_us(fn: Any, items: Sequence[Any]) -> list[float]:
    out = []
    for item in items:
        start = time.perf_counter_ns()
        fn(item)
        out.append((time.perf_counter_ns() - start) / 1e3)
    return out


def _row(solver: str, mode: str, n: int, us: float, success: float | None, **extra: Any) -> Row:
    return {
        "solver": solver,
        "mode": mode,
        "targets": n,
        "us_per_target_p50": us,
        "success": success,
        **extra,
    }


class ClosedFormCall:
    """The closed form as a turn of :func:`latency_pass`: one unverified ``solve`` call.

    Attributes:
        spec: Its row's name (:func:`closed_form_name`).
    """

    def __init__(self, model: ChainModel, spec: str) -> None:
        """The closed form of ``model``'s chain, named ``spec``."""
        self.model, self.spec = model, spec
        #: No library call of its own to charge (:func:`call_time_s`): the whole call counts.
        self.extras: dict[str, Any] = {}

    def solve(self, target: Any, q0: Any) -> ClosedFormCall:
        """All exact solutions of ``target`` (``q0`` unused); itself as the result."""
        closed_form.solve(self.model, target, verify=False)
        return self


def closed_form_name(chain: Chain, pose: bool) -> str:
    """The closed form's row name on ``chain``: the family, the pose or the position form."""
    if chain.topology == "RRR" and not pose:
        return "closed_form (family)"
    return "closed_form pose" if pose else "closed_form"


def closed_form_rows(
    chain: Chain,
    model: ChainModel,
    targets: np.ndarray,
    k: int,
    grid_targets: int,
    us: Sequence[float],
) -> list[Row]:
    """The closed form's rows: per call, and vectorised where it exists (RR, RRR).

    ``us``: its per-call times [µs], its turns in :func:`latency_pass`.
    """
    rows: list[Row] = []
    n = targets.shape[0]
    pose = targets.shape[1] == 3
    family = chain.topology == "RRR" and not pose
    name = closed_form_name(chain, pose)
    small = [tuple(t) for t in targets[:k].tolist()]
    rows.append(_row(name, "scalar", len(us), float(np.median(us)), None, p95=_p95(us)))
    if pose:
        x, y, phi = targets.T
        us_b = _timed_batch(lambda: rr_vectorized(chain, x, y, phi), n)
        rows.append(_row(name, "batch", n, us_b, None))
        return rows
    if chain.topology == "RR":
        us_b = _timed_batch(lambda: rr_vectorized(chain, targets[:, 0], targets[:, 1]), n)
        rows.append(_row(name, "batch", n, us_b, None))
    if family:
        from ikcompare.solvers.closed_form.family import family_intervals
        from ikcompare.solvers.closed_form.family_grid import grid_intervals

        us_b = _timed_batch(lambda: family_intervals(chain, targets[:, 0], targets[:, 1]), n)
        rows.append(_row(name, "batch", n, us_b, None))
        one = [(np.array([t[0]]), np.array([t[1]])) for t in small]
        us = _scalar_us(lambda t: family_intervals(chain, *t), one)
        rows.append(
            _row("closed_form (family, vectorised)", "scalar", k,
                 float(np.median(us)), None, p95=_p95(us))
        )  # fmt: skip
        g = min(n, grid_targets)
        us = _scalar_us(lambda t: grid_intervals(chain, t[0], t[1]), small[:g] or [])
        if us:
            rows.append(
                _row(
                    "closed_form (family, grid reference)", "scalar", g, float(np.median(us)), None
                )
            )
        rng = np.random.default_rng(1)
        phi = rng.uniform(-math.pi, math.pi, n)
        us_b = _timed_batch(lambda: rr_vectorized(chain, targets[:, 0], targets[:, 1], phi), n)
        rows.append(_row("closed_form pose", "batch", n, us_b, None))
    return rows


def _p95(us: Sequence[float]) -> float:
    return float(np.percentile(us, 95)) if len(us) else math.nan


def latency_pass(
    solvers: Sequence[Any], targets: np.ndarray, q0: np.ndarray, k: int
) -> list[tuple[list[Any], list[float], list[float]]]:
    """Per solver, its results, latencies and whole-call times [µs] on the first targets.

    The reports' latency (DEFINITIONS.md): one ``solve`` call timed call by call, the
    solvers taking turns target by target (their order rotates), so a slow phase of a
    shared machine falls on all of them alike; a peer whose adapter times its library's
    own call is charged that call (:func:`call_time_s`), and the whole call through the
    adapter is kept beside it. A solver slower than :data:`SLOW_US` (median of its first
    :data:`PROBE` calls) stops at :data:`SLOW_FRACTION` of ``k``.
    """
    out: list[tuple[list[Any], list[float], list[float]]] = [([], [], []) for _ in solvers]
    stop = [k] * len(solvers)
    for i in range(k):
        if i == min(k, PROBE):
            for j, (_, us, _) in enumerate(out):
                if us and float(np.median(us)) > SLOW_US:
                    stop[j] = min(k, max(PROBE, int(k * SLOW_FRACTION)))
        for turn in range(len(solvers)):
            j = (i + turn) % len(solvers)
            if i >= stop[j]:
                continue
            start = time.perf_counter_ns()
            res = solvers[j].solve(targets[i], q0[i])
            wall = (time.perf_counter_ns() - start) / 1e9
            out[j][0].append(res)
            out[j][1].append(call_time_s(res.extras, wall) * 1e6)
            out[j][2].append(wall * 1e6)
    return out


def solver_rows(
    model: ChainModel,
    solver: Any,
    results: list[Any],
    us: list[float],
    targets: np.ndarray,
    q0: np.ndarray,
    tol: Tolerances,
    wall_us: Sequence[float] = (),
) -> list[Row]:
    """A solver's rows: batched on all targets (where it can), and its latency pass.

    ``us``: its latencies; ``wall_us``: the whole calls' wall times (they differ for a peer
    charged its library's own call, whose scalar row then gives ``adapter_call_us_p50``).
    """
    rows: list[Row] = []
    spec = solver.spec
    n, kk = targets.shape[0], len(results)
    small_t = targets[:kk]
    q = np.array([r.q for r in results]).reshape(kk, -1)
    conv, within = verify_many(model, q, small_t, tol)
    ok = conv & within
    scalar = _row(
        spec,
        "scalar",
        kk,
        float(np.median(us)) if us else math.nan,
        float(ok.mean()) if kk else None,
        p95=_p95(us),
        iterations=float(np.median([r.iterations for r in results])) if kk else None,
        violations=int((~within).sum()),
    )
    if kk and any(LIBRARY_CALL_S in r.extras for r in results):
        scalar[ADAPTER_KEY] = float(np.median(wall_us))
    paths = {r.extras.get("path") for r in results}
    if paths and None not in paths:  # ikcompare's own solvers: which loop ran the calls
        scalar[PATH_KEY] = paths.pop() if len(paths) == 1 else "mixed"
    if not solver.batch_reason:
        holder: list[Any] = []

        def call() -> None:
            holder[:] = [solver.solve_batch(targets, q0, mode="batch")]

        us_b = _timed_batch(call, n)
        res = holder[0]
        conv_b, within_b = verify_many(model, res.q, targets, tol)
        ok_b = conv_b & within_b
        rows.append(
            _row(
                spec,
                "batch",
                n,
                us_b,
                float(ok_b.mean()),
                success_on_scalar_targets=float(ok_b[:kk].mean()) if kk else None,
                iterations=float(np.median(res.iterations)),
                violations=int((~within_b).sum()),
            )
        )
    rows.append(scalar)
    return rows


#: The peer every solver's latency is compared with (when it is installed and run).
REFERENCE_PEER = "peer:rtb_ik_LM"
#: The closed form's rows that get a speed record (its latency is one ``closed_form.solve``
#: call with a built model, unverified): the pose or position closed form, or the RRR family.
CLOSED_FORMS = ("closed_form", "closed_form pose", "closed_form (family)")


def speed_record(rows: Sequence[Row]) -> list[Row]:
    """Per solver: latency (p50, p95 of one call), throughput, ratio to the reference.

    Throughput: the batch row's time per target where the solver batches, else its
    latency p50 (a per-target solver's fastest mode is one call per target).

    The reference is :data:`REFERENCE_PEER`'s latency, which is its library call alone:
    ``ETS.ik_LM`` timed inside the adapter (``LIBRARY_CALL_S``), without the adapter's
    input checks, conversions and seeding, in the same interleaved pass. A solver's ratio
    is its whole ``solve`` call over that call: no Python of ikcompare's around the
    library can flatter it.

    The closed form (:data:`CLOSED_FORMS`: its per-call row, and its vectorised row as
    throughput) has a record too, with no success: the exact answer's cost beside the
    numerical solves', its calls taking their turns in the same pass (:class:`ClosedFormCall`).
    """
    timed = [r for r in rows if r["success"] is not None or r["solver"] in CLOSED_FORMS]
    scalar = {r["solver"]: r for r in timed if r["mode"] == "scalar"}
    batch = {r["solver"]: r for r in timed if r["mode"] == "batch"}
    ref_row = scalar.get(REFERENCE_PEER)
    ref = float(ref_row["us_per_target_p50"]) if ref_row is not None else None
    out = []
    for name, r in scalar.items():
        b = batch.get(name)
        lat = float(r["us_per_target_p50"])
        out.append(
            {
                "solver": name,
                "latency_us_p50": lat,
                "latency_us_p95": float(r["p95"]),
                "latency_targets": int(r["targets"]),
                "throughput_us": float(b["us_per_target_p50"]) if b else lat,
                "throughput_mode": "batch" if b else "scalar",
                "success": r["success"],
                "latency_ratio_to_reference": lat / ref if ref is not None else None,
                "reference_us_p50": ref,
            }
        )
    return out


def bench_solvers() -> tuple[str, ...]:
    """The default solvers: :data:`BENCH_SOLVERS` and every installed peer library."""
    from ikcompare.solvers.peers.registry import installed_peers

    return (*BENCH_SOLVERS, *installed_peers()[0])


def bench_chain(
    chain: Chain,
    n: int,
    seed: int,
    solvers: Sequence[str],
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    scalar_targets: int = 1000,
    grid_targets: int = GRID_TARGETS,
    pose: bool = False,
) -> list[Row]:
    """Rows of one chain: the closed form, then every solver that takes the targets.

    With ``pose`` the targets are (x, y, φ) (an RRR chain; else :class:`ChainError`), and
    a solver that takes positions only (IKPy) is left out, as in the reports.
    """
    tol = tolerances or Tolerances()
    if pose and chain.topology != "RRR":
        raise ChainError(
            f"--pose: chain {chain.name!r} is {chain.topology}; pose targets (x, y, phi) "
            "need an RRR chain",
            value=chain.name,
        )
    model = chain.build()
    targets, q0 = bench_targets(chain, n, seed, pose)
    k = min(n, scalar_targets)
    built = [make_solver(model, spec, common) for spec in solvers]
    built = [s for s in built if targets.shape[1] in s.target_sizes]
    exact = ClosedFormCall(model, closed_form_name(chain, pose))
    for solver in (exact, *built):  # warm-up: lazy imports and set-up are not a solve's cost
        solver.solve(targets[0], q0[0])
    timed = latency_pass([exact, *built], targets, q0, k)
    rows = closed_form_rows(chain, model, targets, k, grid_targets, timed[0][1])
    for solver, (results, us, wall_us) in zip(built, timed[1:], strict=True):
        rows.extend(solver_rows(model, solver, results, us, targets, q0, tol, wall_us))
    return rows


def run_bench(
    chains: Sequence[Chain | str],
    n: int,
    seed: int,
    solvers: Sequence[str] = BENCH_SOLVERS,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    scalar_targets: int = 1000,
    grid_targets: int = GRID_TARGETS,
    pose: bool = False,
) -> list[tuple[Chain, list[Row]]]:
    """The benchmark rows of every chain (one process, one run); pose targets if ``pose``."""
    out = []
    for item in chains or DEFAULT_CHAINS:
        chain = load_chain(item) if isinstance(item, str) else item
        rows = bench_chain(
            chain, n, seed, solvers, common, tolerances, scalar_targets, grid_targets, pose
        )
        for r in rows:
            r["task_space"] = "pose" if pose else "position"
        out.append((chain, rows))
    return out


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def format_rows(chain: Chain, rows: Sequence[Row]) -> str:
    """The table of one chain, with each batch row's speed-up over its scalar row."""
    scalar = {r["solver"]: r for r in rows if r["mode"] == "scalar"}
    lines = [
        f"## {chain.describe()}",
        f"{'solver':<38} {'mode':<6} {'targets':>8} {'us/target':>10} {'p95':>9} "
        f"{'speed-up':>8} {'success':>8} {'on K':>7} {'iters':>5} {'viol':>5}",
    ]
    for r in rows:
        s = scalar.get(r["solver"])
        up = (
            f"{s['us_per_target_p50'] / r['us_per_target_p50']:.0f}x"
            if r["mode"] == "batch" and s and r["us_per_target_p50"] > 0
            else "-"
        )
        succ = r["success"]
        lines.append(
            f"{r['solver']:<38} {r['mode']:<6} {r['targets']:>8} "
            f"{_fmt(r['us_per_target_p50'], '.2f'):>10} {_fmt(r.get('p95'), '.1f'):>9} {up:>8} "
            f"{_fmt(None if succ is None else 100 * succ, '.2f'):>7}% "
            f"{_fmt(_pct(r.get('success_on_scalar_targets')), '.2f'):>6}% "
            f"{_fmt(r.get('iterations'), '.0f'):>5} {_fmt(r.get('violations'), 'd'):>5}"
        )
    return "\n".join(lines)


def _pct(v: float | None) -> float | None:
    return None if v is None else 100 * v


def format_bench(
    results: Sequence[tuple[Chain, list[Row]]],
    n: int,
    seed: int,
    tolerances: Tolerances,
    argv: list[str],
    scalar_targets: int = 1000,
) -> str:
    """The whole benchmark as text."""
    out = ["# ikcompare bench", *provenance_lines(provenance(argv)), ""]
    pose = any(r.get("task_space") == "pose" for _, rows in results for r in rows)
    out.append(
        f"targets: {n} {'poses (x, y, phi)' if pose else 'positions (x, y)'} "
        f"reachable within limits (FK of uniform legal q, seed {seed}), uniform "
        f"random legal starts; batch rows solve all {n} in one call (time per target = call "
        f"time / {n}), scalar rows solve the first {min(n, scalar_targets)} one by one "
        f"(median and p95 per call); 'on K': a batch row's success on the scalar rows' targets; "
        f"success = verified FK error <= {tolerances.success:g} and within limits "
        f"(<= {tolerances.limit:g})"
    )
    for chain, rows in results:
        out.append("")
        out.append(format_rows(chain, rows))
        out.append("")
        out.append(format_record(rows))
    return "\n".join(out)


def format_record(rows: Sequence[Row]) -> str:
    """The speed record of one chain: latency, throughput and the ratio to the reference."""
    record = speed_record(rows)
    ref = record[0]["reference_us_p50"] if record else None
    adapter = next(
        (r.get(ADAPTER_KEY) for r in rows
         if r["solver"] == REFERENCE_PEER and r["mode"] == "scalar"),
        None,
    )  # fmt: skip
    via = f"; its whole call through ikcompare's adapter {adapter:.2f} us" if adapter else ""
    lines = [
        f"speed record: latency = one solve call (a peer's library call alone where its "
        f"adapter times it), solvers interleaved target by target; throughput = time per "
        f"target in the fastest mode; x ref = latency / {REFERENCE_PEER}'s, its ETS.ik_LM call "
        f"timed inside the adapter"
        + (f": {ref:.2f} us p50{via}" if ref is not None else " (not run)"),
        f"{'solver':<38} {'latency p50':>11} {'p95':>9} {'throughput':>10} {'mode':<6} "
        f"{'x ref':>6} {'success':>8}  path",
    ]
    paths = {r["solver"]: r.get(PATH_KEY) for r in rows if r["mode"] == "scalar"}
    for r in record:
        ratio = r["latency_ratio_to_reference"]
        lines.append(
            f"{r['solver']:<38} {r['latency_us_p50']:>11.2f} {r['latency_us_p95']:>9.1f} "
            f"{r['throughput_us']:>10.2f} {r['throughput_mode']:<6} "
            f"{_fmt(ratio, '.2f'):>6} {_fmt(_pct(r['success']), '.2f'):>7}%  "
            f"{paths.get(r['solver']) or '-'}"
        )
    return "\n".join(lines)


#: The keys of every ``bench --json`` row (docs/JSON.md).
JSON_KEYS = ("solver", "mode", "targets", "us_per_target_p50", "success", "task_space")


#: A peer's whole call through ikcompare's adapter [µs], p50, on its scalar row when its
#: latency is its library's own call.
ADAPTER_KEY = "adapter_call_us_p50"
#: Which loop ran an ikcompare solver's calls, on its scalar row: ``kernel``, ``general``
#: (``IKResult.extras["path"]``), or ``mixed``.
PATH_KEY = "path"
#: The speed record's keys on every ``bench --json`` row (null on the closed form's reference
#: rows: its vectorised family on one target, and its grid method).
RECORD_KEYS = (
    "latency_us_p50",
    "latency_us_p95",
    "latency_targets",
    "throughput_us",
    "throughput_mode",
    "latency_ratio_to_reference",
    "reference_us_p50",
)


def bench_json(results: Sequence[tuple[Chain, list[Row]]]) -> dict[str, Any]:
    """``bench --json``: per chain, its rows, each with its solver's speed record.

    Row keys: :data:`JSON_KEYS`, then :data:`RECORD_KEYS` (:func:`speed_record`); on
    the scalar row of a peer charged its library's own call, ``adapter_call_us_p50``, and
    on an ikcompare solver's scalar row, :data:`PATH_KEY`.
    """
    doc: dict[str, Any] = {}
    for chain, rows in results:
        record = {r["solver"]: r for r in speed_record(rows)}
        doc[chain.name] = [
            {
                **{k: r[k] for k in JSON_KEYS},
                **{k: record.get(r["solver"], {}).get(k) for k in RECORD_KEYS},
                **({ADAPTER_KEY: r[ADAPTER_KEY]} if ADAPTER_KEY in r else {}),
                **({PATH_KEY: r[PATH_KEY]} if PATH_KEY in r else {}),
            }
            for r in rows
        ]
    return doc
