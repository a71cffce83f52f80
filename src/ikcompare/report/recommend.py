"""The "Recommendation" of a report: which solver to use on this chain, for three jobs.

Only *candidates* are recommended (:mod:`~ikcompare.report.findings`: no baseline, no
sample solver, no false success, no run outside the limits). Success is on feasible
targets; latency is one ``solve`` call (p50, ``latency.csv``; the throughput's shifted
geometric mean for a report without it); throughput is the time per target in the solver's
fastest mode (shifted geometric mean of ``timings.csv``).

* **One start:** the one-start candidate with the highest success; equal success (the
  tie rule of the Findings): the lower latency. The candidates tied with it on success
  whose latency is equal within the 95 % intervals of the p50s (the Findings' rule) are
  named beside it, as good for this job; the runner-up is the next one after them.
* **With restarts allowed:** the same over every candidate, restarts or not.
* **Throughput:** among the candidates within :data:`~ikcompare.report.findings.MARGIN`
  of the best success, the one with the lowest throughput time. Those within
  :data:`TIME_TIE` of it are as fast and named beside it; the runner-up is the
  next one after them.

Each names its runner-up (the next by the same order) and the margin to it, in success
points and in time.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ikcompare.report.document import pct, printed_gap
from ikcompare.report.findings import MARGIN, Candidates, tied

#: Two times that have no interval (throughputs, a path report's latencies per step) are
#: equal when the larger is at most this factor above the smaller. Between five runs of
#: the default set, the throughput ratio of two solvers of one report moved by a median
#: 3.4 %, p95 8.7 % (``docs/DECISIONS.md``): a smaller gap is not a finding, as the next
#: run may reverse it.
TIME_TIE = 1.10
#: :data:`TIME_TIE` as the reports print it [%].
TIME_TIE_PERCENT = round(100 * (TIME_TIE - 1))
#: How :func:`_line` names the solvers as good as the first, per job.
_AS_GOOD = "as good (tied on success, latency equal within its 95 % interval)"
_AS_FAST = f"as fast (throughput within {TIME_TIE_PERCENT} %)"


def as_fast(fastest: float, others: list[str], time: Callable[[str], float]) -> list[str]:
    """The solvers of ``others`` whose ``time`` is within :data:`TIME_TIE` of ``fastest``."""
    return [s for s in others if time(s) <= TIME_TIE * fastest]


def _ranked(c: Candidates, solvers: list[str]) -> list[str]:
    """``solvers`` by success (ties: lower latency first)."""
    if not solvers:
        return []
    order = sorted(solvers, key=lambda s: (-c.rate(s), c.speed(s)))
    out: list[str] = []
    while order:
        group = tied(order[0], order, c.rate, c.runs)
        group = sorted(group, key=c.speed)
        out.extend(group)
        order = [s for s in order if s not in group]
    return out


def _margin(c: Candidates, a: str, b: str, time: Callable[[str], float], what: str) -> str:
    """The runner-up and its margins, each the difference of the figures as printed."""
    points = printed_gap(100 * c.rate(a), 100 * c.rate(b))
    dt = printed_gap(time(b), time(a))
    faster = "slower" if dt >= 0 else "faster"
    lower = f"{points:.1f} points lower" if points >= 0 else f"{-points:.1f} points higher"
    return (
        f"runner-up `{b}`, {pct(c.rate(b))} ({lower}) at "
        f"{time(b):.1f} µs {what} ({abs(dt):.1f} µs {faster})"
    )


def _equals(c: Candidates, ranked: list[str]) -> list[str]:
    """The solvers as good as ``ranked[0]``: tied on success, latency equal within its interval."""
    if not ranked:
        return []
    best = ranked[0]
    same = tied(best, ranked, c.rate, c.runs)
    return [s for s in ranked[1:] if s in same and c.same_speed(best, s)]


def _line(
    job: str,
    c: Candidates,
    ranked: list[str],
    time: Callable[[str], float],
    what: str,
    alone: str = "no runner-up (the only candidate)",
    equals: list[str] | None = None,
    as_good: str = _AS_GOOD,
) -> str:
    if not ranked:
        return f"**{job}:** no candidate ran in this report."
    best = ranked[0]
    equals = equals or []
    text = f"**{job}:** `{best}`, {pct(c.rate(best))} success, {time(best):.1f} µs {what}"
    if equals:
        text += f"; {as_good}: " + (", ".join(f"`{s}` ({time(s):.1f} µs)" for s in equals))
    rest = [s for s in ranked[1:] if s not in equals]
    if rest:
        text += "; " + _margin(c, best, rest[0], time, what)
    elif not equals:
        text += f"; {alone}"
    return text + "."


def recommendations(summary: dict[str, Any], run_solvers: list[dict[str, Any]]) -> list[str]:
    """One line per job (see the module), each naming the solver, its runner-up and margins."""
    c = Candidates(summary, run_solvers)
    rated = [e for e in c.entries if c.per[e["solver"]]["success_rate_feasible"] is not None]
    good = [e for e in rated if c.candidate(e)]
    one = [e["solver"] for e in good if not c.multi_start(e)]
    every = [e["solver"] for e in good]
    latency_name = "per call (latency p50)" if c.has_latency() else "per target"
    r_one, r_every = _ranked(c, one), _ranked(c, every)
    lines = [
        _line("One start", c, r_one, c.speed, latency_name, equals=_equals(c, r_one)),
        _line(
            "With restarts allowed", c, r_every, c.speed, latency_name, equals=_equals(c, r_every)
        ),
    ]
    best_rate = max((c.rate(s) for s in every), default=0.0)
    close = [s for s in every if c.rate(s) >= best_rate - MARGIN]
    by_throughput = sorted(close, key=lambda s: (c.throughput(s), -c.rate(s)))
    alone = f"no other candidate within {100 * MARGIN:.0f} points of the best success"
    same = (
        as_fast(c.throughput(by_throughput[0]), by_throughput[1:], c.throughput)
        if by_throughput
        else []
    )
    what = "per target (throughput, shifted geometric mean)"  # as the Findings say it
    lines.append(_line("Throughput", c, by_throughput, c.throughput, what, alone, same, _AS_FAST))
    return lines
