"""Numbers as expressions (``pi/2``, ``-5*pi/6``) in chain, case and study files, as on the CLI."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ikcompare.cases import parse_cases, prepare_case
from ikcompare.compare.study import parse_study
from ikcompare.models import load_chain
from ikcompare.models.exceptions import ChainFileError
from ikcompare.models.numbers import finite_number, number_from_text


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1.2", 1.2),
        ("-0.5", -0.5),
        ("pi", math.pi),
        ("-pi", -math.pi),
        ("pi/2", math.pi / 2),
        ("-5*pi/6", -5 * math.pi / 6),
        ("2pi", 2 * math.pi),
        ("3*pi/4", 0.75 * math.pi),
    ],
)
def test_expressions_have_their_value(text: str, value: float) -> None:
    assert number_from_text(text) == pytest.approx(value, rel=1e-15)
    assert finite_number(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("bad", ["pie", "pi/0", "1e999", "nan", "", True, None, [1.0]])
def test_what_is_not_a_finite_number(bad) -> None:
    assert finite_number(bad) is None


def test_a_chain_file_takes_expressions(tmp_path: Path) -> None:
    file = tmp_path / "c.toml"
    file.write_text(
        '[[joint]]\nlength = 1.0\nlimits = ["-pi", "pi"]\n'
        '[[joint]]\nlength = 0.7\nlimits = ["-5*pi/6", "pi/2"]\n'
    )
    chain = load_chain(str(file))
    assert chain.lower.tolist() == pytest.approx([-math.pi, -5 * math.pi / 6])
    assert chain.upper.tolist() == pytest.approx([math.pi, math.pi / 2])
    file.write_text('[[joint]]\nlength = 1.0\nlimits = ["-pi", "bogus"]\n[[joint]]\nlength = 1\n')
    with pytest.raises(ChainFileError, match=r"pi/2"):
        load_chain(str(file))


def test_case_and_study_files_take_expressions(tmp_path: Path) -> None:
    (case,) = parse_cases(
        '[[case]]\nname = "c"\nchain = "rr"\nlimits = [["-pi", "pi"], [0.1, "5*pi/6"]]\n'
        'target = [1.2, 0.4]\nexpect_class = "feasible"\nexpect_branches = ["elbow_down"]\n'
        'q0 = ["pi/4", "pi/6"]\n',
        "c.toml",
    )
    assert [v for p in case.limits for v in p] == pytest.approx(
        [-math.pi, math.pi, 0.1, 5 * math.pi / 6]
    )
    assert prepare_case(case).q0.tolist() == pytest.approx([math.pi / 4, math.pi / 6])
    spec = parse_study(
        b'[study]\nname = "s"\nchain = "rr"\nlimits = [["-pi", "pi"], [0.1, "5*pi/6"]]\n',
        "s.toml",
        tmp_path,
    )
    assert spec.chain.upper.tolist() == pytest.approx([math.pi, 5 * math.pi / 6])
