"""``ikcompare bench``: the per-solver speed table (a benchmark, never a test).

Per chain, on a seeded set of targets reachable within the limits
(:math:`t = FK(q^*)`, :math:`q^*` uniform in the limits) solved from uniform
random legal starts: closed form per scalar call and vectorised per target,
then each numerical solver's median and p95 wall time per solve [µs], median
iterations and verified success rate. Timings are noisy on a shared machine:
compare rows of one run, not runs of different machines.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ikcompare.compare.verify import verify
from ikcompare.models import Chain, load_chain
from ikcompare.models.tolerances import Tolerances
from ikcompare.provenance import provenance, provenance_lines
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form_vectorized import rr_vectorized
from ikcompare.solvers.solver import make_solver

DEFAULT_CHAINS = ("rr_limited", "rrr")
BENCH_SOLVERS = (
    "dls",
    "dls_box",
    "dls_restarts",
    "qp",
    "qp[backend=daqp]",
    "qp_box",
    "qp_osqp",
    "qp_qpsolvers",
)
#: qpsolvers rebuilds its matrices every call (~0.5 ms per QP): fewer targets for it.
SLOW_FRACTION = 0.2
#: Targets of the vectorised closed-form row.
VECTOR_TARGETS = 1_000_000


def bench_targets(chain: Chain, n: int, seed: int) -> tuple[list[tuple[float, ...]], np.ndarray]:
    """``n`` targets reachable within limits and ``n`` random legal starts."""
    model = chain.build()
    rng = np.random.default_rng(seed)
    lo, hi = chain.lower, chain.upper
    q_star = lo + rng.random((n, chain.n)) * (hi - lo)
    targets = [model.fk(q)[:2] for q in q_star]
    q0 = lo + rng.random((n, chain.n)) * (hi - lo)
    return targets, q0


def _stats(us: list[float]) -> tuple[float, float]:
    return float(np.median(us)), float(np.percentile(us, 95))


def bench_chain(
    chain: Chain,
    n: int,
    seed: int,
    solvers: Sequence[str],
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    vector_targets: int = VECTOR_TARGETS,
) -> list[dict[str, Any]]:
    """Rows of the speed table for one chain (``vector_targets`` for the vectorised row)."""
    tol = tolerances or Tolerances()
    model = chain.build()
    targets, q0s = bench_targets(chain, n, seed)
    rows: list[dict[str, Any]] = []
    # closed form, scalar: all branches, limits, labels (no FK verification)
    times = []
    for t in targets:
        t0 = time.perf_counter_ns()
        closed_form.solve(model, t, verify=False)
        times.append((time.perf_counter_ns() - t0) / 1e3)
    label = "closed_form (family)" if chain.topology == "RRR" else "closed_form"
    med, p95 = _stats(times)
    rows.append({"solver": label, "unit": "us/call", "median": med, "p95": p95, "n": n})
    if chain.topology in ("RR", "RRR"):
        rng = np.random.default_rng(seed)
        m = vector_targets
        reach = chain.reach
        x, y = rng.uniform(-reach, reach, m), rng.uniform(-reach, reach, m)
        phi = rng.uniform(-np.pi, np.pi, m) if chain.topology == "RRR" else None
        per = []
        for _ in range(5):
            t_start = time.perf_counter()
            rr_vectorized(chain, x, y, phi)
            per.append((time.perf_counter() - t_start) / m * 1e9)
        what = "closed_form pose, vectorised" if phi is not None else "closed_form, vectorised"
        rows.append(
            {
                "solver": what,
                "unit": "ns/target",
                "median": float(np.median(per)),
                "p95": float(np.max(per)),
                "n": m,
            }
        )
        if phi is not None:
            times = []
            poses = [model.fk(q) for q in q0s]
            for pose in poses:
                t0 = time.perf_counter_ns()
                closed_form.solve(model, pose, verify=False)
                times.append((time.perf_counter_ns() - t0) / 1e3)
            med, p95 = _stats(times)
            rows.append(
                {"solver": "closed_form pose", "unit": "us/call", "median": med, "p95": p95, "n": n}
            )
    for name in solvers:
        solver = make_solver(model, name, common)
        slow = solver.config.options.__dict__.get("interface") == "qpsolvers"
        k = min(n, max(20, int(n * SLOW_FRACTION))) if slow else n
        times, iters, ok, viol = [], [], 0, 0
        for t, q0 in zip(targets[:k], q0s[:k], strict=True):
            res = solver.solve(t, q0)
            times.append(res.time_s * 1e6)
            iters.append(res.iterations)
            br = closed_form.solve(model, t)
            v = verify(model, br, res, t, q0, tol)
            ok += v.success
            viol += not v.within_limits
        med, p95 = _stats(times)
        rows.append(
            {
                "solver": name,
                "unit": "us/solve",
                "median": med,
                "p95": p95,
                "n": k,
                "iterations": float(np.median(iters)),
                "success": ok / k,
                "violations": viol,
            }
        )
    return rows


def format_rows(chain: Chain, rows: Sequence[dict[str, object]]) -> str:
    """The table of one chain."""
    lines = [
        f"## {chain.describe()}",
        f"{'solver':<30} {'median':>10} {'p95':>10} {'unit':<10} {'iters':>6} "
        f"{'success':>8} {'viol':>5} {'n':>8}",
    ]
    for r in rows:
        it = f"{r['iterations']:.0f}" if "iterations" in r else "-"
        su = f"{100 * float(r['success']):.1f}%" if "success" in r else "-"  # type: ignore[arg-type]
        vi = str(r.get("violations", "-"))
        lines.append(
            f"{r['solver']:<30} {r['median']:>10.2f} {r['p95']:>10.2f} {r['unit']:<10} "
            f"{it:>6} {su:>8} {vi:>5} {r['n']:>8}"
        )
    return "\n".join(lines)


def run_bench(
    chains: Sequence[Chain | str],
    n: int,
    seed: int,
    solvers: Sequence[str] = BENCH_SOLVERS,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
    vector_targets: int = VECTOR_TARGETS,
) -> list[tuple[Chain, list[dict[str, Any]]]]:
    """The benchmark rows of every chain (one process, one run)."""
    out = []
    for item in chains or DEFAULT_CHAINS:
        chain = load_chain(item) if isinstance(item, str) else item
        rows = bench_chain(chain, n, seed, solvers, common, tolerances, vector_targets)
        out.append((chain, rows))
    return out


def format_bench(
    results: Sequence[tuple[Chain, list[dict[str, Any]]]],
    n: int,
    seed: int,
    tolerances: Tolerances,
    argv: list[str],
) -> str:
    """The whole benchmark as text."""
    out = ["# ikcompare bench", *provenance_lines(provenance(argv)), ""]
    out.append(
        f"targets: {n} reachable within limits (FK of uniform legal q, seed {seed}), "
        f"uniform random legal starts; success = verified FK error <= {tolerances.success:g} "
        f"and within limits (<= {tolerances.limit:g})"
    )
    for chain, rows in results:
        out.append("")
        out.append(format_rows(chain, rows))
    return "\n".join(out)


def bench_json(results: Sequence[tuple[Chain, list[dict[str, Any]]]]) -> dict[str, Any]:
    """``bench --json``: per chain, rows ``{solver, mode, targets, us_per_target_p50, success}``."""
    doc: dict[str, Any] = {}
    for chain, rows in results:
        entries = []
        for r in rows:
            per_target = r["median"] / 1e3 if r["unit"] == "ns/target" else r["median"]
            entries.append(
                {
                    "solver": r["solver"],
                    "mode": "batch" if r["unit"] == "ns/target" else "scalar",
                    "targets": r["n"],
                    "us_per_target_p50": per_target,
                    "success": r.get("success"),
                }
            )
        doc[chain.name] = entries
    return doc
