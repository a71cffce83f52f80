"""Throughput times: a call's own time, never more than the CPU time it took."""

from __future__ import annotations

import gc
import time

import numpy as np

from ikcompare.compare.clock import charged, on_cpu
from ikcompare.compare.plan import RunSpec, make_chunks
from ikcompare.compare.targets import make_targets
from ikcompare.compare.worker import chunk_items, chunk_model, solve_items
from ikcompare.models import load_chain


def test_a_call_that_waits_off_the_cpu_takes_next_to_no_cpu_time() -> None:
    began = time.perf_counter()
    value, cpu = on_cpu(lambda: time.sleep(0.05) or 7)
    wall = time.perf_counter() - began
    assert value == 7
    assert 0.0 <= cpu < 0.5 * wall  # sleeping costs next to no CPU time, whatever the load
    assert charged(wall, cpu) == cpu


def test_a_peers_library_call_below_the_cpu_time_is_charged_as_it_is() -> None:
    assert charged(20e-6, 35e-6) == 20e-6  # the library call alone, inside a longer call


def test_the_collector_is_paused_during_the_call_and_back_after() -> None:
    seen = []
    on_cpu(lambda: seen.append(gc.isenabled()))
    assert seen == [False] and gc.isenabled()
    gc.disable()
    try:
        on_cpu(lambda: None)
        assert not gc.isenabled()  # a collector paused before stays paused
    finally:
        gc.enable()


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
