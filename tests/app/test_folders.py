"""The report-folder rule: every name from every source, and which folders a report replaces."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ikcompare.cli.main import main
from ikcompare.folders import check_name, check_replaceable
from ikcompare.models.exceptions import ReportFolderError

BAD_NAMES = ["", ".", "..", "../x", "a/b", "/abs", "a\nb", "a\x00b", ".hidden", "x" * 65, "a b"]
SMALL = ["--targets", "3", "--grid", "2", "--solvers", "dls", "--workers", "1"]
STUDY = """[study]
name = {name}
chain = "rp"
solvers = ["dls"]
legal_targets = 3
disc_targets = 3
grid = 2
basin_targets = 1
basin_grid = 2
starts = 0
"""


def _toml_string(text: str) -> str:
    return json.dumps(text)  # a JSON string is a TOML basic string (escapes included)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture
def out(tmp_path: Path) -> Path:
    """An output folder that already holds a user's files and another report."""
    out = tmp_path / "out"
    (out / "other").mkdir(parents=True)
    (out / "other" / "notes.txt").write_text("mine")
    (out / "done").mkdir()
    (out / "done" / "run.json").write_text("{}")
    return out


CHAIN = 'name = "c"\n[[joint]]\ntype = "revolute"\nlength = 1.0\n'
CHAIN += '[[joint]]\ntype = "revolute"\nlength = 0.5\n'
#: File names whose stem is a bad report name (a stem has no separator, NUL or 65 chars).
BAD_STEMS = [n for n in BAD_NAMES if n and "/" not in n and "\x00" not in n and len(n) < 65]


def _refused(tmp_path: Path, capsys, argv: list[str]) -> None:
    before = _snapshot(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "expected 1 to 64 letters" in err
    assert _snapshot(tmp_path) == before  # nothing written, nothing removed


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_bad_name_flag_is_refused_before_any_work(tmp_path: Path, out: Path, capsys, name):
    _refused(tmp_path, capsys, ["report", "rp", "--name", name, "--out", str(out), *SMALL])


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_bad_study_name_is_refused_before_any_work(tmp_path: Path, out: Path, capsys, name):
    study = tmp_path / "s.toml"
    study.write_text(STUDY.format(name=_toml_string(name)))
    _refused(tmp_path, capsys, ["report", str(study), "--out", str(out), "--workers", "1"])


@pytest.mark.parametrize("stem", BAD_STEMS)
def test_a_chain_file_stem_that_is_a_bad_name_is_refused(tmp_path: Path, out: Path, capsys, stem):
    chain = tmp_path / f"{stem}.toml"
    chain.write_text(CHAIN)
    _refused(tmp_path, capsys, ["report", str(chain), "--out", str(out), *SMALL])
    # the same chain under a good name runs
    assert main(["report", str(chain), "--name", "ok", "--out", str(out), *SMALL]) == 0
    assert (out / "ok" / "run.json").is_file() and (out / "other" / "notes.txt").is_file()


@pytest.mark.parametrize("name", BAD_NAMES)
def test_check_name_refuses_with_a_project_error(name: str) -> None:
    with pytest.raises(ReportFolderError, match="expected 1 to 64"):
        check_name(name, "report name")


@pytest.mark.parametrize("name", ["rr", "rr_limited", "rr-9f482e", "a.b", "-x", "x" * 64])
def test_good_names_pass(name: str) -> None:
    assert check_name(name, "report name") == name


def test_a_study_named_empty_exits_2_and_leaves_the_other_reports(out: Path, capsys) -> None:
    """The example of issue 17: ``name = ""`` once deleted every report in ``--out``."""
    study = out.parent / "s.toml"
    study.write_text(STUDY.format(name='""'))
    assert main(["report", str(study), "--out", str(out)]) == 2
    assert (out / "other" / "notes.txt").read_text() == "mine"
    assert (out / "done" / "run.json").is_file()


@pytest.mark.parametrize(
    "make",
    [
        lambda f: (f.mkdir(), (f / "notes.txt").write_text("mine")),  # a user's folder
        lambda f: (f.mkdir(), (f / "sub").mkdir(), (f / "sub" / "run.json").write_text("{}")),
        lambda f: f.write_text("a file"),
    ],
    ids=["user folder", "holds reports", "a file"],
)
def test_a_report_never_replaces_a_folder_it_did_not_write(out: Path, capsys, make) -> None:
    make(out / "mine")
    before = _snapshot(out)
    assert main(["report", "rp", "--name", "mine", "--out", str(out), *SMALL]) == 2
    err = capsys.readouterr().err
    assert "left untouched" in err or "not a folder ikcompare wrote" in err
    assert _snapshot(out) == before


def test_replacing_a_report_of_another_run_says_so_on_one_line(out: Path, capsys) -> None:
    assert main(["report", "rp", "--name", "r", "--out", str(out), *SMALL]) == 0
    assert "holds an earlier report" not in capsys.readouterr().err
    assert main(["report", "rp", "--name", "r", "--out", str(out), *SMALL]) == 0
    assert "holds an earlier report" not in capsys.readouterr().err  # the same run
    argv = ["report", "rp", "--name", "r", "--out", str(out), *SMALL, "--seed", "3"]
    assert main(argv) == 0
    notes = [ln for ln in capsys.readouterr().err.splitlines() if "earlier report" in ln]
    assert len(notes) == 1 and "seed" in notes[0]
    assert (out / "other" / "notes.txt").read_text() == "mine"


def test_two_reports_of_one_name_in_one_run_are_refused(tmp_path: Path, out: Path, capsys) -> None:
    study = tmp_path / "s.toml"
    study.write_text(STUDY.format(name='"same"'))
    assert main(["report", str(study), str(study), "--out", str(out)]) == 2
    assert "two reports named 'same'" in capsys.readouterr().err
    assert not (out / "same").exists()


def test_an_out_that_is_a_file_is_refused_naming_the_option(tmp_path: Path, capsys) -> None:
    """``--out`` on a file: one line naming ``--out`` and what it expects (it was the bare
    "cannot use '...': File exists" of the folder's ``mkdir``), and the file untouched."""
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    assert main(["report", "rp", "--out", str(target), *SMALL]) == 2
    err = capsys.readouterr().err
    assert f"--out {str(target)!r} is a file; expected a folder" in err
    assert len(err.strip().splitlines()) == 1 and target.read_text() == "mine"


def test_check_replaceable_accepts_what_ikcompare_wrote(tmp_path: Path) -> None:
    check_replaceable(tmp_path / "absent")
    (tmp_path / "empty").mkdir()
    check_replaceable(tmp_path / "empty")
    suite = tmp_path / "suite"
    (suite / "part").mkdir(parents=True)
    (suite / "part" / "run.json").write_text("{}")
    (suite / "summary.json").write_text(json.dumps({"name": "suite", "parts": {}}))
    check_replaceable(suite, suite=True)
    check_replaceable(suite / "part")
    with pytest.raises(ReportFolderError, match="holds other reports"):
        check_replaceable(suite)  # a plain report may not replace a suite
