"""The installed layout: models/ and solvers/ as ikcompare.models and ikcompare.solvers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(not (ROOT / "pyproject.toml").is_file(), reason="needs the source tree")
def test_non_editable_install_imports_from_the_repository_root(tmp_path: Path) -> None:
    """After ``pip install .``, ``import ikcompare.solvers`` works from the repo root."""
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
         "--disable-pip-version-check", "--target", str(target), str(ROOT)],
        check=True, capture_output=True,
    )  # fmt: skip
    code = (
        "import ikcompare.solvers, ikcompare.models, ikcompare.cli.main as m, ikcompare; "
        "print(ikcompare.__file__)"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().startswith(str(target))
