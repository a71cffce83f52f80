"""Atomic writes: a file through a temporary file and a rename, with the umask's permissions.

``tempfile`` creates files 0600 and folders 0700; what the tool writes follows the
umask like any other file (:func:`umask_mode`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def umask_mode(base: int) -> int:
    """``base`` (0o666 for files, 0o777 for folders) less the process's umask."""
    mask = os.umask(0)
    os.umask(mask)
    return base & ~mask


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, umask_mode(0o666))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
