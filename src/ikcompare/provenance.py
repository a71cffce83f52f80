"""Provenance of a run: ikcompare and dependency versions, machine, date, command."""

from __future__ import annotations

import datetime as dt
import importlib.metadata
import os
import platform
import shlex
import sys

PACKAGES = ("pin", "example-robot-data", "qpsolvers", "osqp", "numpy", "matplotlib")


def cpu_name() -> str:
    """The CPU model name (from /proc/cpuinfo where it exists)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def versions() -> dict[str, str]:
    """Installed versions of the core dependencies."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance(argv: list[str] | None = None) -> dict[str, object]:
    """Everything a report states about how it was made."""
    from ikcompare import __version__

    return {
        "ikcompare": __version__,
        "date": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": versions(),
        "command": "ikcompare " + shlex.join(argv if argv is not None else sys.argv[1:]),
    }


def provenance_lines(prov: dict[str, object]) -> list[str]:
    """Human-readable provenance lines."""
    v = prov["versions"]
    deps = ", ".join(f"{k} {val}" for k, val in v.items()) if isinstance(v, dict) else str(v)
    return [
        f"ikcompare {prov['ikcompare']}, {prov['date']}",
        f"CPU: {prov['cpu']} ({prov['cores']} cores), Python {prov['python']}",
        f"versions: {deps}",
        f"command: `{prov['command']}`",
    ]
