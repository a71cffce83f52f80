"""The examples run (they are documentation that must not rot)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path: Path) -> None:
    proc = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "target" in proc.stdout


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 2


def test_readme_python_blocks_run() -> None:
    """The README's Python blocks, run in order in one namespace, as a reader would."""
    import re

    text = (Path(__file__).parents[2] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2
    proc = subprocess.run(
        [sys.executable, "-c", "\n".join(blocks)], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert "feasible" in proc.stdout and "batch" in proc.stdout
