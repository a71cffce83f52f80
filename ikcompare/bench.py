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

import numpy as np

from ikcompare.models import Chain, load_chain
from ikcompare.provenance import provenance, provenance_lines
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form_vectorized import rr_vectorized
from ikcompare.solvers.ik_options import IKOptions
from ikcompare.solvers.qp_fast import OsqpContext
from ikcompare.solvers.registry import run_solver
from ikcompare.verify import verify

DEFAULT_CHAINS = ("rr_limited", "rrr")
BENCH_SOLVERS = ("dls", "dls_box", "dls_restarts", "qp", "qp_box", "qp_osqp", "qp_qpsolvers")
#: qpsolvers rebuilds its matrices every call (~0.5 ms per QP): fewer targets for it.
SLOW = {"qp_qpsolvers": 0.2}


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


def bench_chain(chain: Chain, n: int, seed: int, options: IKOptions) -> list[dict[str, object]]:
    """Rows of the speed table for one chain."""
    model = chain.build()
    targets, q0s = bench_targets(chain, n, seed)
    rows: list[dict[str, object]] = []
    # closed form, scalar: all branches, limits, labels (no FK verification)
    times = []
    for t in targets:
        t0 = time.perf_counter_ns()
        closed_form.solve(chain, t, verify=False)
        times.append((time.perf_counter_ns() - t0) / 1e3)
    label = "closed_form (family)" if chain.topology == "RRR" else "closed_form"
    med, p95 = _stats(times)
    rows.append({"solver": label, "unit": "us/call", "median": med, "p95": p95, "n": n})
    if chain.topology in ("RR", "RRR"):
        rng = np.random.default_rng(seed)
        m = 1_000_000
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
                closed_form.solve(chain, pose, verify=False)
                times.append((time.perf_counter_ns() - t0) / 1e3)
            med, p95 = _stats(times)
            rows.append(
                {"solver": "closed_form pose", "unit": "us/call", "median": med, "p95": p95, "n": n}
            )
    for name in BENCH_SOLVERS:
        k = max(20, int(n * SLOW.get(name, 1.0)))
        ctx = OsqpContext()
        times, iters, ok, viol = [], [], 0, 0
        for t, q0 in zip(targets[:k], q0s[:k], strict=True):
            res = run_solver(name, model, t, q0, options, context=ctx)
            times.append(res.time_s * 1e6)
            iters.append(res.iterations)
            br = closed_form.solve(chain, t, model=model)
            v = verify(model, br, res, t, q0)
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
    chains: Sequence[Chain | str], n: int, seed: int, options: IKOptions, argv: list[str]
) -> str:
    """The whole benchmark as text."""
    out = ["# ikcompare bench", *provenance_lines(provenance(argv)), ""]
    out.append(
        f"targets: {n} reachable within limits (FK of uniform legal q, seed {seed}), "
        "uniform random legal starts; success = verified FK error <= 1e-6 and within limits"
    )
    for item in chains or DEFAULT_CHAINS:
        chain = load_chain(item) if isinstance(item, str) else item
        out.append("")
        out.append(format_rows(chain, bench_chain(chain, n, seed, options)))
    return "\n".join(out)
