"""The path reports' Recommendation, on synthetic path summaries."""

from __future__ import annotations

from ikcompare.paths.report import recommendation


def _doc(rows: dict[str, tuple[float, int, float]]) -> dict:  # type: ignore[type-arg]
    return {
        "solvers": [
            {"solver": s, "completion": c, "flips_avoidable": a, "latency_us_p50": t}
            for s, (c, a, t) in rows.items()
        ]
    }


def test_ties_on_completion_and_flips_then_equal_latencies_are_named_together() -> None:
    docs = [
        _doc({"dls": (1.0, 0, 4.4), "qp": (1.0, 0, 4.2), "lm": (1.0, 0, 5.0), "gn": (0.9, 0, 3.0)}),
        _doc({"dls": (0.8, 0, 4.4), "qp": (0.8, 0, 4.3), "lm": (0.8, 0, 5.1), "gn": (0.7, 0, 3.1)}),
    ]
    text = recommendation(docs, {})
    assert text.startswith("**Tracking paths on this chain:** `qp`, `dls`, `lm`: mean completion")
    # qp 4.25 µs (median of its paths); dls 4.4 within 10 %; lm 5.05 is not
    assert (
        "`qp` the fastest of them at 4.2 µs per step; as fast (within 10 %): `dls` (4.4 µs)."
        in (text)
    )
    assert "`lm` (" not in text and "Runner-up `gn`: 80.0 %" in text


def test_a_lone_fastest_is_named_alone_and_baselines_never() -> None:
    docs = [_doc({"dls": (1.0, 0, 4.0), "qp": (1.0, 0, 5.0), "gn": (1.0, 0, 1.0)})]
    text = recommendation(docs, {"gn": "undamped"})
    assert "`dls` the fastest of them at 4.0 µs per step. " in text + " "
    assert "as fast" not in text and "`gn`" not in text


def test_counts_agree_with_their_nouns() -> None:
    """ "over 1 path, 1 avoidable flip", "over 2 paths, 0 avoidable flips": never "flip(s)"."""
    one = recommendation([_doc({"dls": (1.0, 1, 4.0), "qp": (0.5, 1, 5.0)})], {})
    assert (
        "over 1 path, 1 avoidable flip;" in one
        and "Runner-up `qp`: 50.0 %, 1 avoidable flip." in one
    )
    two = recommendation([_doc({"dls": (1.0, 0, 4.0)}), _doc({"dls": (1.0, 0, 4.0)})], {})
    assert "over 2 paths, 0 avoidable flips;" in two
    assert "(s)" not in one + two
