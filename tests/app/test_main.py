"""The command line's own rules: negative numbers after any flag, a closed stdout."""

from __future__ import annotations

import subprocess
import sys

import pytest

from ikcompare.cli.main import build_parser, join_negative_values, value_options

PARSER = build_parser()
OPTIONS = sorted(value_options(PARSER))
#: A command for each option (the first that has it) and the words it needs before it.
COMMANDS = {"solve": ["solve", "rr"], "report": ["report"], "cases": ["cases", "--builtin"],
            "bench": ["bench"], "chains": ["chains"], "path": ["path", "rr"]}  # fmt: skip


def _command_of(option: str) -> list[str]:
    for name, words in COMMANDS.items():
        sub = PARSER._subparsers._group_actions[0].choices[name]  # type: ignore[union-attr]
        if option in sub._option_string_actions:
            return words
    raise AssertionError(option)


def test_every_number_flag_is_found() -> None:
    for flag in ("--target", "--world", "--q0", "--lengths", "--limits", "--tol", "--seed"):
        assert flag in OPTIONS


@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("value", ["-1", "-1,0.5,0", "-0.5", "-pi/2,1", "-.5"])
def test_every_flag_takes_a_value_with_a_leading_minus(option: str, value: str, capsys) -> None:
    words = [*_command_of(option), option, value]
    try:
        args = PARSER.parse_args(join_negative_values(words, set(OPTIONS)))
    except SystemExit:  # a value of the wrong type or choice: refused, but read as the value
        err = capsys.readouterr().err
        assert "expected one argument" not in err and err.startswith("ikcompare: error:")
        return
    dest = PARSER._subparsers._group_actions[0].choices[words[0]]._option_string_actions[option]  # type: ignore[union-attr]
    assert getattr(args, dest.dest) is not None


@pytest.mark.parametrize(
    "argv",
    [["chains"], ["solve", "rr", "--target", "1.2,0.4"], ["solve", "rrr", "--target", "1,0.5"]],
)
def test_a_closed_stdout_ends_the_command_quietly_with_exit_0(argv: list[str]) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "ikcompare", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None
    proc.stdout.close()  # the reader is gone before the first line is written
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0
    assert err == b""
