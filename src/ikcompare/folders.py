"""Report folders: the one rule for their names, and which folders a report may replace.

A report's name becomes a folder under the output folder, whatever it comes from
(``--name``, a study file's ``name``, a chain file's stem, the committed set), so
every name passes :func:`check_name`: 1 to 64 letters, digits, ``_``, ``-`` or
``.``, not starting with ``.``. No such name can be empty, ``.``, ``..``, hold a
separator or a control character, so the report lands strictly inside the output
folder.

A report only replaces a folder that ikcompare wrote (:func:`check_replaceable`):
one that does not exist, an empty one, a report folder (marked by its ``run.json``,
with no folder inside it), or, for a suite, a suite folder (marked by a
``summary.json`` that lists its ``parts``) holding nothing but its parts and pages.
Anything else is refused before any work.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from ikcompare.models.exceptions import ReportFolderError

#: What a report name may be (``docs/CLI.md``).
NAME_RULE = "1 to 64 letters, digits, '_', '-' or '.', not starting with '.'"
_NAME = re.compile(r"[A-Za-z0-9_\-][A-Za-z0-9_.\-]{0,63}")
#: The file that marks a report folder.
REPORT_MARK = "run.json"
#: The file that marks a suite folder (its ``parts`` key).
SUITE_MARK = "summary.json"


def check_name(name: object, source: str) -> str:
    """``name`` if it is a valid report name, else :class:`ReportFolderError` naming ``source``.

    Args:
        name: The candidate name.
        source: Where it comes from, for the message (``--name``, ``s.toml: [study] name``).
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ReportFolderError(f"{source} {name!r}: expected {NAME_RULE}", value=name)
    return name


def is_report(folder: Path) -> bool:
    """Whether ``folder`` is a report folder ikcompare wrote (``run.json``, no sub-folder)."""
    return (folder / REPORT_MARK).is_file() and not any(p.is_dir() for p in folder.iterdir())


def is_suite(folder: Path) -> bool:
    """Whether ``folder`` is a suite folder: ``summary.json`` lists its parts, each a report."""
    try:
        doc = json.loads((folder / SUITE_MARK).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if not isinstance(doc, dict) or not isinstance(doc.get("parts"), dict):
        return False
    return all(is_report(p) for p in folder.iterdir() if p.is_dir())


def check_replaceable(folder: Path, suite: bool = False) -> None:
    """Refuse (:class:`ReportFolderError`) to write a report (or a suite) into ``folder``.

    Allowed: a folder that does not exist, an empty one, a report folder, and for
    ``suite`` a suite folder. Refused: a link, a file, any other folder (it may hold
    a user's files, or other reports).
    """
    folder = Path(folder)
    what = "suite" if suite else "report"
    if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
        raise ReportFolderError(
            f"{folder}: exists and is not a folder ikcompare wrote; not replaced "
            "(choose another --name or --out)",
            value=str(folder),
        )
    if not folder.exists() or not any(folder.iterdir()):
        return
    if is_report(folder) if not suite else is_suite(folder):
        return
    holds = any((p / REPORT_MARK).is_file() for p in folder.iterdir() if p.is_dir())
    why = "holds other reports" if holds else f"is not a {what} folder (no {REPORT_MARK})"
    raise ReportFolderError(
        f"{folder}: {why}; the {what} would replace it, so it is left untouched "
        "(choose another --name or --out)",
        value=str(folder),
    )


def inside(out: Path, *names: str) -> Path:
    """``out/names...``, each name checked: the folder lies strictly inside ``out``."""
    folder = Path(out)
    for name in names:
        folder = folder / check_name(name, "report name")
    return folder
