"""Solver specs: parsing, presets, common options and the conflict rules, resolved configs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ikcompare.cli.main import main
from ikcompare.compare.verify import verify
from ikcompare.models import make_chain
from ikcompare.models.exceptions import SolverError, UnknownSolverError
from ikcompare.solvers import closed_form, make_solver, resolve, run_solver, solver_names
from ikcompare.solvers.core.spec import parse_spec, split_specs
from ikcompare.solvers.methods.registry import METHODS


@pytest.fixture(scope="module")
def rr_lim():
    chain = make_chain("rr_lim", "RR", [1.0, 0.7], [(-3.1416, 3.1416), (0.1, 2.6)])
    return chain, chain.build()


def test_parse_and_split() -> None:
    spec = parse_spec(" qp[backend=daqp, shortcut=false] ")
    assert spec.name == "qp" and spec.keys == (("backend", "daqp"), ("shortcut", "false"))
    assert split_specs("qp[backend=daqp,shortcut=false],dls, dls[restarts=5]") == [
        "qp[backend=daqp,shortcut=false]",
        "dls",
        "dls[restarts=5]",
    ]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("dls[", "expected NAME[key=value"),
        ("dls[restarts]", "is not key=value"),
        ("dls[restarts=]", "has no value"),
        ("dls[restarts=1,restarts=2]", "given twice"),
        ("dls[,]", "empty option"),
        ("[a=1]", "expected NAME[key=value"),
        ("d l s", "expected NAME"),
    ],
)
def test_malformed_specs_name_what_is_wrong(text: str, fragment: str) -> None:
    with pytest.raises(SolverError, match=fragment.replace("[", r"\[")):
        parse_spec(text)


@pytest.mark.parametrize("text", ["a,,b", "qp[x=1", "qp]x=1[", ""])
def test_malformed_lists(text: str) -> None:
    with pytest.raises(SolverError):
        split_specs(text)


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("dls[bogus=1]", "unknown option 'bogus'; expected one of"),
        ("dls[restarts=-1]", "restarts = -1: expected an integer >= 0"),
        ("dls[restarts=1.5]", "restarts = '1.5': expected an integer"),
        ("dls[damping=magic]", "damping = 'magic': expected one of fixed, error, sigma"),
        ("dls[tol=0]", "tol = 0.0: expected a finite number > 0"),
        ("dls[tol=nan]", "tol = nan"),
        ("dls[step_max=0]", "step_max = 0.0: expected a number > 0 .inf allowed."),
        ("dls[damping_value=0]", "damping_value = 0.0: expected a finite number > 0"),
        ("dls[backend=daqp]", "unknown option 'backend'"),
        ("qp[shortcut=maybe]", "shortcut = 'maybe': expected true or false"),
        ("qp[interface=magic]", "interface = 'magic'"),
        ("dls[restarts=100000000]", "restarts"),
        # their squares must stay finite: 1e200 ** 2 raised an OverflowError ("internal error")
        (
            "dls[damping=fixed,damping_value=1e200]",
            "damping_value = 1e.200: expected a finite number > 0 and <= 1e.06",
        ),
        ("lm[rule=levenberg,damping_value=1e7]", "damping_value = 10000000.0: expected"),
        ("qp[damping=sigma,sigma_threshold=1e7]", "sigma_threshold = 10000000.0: expected"),
        ("peer:rtb_ik_LM[tol=1e200]", "tol = 1e.200: expected a finite number > 0 and <= 1e.06"),
    ],
)
def test_bad_keys_and_values(spec: str, fragment: str) -> None:
    with pytest.raises(SolverError, match=fragment.replace("[", r"\[")):
        resolve(spec)


def test_unknown_names_list_the_choices() -> None:
    with pytest.raises(UnknownSolverError, match="expected one of closed_form, dls"):
        resolve("magic")
    with pytest.raises(UnknownSolverError, match="QP backend"):
        resolve("qp[backend=nosuch]")
    with pytest.raises(SolverError, match="ground truth"):
        resolve("closed_form")


def test_presets_are_configs_of_the_registered_methods() -> None:
    for name in solver_names():
        config = resolve(name)
        assert config.method in METHODS
        assert isinstance(config.options, METHODS[config.method].options)
        doc = config.to_dict()
        json.dumps(doc)  # every option is JSON-ready
        qp = config.method == "qp"  # a QP solver states its backend's settings and why
        assert set(doc) == {"preset", "method", "options", "loop"} | (
            {"backend_settings"} if qp else set()
        )
        if qp:
            assert doc["backend_settings"]["reason"]
    assert resolve("dls_restarts").loop.restarts == 50
    assert resolve("dls_restarts").loop.budget == 2000
    assert resolve("dls_sigma").options.damping == "sigma"
    assert resolve("qp").options.interface == "direct"  # auto, resolved for OSQP
    assert resolve("qp[backend=daqp]").options.interface == "direct"
    assert resolve("qp_qpsolvers").options.interface == "qpsolvers"
    assert resolve("lm").options.rule == "sugihara"
    assert resolve("lm_chan").options.rule == "chan"
    assert resolve("lsq").options.algorithm == "trf"


def test_spec_keys_override_presets_and_common_options_apply() -> None:
    assert resolve("dls_restarts[restarts=5]").loop.restarts == 5
    assert resolve("dls", {"restarts": 2}).loop.restarts == 2
    assert resolve("qp", {"backend": "daqp"}).options.backend == "daqp"
    # an option of another method is not an error: it does not apply
    assert resolve("dls", {"backend": "daqp"}).method == "dls"
    # the same value as the preset's is no contradiction
    assert resolve("dls_fixed", {"damping": "fixed"}).options.damping == "fixed"


@pytest.mark.parametrize(
    ("spec", "common"),
    [
        ("dls_restarts", {"restarts": 2}),
        ("dls_fixed", {"damping": "error"}),
        ("dls_box", {"wrap_full_circle": True}),
        ("qp_osqp", {"backend": "daqp"}),
        ("qp_qpsolvers", {"shortcut": True}),
        ("dls[restarts=5]", {"restarts": 2}),
    ],
)
def test_a_common_option_that_contradicts_a_preset_is_an_error(spec: str, common) -> None:
    with pytest.raises(SolverError, match=r"contradicts|drop one of them"):
        resolve(spec, common)


@pytest.mark.parametrize(
    ("spec", "common", "named"),
    [
        ("qp", None, "the box QP solved exactly"),
        ("qp", {"backend": "daqp"}, "the box QP solved by daqp (its own interface)"),  # --qp-solver
        ("qp[backend=osqp]", None, "the box QP solved by osqp (its own interface)"),
        ("qp_osqp", None, "the box QP solved by osqp (its own interface)"),
        ("qp_box[backend=daqp]", None, "the box QP solved by daqp"),
        ("qp_qpsolvers", None, "the box QP solved by osqp (through qpsolvers)"),
        ("qp[defaults=true,backend=osqp]", None, "by osqp (through qpsolvers, at its own default"),
    ],
)
def test_a_qp_summary_names_the_qp_solver_that_runs(spec: str, common, named: str) -> None:
    """The one-line description (the reports' Solvers table, run.json) names the resolved QP
    solver, however it was chosen: a preset, a spec key or the common ``--qp-solver``; never
    "exactly" beside another backend, nor another backend beside the exact QP."""
    config = resolve(spec, common)
    assert named in config.summary
    exact = config.options.backend == "exact"
    assert ("exactly" in config.summary) == exact
    assert ("solved by" in config.summary) == (not exact)
    assert "shortcut" not in resolve("dls").summary and "QP" not in resolve("dls").summary


def test_restarts_flag_is_honoured(rr_lim) -> None:
    """``--restarts 2`` on dls runs at most 2 restarts; the budget caps iterations."""
    _, model = rr_lim
    res = run_solver("dls", model, (5.0, 0.0), np.zeros(2), {"restarts": 2})
    assert res.restarts == 2 and not res.claimed_success
    res = run_solver("dls[restarts=50,budget=100]", model, (5.0, 0.0), np.zeros(2))
    assert res.iterations <= 100 and res.status == "budget_exhausted"


def test_sigma_damping_converges_near_a_branch(rr_lim) -> None:
    _, model = rr_lim
    rng = np.random.default_rng(21)
    solver = make_solver(model, "dls[damping=sigma]")
    ok = 0
    for _ in range(40):
        q_star = np.array([rng.uniform(-3.0, 3.0), rng.uniform(0.3, 2.4)])
        target = model.fk(q_star)[:2]
        sol = closed_form.solve(model, target)
        q0 = q_star + rng.normal(0.0, 0.05, 2)
        v = verify(model, sol, solver.solve(target, q0), target, q0)
        assert v.within_limits
        ok += v.success and v.branch == "elbow_down"
    assert ok == 40


def test_two_backends_in_one_solve_command(capsys) -> None:
    code = main(["solve", "rr", "--target", "1.2,0.4", "--limits=-pi:pi,0.1:2.6", "--solvers",
                 "qp[backend=daqp],qp[backend=osqp],dls[damping=fixed]", "--json"])  # fmt: skip
    out, _ = capsys.readouterr()
    assert code == 0
    results = json.loads(out)["results"]
    assert [r["solver"] for r in results] == [
        "qp[backend=daqp]",
        "qp[backend=osqp]",
        "dls[damping=fixed]",
    ]
    assert [r["config"]["options"].get("backend") for r in results] == ["daqp", "osqp", None]
    assert results[2]["config"]["options"]["damping"] == "fixed"
    assert all(r["success"] and r["branch"] == "elbow_down" for r in results)


@pytest.mark.parametrize(
    "argv",
    [
        ["--solvers", "dls[bogus=1]"],
        ["--solvers", "dls_restarts", "--restarts", "2"],
        ["--solvers", "qp_osqp", "--qp-solver", "daqp"],
        ["--solvers", "dls_fixed", "--damping", "sigma"],
        ["--solvers", "dls[", "--json"],
        ["--solvers", "dls", "--tol", "0"],
        ["--solvers", "dls", "--damping-value", "0"],
        ["--solvers", "dls", "--step-max", "0"],
        ["--solvers", "dls", "--seed", "-1"],
        ["--solvers", "dls", "--success-tol", "-1"],
        ["--solvers", "dls", "--tol", "pi/0"],
        ["--solvers", "dls[damping=fixed,damping_value=1e200]"],  # was an OverflowError
        ["--solvers", "dls_fixed", "--damping-value", "1e300"],
        ["--solvers", "dls", "--tol", "1e200"],
    ],
)
def test_bad_solver_input_exits_2_with_one_line(capsys, argv) -> None:
    try:
        code = main(["solve", "rr", "--target", "1.2,0.4", *argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "internal error" not in err


def test_stop_tolerance_never_loosens_the_verdict(capsys) -> None:
    """``--tol 0.5``: solvers stop early, but nothing above 1e-6 is a success."""
    code = main(["solve", "rr", "--target", "1.2,0.4", "--q0", "0.3,0.3", "--tol", "0.5",
                 "--solvers", "dls,qp,dls_fixed", "--json"])  # fmt: skip
    doc = json.loads(capsys.readouterr()[0])
    assert code == 0 and doc["tolerances"]["success"] == 1e-6
    loose = [r for r in doc["results"] if r["error"] > 1e-6]
    assert loose, "the loose stop tolerance should leave some error above 1e-6"
    assert not any(r["success"] for r in loose)
    assert all(r["claimed_success"] and not r["success"] for r in loose)  # false successes
    # the verdict's own tolerance does change it
    main(["solve", "rr", "--target", "1.2,0.4", "--q0", "0.3,0.3", "--tol", "0.5",
          "--success-tol", "0.5", "--solvers", "dls,qp,dls_fixed", "--json"])  # fmt: skip
    doc2 = json.loads(capsys.readouterr()[0])
    assert all(r["success"] for r in doc2["results"])


def test_time_limit_is_a_status(rr_lim) -> None:
    _, model = rr_lim
    res = run_solver(
        "dls[restarts=10000,budget=1000000,time_limit_ms=2]", model, (5.0, 0.0), np.zeros(2)
    )
    assert res.status == "time_limit" and res.claimed_success is False
    assert res.time_s < 1.0  # stopped, far from 1e6 iterations


def test_run_solver_reuses_one_prepared_solver(rr_lim) -> None:
    _, model = rr_lim
    run_solver("qp", model, (1.2, 0.4), np.zeros(2))
    run_solver("qp", model, (1.0, 0.4), np.zeros(2))
    assert len([k for k in model.solver_cache if k[0] == "qp"]) == 1


def test_closed_form_accepts_the_model_and_rejects_another_chains(rr_lim) -> None:
    chain, model = rr_lim
    a = closed_form.solve(model, (1.2, 0.4))
    b = closed_form.solve(chain, (1.2, 0.4), model=model)
    assert a.legal_labels == b.legal_labels == ("elbow_down",)
    other = make_chain("other", "RR", [1.0, 0.5])
    with pytest.raises(SolverError, match="model of chain 'rr_lim' given for chain 'other'"):
        closed_form.solve(other, (1.2, 0.4), model=model)
