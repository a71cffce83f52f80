"""Bad input, by class: every malformed value is a project error (exit 2, one line), never a
traceback, an internal error or a silently different reading."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from ikcompare.cases import parse_cases
from ikcompare.cli.main import main
from ikcompare.models import load_chain, make_chain
from ikcompare.models.chain_file import load_chain_file
from ikcompare.models.exceptions import (
    CaseFileError,
    ChainError,
    ChainFileError,
    IKCompareError,
    IKCompareWarning,
    NotPlanarError,
)
from ikcompare.models.urdf_writer import chain_urdf
from ikcompare.solvers import closed_form, run_solver

CASE = {
    "name": '"x"',
    "chain": '"rr_limited"',
    "target": "[1.2, 0.4]",
    "expect_class": '"feasible"',
}
#: Per case key: values of the wrong type or shape (TOML literals).
BAD_CASE_VALUES = {
    "name": ["5", "true", "[1]"],
    "chain": ["5", "false"],
    "target": ['"12"', "5", "[1]", '[1, "a"]', "[nan, 1]", "[1, inf]", "[1, 2, 3, 4]"],
    "expect_class": ["5", '"maybe"'],
    "expect_branches": ['"elbow_down"', "5", "true", "[1]"],
    "expect_boundary": ['"no"', "5", "[true]"],
    "q0": ['"0,0"', "[nan, 0]", "5"],
    "solvers": ["5", '"dls"', "[5]"],
    "require_success": ["true", "5", '"dls"', '["nope"]'],
    "lengths": ['"1,1"', "[1, true]"],
    "limits": ["5", "[1, 2]", "[[0, 1, 2], [0, 1]]", "[[0, nan], [0, 1]]"],
    "tip": ["5"],
    "lenghts": ["[1, 1]"],
}


def case_text(**override: str) -> str:
    fields = {**CASE, **override}
    return "[[case]]\n" + "".join(f"{k} = {v}\n" for k, v in fields.items())


@pytest.mark.parametrize(
    ("key", "value"), [(k, v) for k, vals in BAD_CASE_VALUES.items() for v in vals]
)
def test_every_case_key_is_typed(key: str, value: str) -> None:
    with pytest.raises(CaseFileError) as info:
        parse_cases(case_text(**{key: value}), "bad.toml")
    assert repr(key)[1:-1] in str(info.value)


def test_a_good_case_still_parses() -> None:
    (case,) = parse_cases(
        case_text(expect_branches='["elbow_down"]', expect_boundary="false"), "ok.toml"
    )
    assert case.expect_branches == ("elbow_down",) and case.expect_boundary is False


#: Chain files: (text, fragment of the message).
BAD_CHAINS = [
    ("[[joint]]\nlength = 1.0\n[[joint]]\nlength = 0.5\nlenghts = 3\n", "unknown key 'lenghts'"),
    ("lenghts = [1, 1]\n[[joint]]\nlength = 1.0\n[[joint]]\nlength = 1\n", "unknown key"),
    ("limits = 5\n[[joint]]\nlength = 1.0\n[[joint]]\nlength = 0.5\n", "belongs to a URDF"),
    ("active = 5\n[[joint]]\nlength = 1.0\n[[joint]]\nlength = 0.5\n", "belongs to a URDF"),
    ('urdf = "x.urdf"\ntip = "t"\nactive = 5\n', "active = 5"),
    ('urdf = "x.urdf"\ntip = "t"\nlimits = 5\n', "limits = 5"),
    ('urdf = "x.urdf"\ntip = 5\n', "tip = 5"),
    ("name = 5\n[[joint]]\nlength = 1.0\n[[joint]]\nlength = 1\n", "name = 5"),
    ("[[joint]]\nlength = 'one'\n[[joint]]\nlength = 1\n", "length = 'one'"),
    ("[[joint]]\nlength = nan\n[[joint]]\nlength = 1\n", "length = nan"),
    ("[[joint]]\nlength = 1\ntype = 'slider'\n[[joint]]\nlength = 1\n", "type = 'slider'"),
    ("[[joint]]\nlength = 1\nlimits = [0, 'a']\n[[joint]]\nlength = 1\n", "[lower, upper]"),
    ("joint = 5\n", "expected [[joint]] tables"),
    # names are shown on one line of a table: no line break, at most 200 characters
    ('name = "a\\nb"\n[[joint]]\nlength = 1\n[[joint]]\nlength = 1\n', "expected one line"),
    ("[[joint]]\nlength = 1\nname = 'x\u2028y'\n[[joint]]\nlength = 1\n", "expected one line"),
    (f"name = '{'n' * 201}'\n[[joint]]\nlength = 1\n[[joint]]\nlength = 1\n", "(201 characters)"),
]


@pytest.mark.parametrize(("text", "fragment"), BAD_CHAINS)
def test_every_chain_file_key_is_typed(tmp_path: Path, text: str, fragment: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises((ChainFileError, ChainError)) as info:
        load_chain_file(str(f))
    assert fragment in str(info.value)


@pytest.mark.parametrize("kind", ["cases", "solve"])
@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        (b"\xff\xfe[[case]]\n", "not UTF-8"),
        (("a = " + "[" * 3000 + "]" * 3000 + "\n").encode(), "nested too deeply"),
        (b"[[case]\n", "not valid TOML"),
    ],
)
def test_unreadable_toml_is_bad_input(tmp_path: Path, capsys, kind, data, fragment) -> None:
    f = tmp_path / "bad.toml"
    f.write_bytes(data)
    argv = ["cases", str(f)] if kind == "cases" else ["solve", str(f), "--target", "1,0"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


@pytest.mark.parametrize("name", ["two\\nlines", "y" * 201])
def test_a_case_name_is_one_short_line(tmp_path: Path, capsys, name: str) -> None:
    """A newline broke the ``cases`` table's row; the message quotes a long name cut short."""
    f = tmp_path / "c.toml"
    body = 'chain = "rr"\ntarget = [1.2, 0.4]\nexpect_class = "feasible"\n'
    f.write_text(f'[[case]]\nname = "{name}"\n{body}expect_branches = ["elbow_down", "elbow_up"]\n')
    assert main(["cases", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "expected one line of at most 200 characters" in err[0]
    assert len(err[0]) < 300


@pytest.mark.parametrize("option", ["--target", "--q0", "--lengths"])
@pytest.mark.parametrize("value", ["nan,1", "1,inf", "", "1,,2", "pi/0,1", "1e999,1"])
def test_number_lists_refuse_non_finite_and_empty(capsys, option: str, value: str) -> None:
    argv = ["solve", "rr", "--target", "1,0", "--solvers", "closed_form", f"{option}={value}"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ikcompare: error: ") and option in err[0]


@pytest.mark.parametrize("value", ["nan:1,0:1", "0:inf,0:1", "", "0:1", "0:1:2,0:1", "a:b,0:1"])
def test_limits_refuse_non_finite_and_malformed(capsys, value: str) -> None:
    assert main(["solve", "rr", "--target", "1,0", f"--limits={value}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (len(err) == 1 and "--limits" in err[0]) or "limits" in err[0]


def test_pose_report_on_a_two_joint_chain_is_bad_input(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["report", "rr", "--pose", "--out", str(out)]) == 2
    assert "need an RRR chain" in capsys.readouterr().err
    assert not out.exists()  # a rejected report leaves nothing behind


def test_a_case_that_cannot_be_set_up_is_bad_input(tmp_path: Path, capsys) -> None:
    f = tmp_path / "c.toml"
    f.write_text(case_text(chain='"nochain"'))
    assert main(["cases", str(f)]) == 2
    assert "unknown chain 'nochain'" in capsys.readouterr().err


@pytest.mark.parametrize(
    "call",
    [
        lambda: load_chain(5),
        lambda: load_chain(None),
        lambda: load_chain("rr").with_limits([(0, 1, 2), (0, 1)]),
        lambda: load_chain("rr").with_limits(5),
        lambda: load_chain("rr").with_lengths([1.0]),
        lambda: make_chain(5, "RR", [1, 1]),
        lambda: make_chain("x", 5, [1, 1]),
        lambda: make_chain("x", "RR", "12"),
        lambda: make_chain("x", "RR", [1, "1"]),
        lambda: run_solver("qp", None, (1.0, 0.0), [0.0, 0.0]),
        lambda: run_solver("qp", "rr", (1.0, 0.0), [0.0, 0.0]),
        lambda: run_solver("closed_form", load_chain("rr").build(), (1.0, 0.0), [0.0, 0.0]),
        lambda: run_solver("dls", load_chain("rr").build(), "12", [0.0, 0.0]),
        lambda: closed_form.solve(load_chain("rr"), (1.0, 0.2), model=load_chain("rrr").build()),
    ],
)
def test_api_misuse_raises_project_errors(call) -> None:
    with pytest.raises(IKCompareError):
        call()


def test_numpy_scalars_are_numbers() -> None:
    a = make_chain("a", "RR", [np.int64(1), np.float32(0.5)], [(np.int64(-3), 3), (0, np.pi)])
    b = make_chain("b", "RR", [1.0, 0.5], [(-3.0, 3.0), (0.0, math.pi)])
    assert a.lengths.tolist() == b.lengths.tolist() and a.lower.tolist() == b.lower.tolist()
    assert all(type(j.length) is float for j in a.joints)


def _urdf(tmp_path: Path, edit=lambda t: t) -> Path:
    path = tmp_path / "arm.urdf"
    path.write_text(edit(chain_urdf(make_chain("arm", "RR", [1.0, 0.5], [(-2, 2), (0, 2)]))))
    return path


def test_a_urdf_frame_named_ee_is_an_ordinary_tip(tmp_path: Path) -> None:
    path = _urdf(tmp_path, lambda t: t.replace('"tip"', '"ee"'))
    chain = load_chain(str(path), tip="ee")
    assert chain.lengths.tolist() == pytest.approx([1.0, 0.5])
    assert chain.build().fk(np.zeros(2))[:2] == pytest.approx((1.5, 0.0))


def test_a_zero_axis_is_not_called_prismatic(tmp_path: Path) -> None:
    path = _urdf(tmp_path, lambda t: t.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>', 1))
    with pytest.raises((NotPlanarError, ChainFileError)) as info:
        load_chain(str(path), tip="tip")
    assert "prismatic" not in str(info.value)


def test_huge_urdf_limits_warn_and_are_stated(tmp_path: Path) -> None:
    path = _urdf(
        tmp_path, lambda t: t.replace('lower="-2.0" upper="2.0"', 'lower="-1e7" upper="1e7"')
    )
    with pytest.warns(IKCompareWarning, match="beyond"):
        chain = load_chain(str(path), tip="tip")
    assert chain.lower[0] == pytest.approx(-math.pi) and chain.notes
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # given limits replace the rule: no warning
        chain2 = load_chain(str(path), tip="tip", limits=[(-1.0, 1.0), (0.0, 1.0)])
    assert chain2.upper.tolist() == [1.0, 1.0] and not chain2.notes


def test_limits_flag_silences_the_empty_range_rule(capsys) -> None:
    argv = ["solve", "double_pendulum_simple", "--limits=-1:1,-1:1", "--target", "0.1,0.1"]
    assert main([*argv, "--solvers", "closed_form"]) == 0
    assert "empty range" not in capsys.readouterr().err


@pytest.mark.parametrize("excess", [2e-10, 5e-10, 9.9e-10])
def test_a_branch_clipped_onto_its_limit_is_legal_and_within_the_stated_fk_bound(excess) -> None:
    """q2's exact value lies just above its upper limit 2.6: the branch is clipped onto the
    limit, stays legal, and reproduces the target within 1e-12 + reach × 1e-9."""
    from ikcompare.cases import Case, run_case
    from ikcompare.models.tolerances import branch_fk_tol

    chain = load_chain("rr_limited")
    model = chain.build()
    target = model.fk(np.array([0.4, 2.6 + excess]))[:2]
    sol = closed_form.solve(chain, target, model=model)
    branch = next(b for b in sol.branches if b.within_limits)
    assert branch.q[1] == 2.6  # clipped onto the limit
    assert branch.fk_error <= branch_fk_tol(chain.reach)
    case = Case("clipped", "rr_limited", tuple(target), "feasible", ("elbow_down",))
    result = run_case(case)
    assert result.passed, result.failures


def test_total_iterations_of_a_solve_are_bounded() -> None:
    from ikcompare.models.exceptions import SolverError
    from ikcompare.solvers.config.resolve import resolve

    with pytest.raises(SolverError, match="iterations per solve"):
        resolve("dls[restarts=10000,max_iterations=100000]")
    assert resolve("dls[restarts=10000,max_iterations=100000,budget=5000]").loop.budget == 5000


def test_a_report_too_large_for_memory_is_refused_before_any_work(tmp_path: Path, capsys) -> None:
    out = tmp_path / "big"
    assert main(["report", "rr", "--targets", "100000", "--out", str(out)]) == 2
    assert "result rows" in capsys.readouterr().err and not out.exists()


def test_full_circle_joints_are_judged_modulo_two_pi_and_box_joints_as_boxes() -> None:
    """On rr (both joints ±π, full circles) an angle past π is the same pose: success, and q is
    reported normalised. On rr_limited q2 in [0.1, 2.6] is a box: past its limit is outside."""
    from ikcompare.compare.verify import verify, verify_many
    from ikcompare.models.tolerances import Tolerances
    from ikcompare.solvers.core.result import IKResult

    def result(q):
        return IKResult("x", np.array(q), "converged", True, 0.0, 1, 0.0, 0.0)

    rr = load_chain("rr")
    model = rr.build()
    q_far = np.array([math.pi + 0.3, -math.pi - 0.2])
    target = model.fk(q_far)[:2]
    v = verify(model, closed_form.solve(rr, target), result(q_far), target, np.zeros(2))
    assert v.success and not v.false_success
    assert np.all((v.q >= rr.lower) & (v.q < rr.lower + 2 * math.pi))
    conv, within = verify_many(model, q_far[None, :], np.array([target]), Tolerances())
    assert conv[0] and within[0]

    lim = load_chain("rr_limited")
    lmodel = lim.build()
    q_out = np.array([math.pi + 0.3, 2.7])  # q1 wraps; q2 breaks its box
    t2 = lmodel.fk(q_out)[:2]
    v2 = verify(lmodel, closed_form.solve(lim, t2), result(q_out), t2, np.zeros(2))
    assert v2.converged and not v2.within_limits and v2.false_success
    assert v2.q[1] == 2.7 and -math.pi <= v2.q[0] < math.pi


@pytest.mark.parametrize("name", ["rp", "rr", "rr_limited", "rrr", "ur5", "double_pendulum_simple"])
def test_the_fixed_start_is_inside_the_limits_and_not_singular(name) -> None:
    """The documented fixed start: mid-range, moved off a singular pose (the stretched arm)."""
    from ikcompare.compare.verify import SINGULAR_FRACTION, default_q0, sigma_min, zero_q0
    from tests.helpers import quiet_robot

    chain = load_chain(name) if name in ("rp", "rr", "rr_limited", "rrr") else quiet_robot(name)
    q = default_q0(chain)
    assert np.all(q >= chain.lower) and np.all(q <= chain.upper)
    assert sigma_min(chain.build(), q) >= SINGULAR_FRACTION * chain.reach
    if name in ("rr", "rrr"):
        assert sigma_min(chain.build(), zero_q0(chain)) < 1e-9  # q = 0: the stretched arm


def test_unreachable_targets_state_their_distance_and_the_closest_legal_pose() -> None:
    """Against the closed form of the workspace: rr's annulus, and rr_limited's q2 >= 0.1."""
    from ikcompare.compare.nearest_legal import nearest_legal

    rr = load_chain("rr")
    near = nearest_legal(rr, rr.build(), (0.1, 0.0))
    assert near["outside_workspace"] == pytest.approx(0.2)
    assert near["closest_legal_distance"] == pytest.approx(0.2, abs=1e-7)  # folded: r = 0.3
    lim = load_chain("rr_limited")
    far = nearest_legal(lim, lim.build(), (2.5, 0.0))
    reach = math.hypot(1.0 + 0.7 * math.cos(0.1), 0.7 * math.sin(0.1))
    assert far["outside_workspace"] == pytest.approx(0.8)
    assert far["closest_legal_distance"] == pytest.approx(2.5 - reach, abs=1e-7)
    q = np.array(far["closest_legal_q"])
    assert np.all(q >= lim.lower) and np.all(q <= lim.upper)
    ok = nearest_legal(lim, lim.build(), lim.build().fk(np.array([0.3, 1.0]))[:2])
    assert ok["outside_workspace"] == 0.0 and ok["closest_legal_distance"] < 1e-7


def test_a_continuous_urdf_joint_is_a_full_circle_revolute_joint(tmp_path: Path) -> None:
    import re

    path = _urdf(
        tmp_path,
        lambda t: re.sub(
            r'type="revolute"(.*?)<limit lower="[^"]*" upper="[^"]*"',
            r'type="continuous"\1<limit',
            t,
            count=1,
            flags=re.S,
        ),
    )
    assert 'type="continuous"' in path.read_text()
    chain = load_chain(str(path), tip="tip")
    assert chain.lower[0] == pytest.approx(-math.pi) and chain.full_circle[0]
    assert any("continuous" in n for n in chain.notes)
    model = chain.build()
    assert model.nq == 2  # one coordinate per joint, not (cos, sin)
    ref = make_chain("ref", "RR", [1.0, 0.5]).build()
    for q in ([0.3, 1.0], [3.0, -1.2]):
        assert model.fk(np.array(q))[:2] == pytest.approx(ref.fk(np.array(q))[:2], abs=1e-12)
