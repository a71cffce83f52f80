"""Throughput times: the solver's own time scaled by the share of the call spent on the CPU."""

from __future__ import annotations

import time

import numpy as np

from ikcompare.compare.plan import RunSpec, make_chunks
from ikcompare.compare.targets import make_targets
from ikcompare.compare.worker import chunk_items, chunk_model, on_cpu, solve_items
from ikcompare.models import load_chain


def test_a_call_that_waits_off_the_cpu_is_charged_a_small_share() -> None:
    value, share = on_cpu(lambda: time.sleep(0.05) or 7)
    assert value == 7
    assert 0.0 <= share < 0.5  # sleeping costs next to no CPU time, whatever the load


def test_the_share_never_exceeds_one() -> None:
    def spin() -> int:
        return sum(range(200_000))

    for _ in range(5):
        _, share = on_cpu(spin)
        assert 0.0 < share <= 1.0


def test_throughput_times_are_never_above_the_solvers_own_times() -> None:
    spec = RunSpec("rr_limited", load_chain("rr_limited"), ("dls", "lsq"), n_legal=8, n_disc=0)
    model = chunk_model(spec)
    targets = make_targets(spec.chain, model, 8, 0, 0, spec.pose, spec.seed)
    items = chunk_items(spec, make_chunks(spec, targets)[0])
    for name, mode in (("dls", "batch"), ("lsq", "scalar")):
        batch, times = solve_items(spec, spec.solver(model, name), items)
        assert batch.mode == mode
        assert times.shape == (len(items),) and np.all(times > 0.0)
        if mode == "batch":  # one call shared equally: at most its wall time per target
            assert np.all(times == times[0])
            assert times[0] <= batch.time_s * 1e6 / len(items)
        else:  # per solve: at most that solve's own time
            assert np.all(times <= batch.time_s * 1e6)
