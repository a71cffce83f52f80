"""Solver spec strings: ``NAME`` or ``NAME[key=value,...]``, and comma lists of them.

``qp[backend=daqp]``, ``dls[damping=fixed,restarts=5]``; in a list, commas
inside brackets belong to the spec: ``qp[backend=daqp],dls`` is two specs.
Keys and values are kept as text here; :mod:`solver_config` types them.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from ikcompare.models.exceptions import SolverError

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_:.\-]*$")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: Longest spec string accepted (characters).
MAX_SPEC = 500
#: Most specs in one list.
MAX_SPECS = 100


@dataclass(frozen=True)
class SolverSpec:
    """A parsed spec string.

    Attributes:
        text: The spec as given (stripped).
        name: The preset name.
        keys: ``(key, value text)`` pairs in the order given.
    """

    text: str
    name: str
    keys: tuple[tuple[str, str], ...] = ()


def parse_spec(text: str) -> SolverSpec:
    """Parse one spec; :class:`SolverError` names what is malformed."""
    if not isinstance(text, str):
        raise SolverError(f"solver spec {text!r}: expected a string NAME[key=value,...]")
    s = text.strip()
    if len(s) > MAX_SPEC:
        raise SolverError(f"solver spec of {len(s)} characters: expected at most {MAX_SPEC}")
    if "[" not in s and "]" not in s:
        if not _NAME.match(s):
            raise SolverError(f"solver spec {text!r}: expected NAME or NAME[key=value,...]")
        return SolverSpec(s, s)
    if s.count("[") != 1 or s.count("]") != 1 or not s.endswith("]") or s.index("[") == 0:
        raise SolverError(f"solver spec {text!r}: expected NAME[key=value,...]")
    name, body = s[:-1].split("[", 1)
    name = name.strip()
    if not _NAME.match(name):
        raise SolverError(f"solver spec {text!r}: {name!r} is not a solver name")
    keys: list[tuple[str, str]] = []
    seen: set[str] = set()
    for part in body.split(","):
        if not part.strip():
            raise SolverError(f"solver spec {text!r}: empty option (expected key=value)")
        if "=" not in part:
            raise SolverError(f"solver spec {text!r}: option {part.strip()!r} is not key=value")
        key, value = (v.strip() for v in part.split("=", 1))
        if not _KEY.match(key):
            raise SolverError(f"solver spec {text!r}: {key!r} is not an option name")
        if key in seen:
            raise SolverError(f"solver spec {text!r}: option {key!r} is given twice")
        if not value:
            raise SolverError(f"solver spec {text!r}: option {key!r} has no value")
        seen.add(key)
        keys.append((key, value))
    return SolverSpec(s, name, tuple(keys))


def split_specs(text: str) -> list[str]:
    """Split a comma list of specs, keeping commas inside brackets."""
    out: list[str] = []
    depth = 0
    current = ""
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
            if depth < 0:
                raise SolverError(f"solver list {text!r}: ']' without '['")
        if ch == "," and depth == 0:
            out.append(current.strip())
            current = ""
        else:
            current += ch
    if depth:
        raise SolverError(f"solver list {text!r}: '[' without ']'")
    out.append(current.strip())
    if any(not s for s in out):
        raise SolverError(f"solver list {text!r}: an empty entry (expected NAME,NAME[k=v],...)")
    return list(check_spec_list(out, "solver list"))


def check_spec_list(specs: Sequence[object], where: str) -> tuple[str, ...]:
    """``specs`` if at most :data:`MAX_SPECS` distinct, well-formed spec strings; else SolverError.

    The one bound on a list of solvers, wherever it comes from (``--solvers``, a study
    or case file, the API).
    """
    if isinstance(specs, str) or not isinstance(specs, Sequence):
        raise SolverError(f"{where} {specs!r}: expected a list of solver specs", value=specs)
    if len(specs) > MAX_SPECS:
        raise SolverError(
            f"{where} of {len(specs)} entries: expected at most {MAX_SPECS}", value=len(specs)
        )
    seen: set[object] = set()
    for spec in specs:
        parse_spec(spec)  # type: ignore[arg-type]  # a string of at most MAX_SPEC characters
        if spec in seen:  # its rows would be one solver's twice, under one name
            raise SolverError(f"{where}: solver {spec!r} is given twice", value=spec)
        seen.add(spec)
    return tuple(specs)  # type: ignore[arg-type]
