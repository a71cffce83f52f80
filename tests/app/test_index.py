"""The index of the committed reports."""

from __future__ import annotations

from ikcompare.report.index import index


def test_report_index_lists_every_report_with_its_headline() -> None:
    per = {"dls": {"success_rate_feasible": 0.5}, "qp": {"success_rate_feasible": None}}
    summaries = {"a": {"solvers": per}, "b": {"solvers": {}}}
    text = index([("a", "first", summaries["a"]), ("b", "second", summaries["b"])])
    lines = text.splitlines()
    assert "| [a](a/report.md) | first | dls 50.0 %, qp – |" in lines
    assert "| [b](b/report.md) | second |  |" in lines
    assert lines[0] == "# Reports"
