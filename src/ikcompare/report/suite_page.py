"""The page of a suite (several reports under one folder): one comparison table per part.

Each part opens with its findings (:func:`suite_findings`), then its table.
``qp_backends``: one row per backend and settings (ikcompare's, with the reason,
or the backend's own defaults), on each part's targets: success on feasible
targets, runs outside the limits by more than the limit tolerance, the largest
violation, QP failures and the median time per solve. Everything is read from
the parts' ``summary.json`` and ``run.json`` (each QP solver's backend settings and
their reason included): no solver module is imported here.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ikcompare.report.atomic import write_atomic
from ikcompare.report.document import Doc, pct
from ikcompare.report.findings import MARGIN, tied
from ikcompare.report.recommend import TIME_TIE_PERCENT, as_fast


def _settings(entry: dict[str, Any]) -> tuple[str, str, str]:
    """``(backend, interface, settings and why)`` of a QP solver's run.json entry."""
    config = entry["config"]
    opt = config["options"]
    backend, interface = str(opt.get("backend", "")), str(opt.get("interface", ""))
    bs = config.get("backend_settings") or {}
    if opt.get("defaults") or interface == "direct":
        return backend, interface, str(bs.get("reason", ""))
    text = ", ".join(f"{k}={v}" for k, v in bs.get("settings", {}).items()) or "defaults"
    rescaled = " (rescaled)" if bs.get("rescaled") else ""
    return backend, interface, f"{text}{rescaled}: {bs.get('reason', '')}"


def suite_findings(run: dict[str, Any], summ: dict[str, Any]) -> list[str]:
    """A part's findings on its QP solvers, by stated rules (see the page's text).

    At ikcompare's settings: the range of success, the best with its ties and the fastest
    of those (median time per target), with those within
    :data:`~ikcompare.report.recommend.TIME_TIE` of it named as fast (the Recommendation's
    throughput rule). At a backend's own defaults: which leave the
    limits, and which fall more than the margin below the best at ikcompare's settings,
    with their dominant failure cause.
    """
    per = summ["solvers"]
    entries = [e for e in run["solvers"] if per.get(e["solver"], {}).get("feasible_runs")]
    ours = [e["solver"] for e in entries if not e["config"]["options"].get("defaults")]
    own = [e["solver"] for e in entries if e["config"]["options"].get("defaults")]

    def rate(s: str) -> float:
        return float(per[s]["success_rate_feasible"])

    def runs(s: str) -> int:
        return int(per[s]["feasible_runs"])

    def time(s: str) -> float:
        t = per[s]["time_us"]["p50"]
        return float(t) if t is not None else float("inf")

    out: list[str] = []
    if ours:
        best = max(ours, key=rate)
        ties = tied(best, ours, rate, runs)
        low = min(ours, key=rate)
        if rate(low) >= rate(best) - 1e-12:
            out.append(f"At ikcompare's settings every backend reaches {pct(rate(best))}.")
        else:
            out.append(
                f"At ikcompare's settings success ranges from {pct(rate(low))} (`{low}`) to "
                f"{pct(rate(best))} ({', '.join(f'`{s}`' for s in ties)})."
            )
        by_time = sorted(ties, key=time)
        fast, same = by_time[0], as_fast(time(by_time[0]), by_time[1:], time)
        line = (
            f"Fastest at the best success: `{fast}`, {time(fast):.0f} µs per target "
            "(median throughput)"
        )
        if same:
            line += f"; as fast (within {TIME_TIE_PERCENT} %): " + ", ".join(
                f"`{s}` ({time(s):.0f} µs)" for s in same
            )
        out.append(line + ".")
    leave = [s for s in own if per[s]["violations_above_tol"]]
    if leave:
        counts = ", ".join(f"`{s}` ({per[s]['violations_above_tol']} runs)" for s in leave)
        out.append(f"At their own defaults these leave the limits: {counts}.")
    top = max((rate(s) for s in ours), default=1.0)
    for s in own:
        if rate(s) < top - MARGIN:
            causes = per[s].get("failure_causes", {})
            cause = max(causes.items(), key=lambda kv: kv[1])[0] if causes else "unknown"
            out.append(
                f"`{s}` at its own defaults reaches {pct(rate(s))}, more than "
                f"{100 * MARGIN:.0f} points below ikcompare's settings; its dominant failure "
                f"cause is {cause}."
            )
    return out


def write_suite_page(folder: Path, title: str, kind: str, parts: list[str]) -> dict[str, Any]:
    """Write ``report.md``, ``report.html`` and ``summary.json`` of a suite folder."""
    doc = Doc()
    doc.h(1, title)
    summary: dict[str, Any] = {"name": folder.name, "kind": kind, "parts": {}}
    doc.p(
        "Each part is a full report (linked); the tables compare its solvers on the same "
        "targets and initial guesses, verified by Pinocchio FK and the limits."
    )
    for part in parts:
        run = json.loads((folder / part / "run.json").read_text())
        summ = json.loads((folder / part / "summary.json").read_text())
        summary["parts"][part] = summ
        doc.h(2, run["title"])
        doc.p(f"The full report: [{part}/report.md]({part}/report.md) (also `report.html`).")
        doc.h(3, "Findings")
        doc.bullets(suite_findings(run, summ))
        rows = []
        for entry in run["solvers"]:
            v = summ["solvers"][entry["solver"]]
            backend, interface, why = _settings(entry)
            rows.append(
                [
                    f"`{entry['solver']}`",
                    backend,
                    interface,
                    f"{pct(v['success_rate_feasible'])} of {v['feasible_runs']}",
                    str(v["violations_above_tol"]),
                    f"{float(v['max_limit_violation']):.1e}",
                    str(v["statuses"].get("qp_failed", 0)),
                    "–" if v["time_us"]["p50"] is None else f"{v['time_us']['p50']:.0f}",
                    why,
                ]
            )
        doc.table(
            [
                "solver",
                "backend",
                "interface",
                "success (feasible)",
                "outside limits (runs)",
                "largest violation",
                "QP failures (runs)",
                "time µs p50",
                "settings, and why",
            ],
            rows,
            numeric=False,
        )
    write_atomic(folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    write_atomic(folder / "report.md", doc.markdown())
    write_atomic(folder / "report.html", doc.html(folder, title))
    return summary
