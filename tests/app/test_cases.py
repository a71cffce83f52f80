"""``ikcompare cases``: anything that stops a case from being set up is exit 2, before any runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from ikcompare.cases import builtin_cases, parse_cases, prepare_case, run_case
from ikcompare.cli.main import main
from ikcompare.models.exceptions import CaseFileError
from ikcompare.models.tolerances import Tolerances

GOOD = """[[case]]
name = "ok"
chain = "rr"
limits = [[-3.1416, 3.1416], [0.1, 2.6]]
target = [1.2, 0.4]
expect_class = "feasible"
expect_branches = ["elbow_down"]
"""


@pytest.mark.parametrize(
    "flags",
    [
        ["--tol", "-1"],
        ["--restarts", "-1"],
        ["--damping", "bogus"],
        ["--qp-solver", "nosuch"],
        ["--time-limit", "nan"],
        ["--max-iterations", "0"],
        ["--step-max", "-2"],
        ["--damping-value", "inf"],
        ["--success-tol", "-1"],
    ],
)
def test_a_bad_solver_flag_is_exit_2_before_any_case_runs(capsys, flags: list[str]) -> None:
    assert main(["cases", "--builtin", *flags]) == 2
    out, err = capsys.readouterr()
    assert out == ""  # no case ran, no table
    assert err.startswith("ikcompare: error:") and err.count("\n") == 1
    assert "case '" not in err  # the flag is at fault, not a case


@pytest.mark.parametrize(
    "extra, fragment",
    [
        ("q0 = [0.1]\n", "q0 has 1 values"),
        ("q0 = [0.1, 0.2, 0.3]\n", "q0 has 3 values"),
        ('solvers = ["dls[tol=-1]"]\nrequire_success = []\n', "tol = -1"),
        ('solvers = ["nosuch"]\nrequire_success = []\n', "unknown solver 'nosuch'"),
    ],
)
def test_a_case_that_cannot_be_set_up_is_exit_2_naming_it(
    tmp_path: Path, capsys, extra: str, fragment: str
) -> None:
    file = tmp_path / "c.toml"
    file.write_text(GOOD + GOOD.replace('"ok"', '"bad"') + extra)
    assert main(["cases", str(file)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "case 'bad'" in err and fragment in err


def test_a_case_target_with_a_huge_angle_is_bad_input_naming_file_case_and_key() -> None:
    text = GOOD.replace("target = [1.2, 0.4]", "target = [1.2, 0.4, 1e300]")
    with pytest.raises(CaseFileError, match=r"x.toml: case 1 \('ok'\): target = .*1e\+06 rad"):
        parse_cases(text, "x.toml")


def test_prepare_case_raises_a_case_error() -> None:
    (case,) = parse_cases(GOOD + "q0 = [1.0]\n", "x.toml")
    with pytest.raises(CaseFileError, match=r"case 'ok'.*q0 has 1 values"):
        prepare_case(case)


def test_good_cases_still_run(tmp_path: Path, capsys) -> None:
    file = tmp_path / "c.toml"
    file.write_text(GOOD)
    assert main(["cases", str(file)]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out


def test_cases_deg_reads_the_case_files_angles_in_degrees(tmp_path: Path, capsys) -> None:
    file = tmp_path / "deg.toml"
    file.write_text(
        '[[case]]\nname = "deg"\nchain = "rrr"\nlimits = [[-150, 150], [-150, 150], [-150, 150]]\n'
        'target = [1.2, 0.6, 30]\nexpect_class = "feasible"\n'
        'expect_branches = ["elbow_down", "elbow_up"]\nq0 = [10, 20, 30]\n'
    )
    assert main(["cases", str(file), "--deg"]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out
    assert main(["cases", str(file)]) == 2  # in radians the limits span more than 10 turns


def test_cases_success_tolerance_changes_the_verdict() -> None:
    case = next(c for c in builtin_cases() if c.expect_class == "feasible")
    strict = run_case(case, {"tol": 1e-3})
    assert not strict.passed  # dls_restarts stops at 1e-3: no verified success at 1e-6
    assert any("required success missing" in f for f in strict.failures)
    assert run_case(case, {"tol": 1e-3}, Tolerances(success=1e-2)).passed
