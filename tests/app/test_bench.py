"""The benchmark: its rows, its JSON and its verdict tolerance."""

from __future__ import annotations

from ikcompare.bench import bench_json, format_bench, run_bench
from ikcompare.models import load_chain
from ikcompare.models.tolerances import Tolerances


def test_bench_rows_json_and_success_tolerance() -> None:
    chain = load_chain("rr_limited")
    results = run_bench([chain], 300, 0, ["dls", "qp[tol=1e-3]", "qp[backend=osqp]"],
                        scalar_targets=30)  # fmt: skip
    doc = bench_json(results)
    rows = {(r["solver"], r["mode"]): r for r in doc["rr_limited"]}
    assert {("closed_form", "scalar"), ("closed_form", "batch"), ("dls", "batch"),
            ("dls", "scalar"), ("qp[backend=osqp]", "scalar")} <= set(rows)  # fmt: skip
    assert ("qp[backend=osqp]", "batch") not in rows  # OSQP runs per target only
    assert rows[("dls", "scalar")]["targets"] == 30 and rows[("dls", "batch")]["targets"] == 300
    for r in doc["rr_limited"]:
        # an ikcompare solver's scalar row also names the loop that ran its calls
        own = r["mode"] == "scalar" and not r["solver"].startswith("closed_form")
        assert set(r) == {"solver", "mode", "targets", "us_per_target_p50", "success",
                          "task_space", "latency_us_p50", "latency_us_p95", "latency_targets",
                          "throughput_us", "throughput_mode", "latency_ratio_to_reference",
                          "reference_us_p50"} | ({"path"} if own else set())  # fmt: skip
        assert r["us_per_target_p50"] > 0
    assert rows[("dls", "scalar")]["path"] == rows[("qp[backend=osqp]", "scalar")]["path"]
    assert rows[("dls", "scalar")]["path"] == "kernel"
    general = bench_json(run_bench([chain], 20, 0, ["dls[kinematics=pinocchio]"], scalar_targets=5))
    assert general["rr_limited"][-1]["path"] == "general"
    # the speed record: latency from the scalar row, throughput from the fastest mode
    for s in ("dls", "qp[backend=osqp]"):
        sc = rows[(s, "scalar")]
        assert sc["latency_us_p50"] == sc["us_per_target_p50"]
        assert sc["latency_targets"] == sc["targets"]  # 30, or 20 where a solve took > 500 µs
        assert sc["latency_us_p95"] >= sc["latency_us_p50"]
        assert sc["latency_ratio_to_reference"] is None  # roboticstoolbox was not run
        assert sc["reference_us_p50"] is None
    assert rows[("dls", "batch")]["throughput_us"] == rows[("dls", "batch")]["us_per_target_p50"]
    assert rows[("dls", "scalar")]["throughput_mode"] == "batch"
    osqp = rows[("qp[backend=osqp]", "scalar")]
    assert (osqp["throughput_mode"], osqp["throughput_us"]) == ("scalar", osqp["latency_us_p50"])
    # the closed form has a record too (no success): its per call and its vectorised rows
    cf = rows[("closed_form", "scalar")]
    assert cf["latency_us_p50"] == cf["us_per_target_p50"] and cf["success"] is None
    assert cf["latency_targets"] == rows[("dls", "scalar")]["targets"]  # the same pass
    cf_batch = rows[("closed_form", "batch")]["us_per_target_p50"]
    assert (cf["throughput_mode"], cf["throughput_us"]) == ("batch", cf_batch)
    assert rows[("dls", "scalar")]["success"] >= 0.9
    assert abs(rows[("dls", "batch")]["success"] - rows[("dls", "scalar")]["success"]) < 0.1
    # a solver stopped at 1e-3 is not a success at the default 1e-6 verdict ...
    assert rows[("qp[tol=1e-3]", "batch")]["success"] < 0.5
    # ... and is at a 1e-3 verdict
    loose = run_bench([chain], 30, 0, ["qp[tol=1e-3]"], tolerances=Tolerances(success=1e-3),
                      scalar_targets=30)  # fmt: skip
    assert {(r["solver"], r["mode"]): r for r in bench_json(loose)["rr_limited"]}[
        ("qp[tol=1e-3]", "scalar")
    ]["success"] >= 0.9
    rrr = bench_json(run_bench(["rrr"], 200, 0, ["dls"], scalar_targets=20, grid_targets=5))
    names = {(r["solver"], r["mode"]) for r in rrr["rrr"]}
    assert {("closed_form (family)", "batch"), ("closed_form (family)", "scalar"),
            ("closed_form (family, grid reference)", "scalar"),
            ("closed_form (family, vectorised)", "scalar")} <= names  # fmt: skip
    family = {(r["solver"], r["mode"]): r for r in rrr["rrr"]}
    assert family[("closed_form (family)", "scalar")]["latency_us_p50"] > 0
    for ref_row in ("closed_form (family, vectorised)", "closed_form (family, grid reference)"):
        assert family[(ref_row, "scalar")]["latency_us_p50"] is None  # references, not records
    text = format_bench(results, 300, 0, Tolerances(), [], 30)
    assert "qp[tol=1e-3]" in text and "<= 1e-06" in text


