"""Every code block of the README and docs/ works as written.

TOML blocks are parsed by the parser of their kind (case, study or chain file) and set
up; Python blocks run; each ``ikcompare`` command runs (reports into a temporary folder).
The commands that regenerate the committed sets, and ``bench`` at its default sizes, are
parsed and then run at small sizes: running them as written takes minutes.
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import pytest

from ikcompare.cases import parse_cases, prepare_case
from ikcompare.cli.main import build_parser, join_negative_values, main, value_options
from ikcompare.compare.study import parse_study
from ikcompare.models import load_chain

ROOT = Path(__file__).parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks(lang: str) -> list[tuple[str, str]]:
    """``(where, text)`` of every fenced block of ``lang`` in the docs."""
    out = []
    for doc in DOCS:
        text = doc.read_text()
        for m in _FENCE.finditer(text):
            if m.group(1) == lang:
                line = text[: m.start()].count("\n") + 1
                out.append((f"{doc.name}:{line}", m.group(2)))
    return out


def commands() -> list[tuple[str, list[str]]]:
    """Every ``ikcompare ...`` line of the bash blocks (continuations joined)."""
    out = []
    for where, text in blocks("bash"):
        for line in text.replace("\\\n", " ").splitlines():
            if line.strip().startswith("ikcompare "):
                out.append((where, shlex.split(line, comments=True)[1:]))
    return out


def test_the_docs_have_blocks_of_every_kind() -> None:
    assert len(blocks("toml")) >= 5 and len(blocks("python")) >= 2 and len(commands()) >= 10


@pytest.mark.parametrize(("where", "text"), blocks("toml"), ids=lambda v: str(v)[:24])
def test_every_toml_block_parses_and_sets_up(tmp_path: Path, where: str, text: str) -> None:
    doc = tomllib.loads(text)
    if "case" in doc:
        for case in parse_cases(text, where):
            prepare_case(case)
    elif "study" in doc:
        parse_study(text.encode(), where, tmp_path)
    else:
        file = tmp_path / "chain.toml"
        file.write_text(text)
        assert load_chain(str(file)).n == len(doc["joint"])


@pytest.mark.parametrize("doc", sorted({w.split(":")[0] for w, _ in blocks("python")}))
def test_every_python_block_runs(doc: str, capsys) -> None:
    """A file's blocks run in order in one namespace (a later block uses an earlier one's names)."""
    space: dict[str, object] = {}
    for where, text in blocks("python"):
        if where.startswith(doc + ":"):
            exec(compile(text, where, "exec"), space)


#: Committed sets and full-size benchmarks: parsed as written, run at small sizes.
SMALL = {
    "report": ["--targets", "4", "--grid", "2", "--workers", "1"],
    "bench": ["--targets", "200", "--scalar-targets", "3"],
}


def _heavy(argv: list[str]) -> bool:
    if argv[0] == "bench":
        return "--targets" not in argv
    if argv[0] == "report":
        chains = [a for a in argv[1:] if not a.startswith("-")]
        return not chains or "--set" in argv or "my_study.toml" in argv
    return False


@pytest.mark.parametrize(("where", "argv"), commands(), ids=lambda v: " ".join(v)[:40])
def test_every_command_runs(tmp_path: Path, monkeypatch, capsys, where: str, argv: list[str]):
    parser = build_parser()
    parser.parse_args(join_negative_values(argv, value_options(parser)))  # as written
    monkeypatch.chdir(tmp_path)
    if "my_study.toml" in argv:  # the study of docs/CASES.md
        (study,) = [t for _, t in blocks("toml") if "[study]" in t]
        (tmp_path / "my_study.toml").write_text(study)
    run = list(argv)
    if _heavy(argv):
        run += SMALL[argv[0]]
        if "--set" in run:
            run[run.index("--set") + 1] = "default"  # the extended set takes minutes
    if run[0] == "report":
        run = [a for a in run if a != "/tmp/r"]
        if "--out" in run:
            run.remove("--out")
        run += ["--out", str(tmp_path / "out")]
    assert main(run) == 0, capsys.readouterr().err