def test_the_speed_record_names_the_reference_ratio() -> None:
    """With roboticstoolbox installed, every solver's latency over ``peer:rtb_ik_LM``'s."""
    from ikcompare.bench import speed_record

    rows = run_bench(["rr_limited"], 40, 0, ["dls", "peer:rtb_ik_LM"], scalar_targets=20)[0][1]
    record = {r["solver"]: r for r in speed_record(rows)}
    # the reference is ik_LM's library call alone, timed inside the adapter: the peer's
    # latency, below its whole call through ikcompare's adapter (kept beside it)
    peer = {(r["solver"], r["mode"]): r for r in rows}[("peer:rtb_ik_LM", "scalar")]
    ref = record["peer:rtb_ik_LM"]["latency_us_p50"]
    assert 0 < ref < peer["adapter_call_us_p50"]
    assert record["peer:rtb_ik_LM"]["latency_ratio_to_reference"] == 1.0
    for name in ("closed_form", "dls", "peer:rtb_ik_LM"):
        assert record[name]["reference_us_p50"] == ref
        ratio = record[name]["latency_ratio_to_reference"]
        assert ratio == record[name]["latency_us_p50"] / ref
    assert (
        "adapter_call_us_p50" not in {(r["solver"], r["mode"]): r for r in rows}[("dls", "scalar")]
    )
    text = format_bench([(load_chain("rr_limited"), rows)], 40, 0, Tolerances(), [], 20)
    assert "speed record" in text and "peer:rtb_ik_LM" in text
    assert f"timed inside the adapter: {ref:.2f} us p50; its whole call" in text
    record_lines = text[text.index("speed record") :].splitlines()
    assert record_lines[1].split()[-1] == "path"
    last = {ln.split()[0]: ln.split()[-1] for ln in record_lines[2:] if ln.strip()}
    assert last["dls"] == "kernel" and last["peer:rtb_ik_LM"] == "-"  # which loop ran the calls


def test_bench_on_pose_targets(capsys) -> None:
    """``bench rrr --pose``: pose targets verified as poses; a position-only peer left out."""
    import json

    import numpy as np

    from ikcompare.bench import bench_targets
    from ikcompare.cli.main import main
    from ikcompare.compare.verify import verify_many
    from ikcompare.solvers.solver import make_solver

    chain = load_chain("rrr")
    targets, q0 = bench_targets(chain, 40, 0, pose=True)
    position, _ = bench_targets(chain, 40, 0)
    assert targets.shape == (40, 3) and np.array_equal(targets[:, :2], position)
    solvers = ["dls", "qp", "peer:rtb_ik_LM", "peer:ikpy"]
    assert main(["bench", "rrr", "--pose", "--targets", "40", "--scalar-targets", "20",
                 "--solvers", ",".join(solvers), "--json"]) == 0  # fmt: skip
    rows = json.loads(capsys.readouterr().out)["rrr"]
    names = {(r["solver"], r["mode"]) for r in rows}
    assert {("closed_form pose", "scalar"), ("closed_form pose", "batch"), ("dls", "batch"),
            ("qp", "scalar"), ("peer:rtb_ik_LM", "scalar")} <= names  # fmt: skip
    assert not any(r["solver"] == "peer:ikpy" for r in rows)  # it takes positions only
    assert not any("family" in r["solver"] for r in rows)
    assert {r["task_space"] for r in rows} == {"pose"}
    # a bench pose success is a pose success: the scalar row's figure, recomputed here
    model = chain.build()
    dls = make_solver(model, "dls")
    q = np.array([dls.solve(targets[i], q0[i]).q for i in range(20)])
    conv, within = verify_many(model, q, targets[:20], Tolerances())
    row = {(r["solver"], r["mode"]): r for r in rows}[("dls", "scalar")]
    assert row["success"] == float((conv & within).mean())
    assert main(["bench", "rr_limited", "--pose", "--targets", "10"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'rr_limited' is RR" in err[0] and "RRR" in err[0]
