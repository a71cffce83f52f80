"""Strict reading of TOML input files: typed fields, unknown keys refused, one clear message.

Every reader raises the file kind's own error (:class:`ChainFileError`,
:class:`CaseFileError`) naming the file, the table, the key, the value and what
was expected. A file that is not UTF-8, not TOML or nested deeper than Python
can parse is refused the same way.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable
from typing import Any

from ikcompare.models.exceptions import ChainFileError
from ikcompare.models.numbers import FORMS, finite_number

#: Largest TOML file read [bytes]: chain and case files are small.
MAX_BYTES = 10_000_000
#: Longest name or title [characters] (:meth:`Fields.label`): one line of a table or heading.
LABEL_MAX = 200


def parse_toml(data: bytes, source: str, error: type[ChainFileError], kind: str) -> dict[str, Any]:
    """The document of ``data``; ``error`` when it is too large, not UTF-8 or not TOML."""
    if len(data) > MAX_BYTES:
        raise error(f"{kind} {source!r} is {len(data)} bytes; expected at most {MAX_BYTES}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{kind} {source!r} is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{kind} {source!r} is not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{kind} {source!r} is nested too deeply to be a {kind}") from None


def shortened(text: str, most: int = 40) -> str:
    """``text``, or its first ``most`` characters and "..." (a value quoted in a message)."""
    return text if len(text) <= most else text[:most] + "..."


class Fields:
    """Typed access to one TOML table, with its place in the file for messages."""

    def __init__(self, table: Any, where: str, error: type[ChainFileError]) -> None:
        """``table`` must be a TOML table; ``where`` names it (``file: case 2 ('x')``)."""
        if not isinstance(table, dict):
            raise error(f"{where}: expected a table, got {table!r}")
        self.table, self.where, self.error = table, where, error

    def fail(self, key: str, expected: str) -> ChainFileError:
        """The error for ``key``'s value."""
        return self.error(f"{self.where}: {key} = {self.table.get(key)!r}: expected {expected}")

    def allow(self, keys: Iterable[str]) -> None:
        """Refuse keys other than ``keys`` (a typo is an error, never ignored)."""
        allowed = set(keys)
        unknown = sorted(set(self.table) - allowed)
        if unknown:
            raise self.error(
                f"{self.where}: unknown key{'s' if len(unknown) > 1 else ''} "
                f"{', '.join(map(repr, unknown))}; expected some of {', '.join(sorted(allowed))}"
            )

    def has(self, key: str) -> bool:
        """Whether ``key`` is present."""
        return key in self.table

    def require(self, key: str) -> None:
        """Refuse a missing ``key``."""
        if key not in self.table:
            raise self.error(f"{self.where}: missing {key!r}")

    def string(self, key: str, default: str | None = None, choices: tuple[str, ...] = ()) -> str:
        """A string (one of ``choices`` if given)."""
        if key not in self.table:
            if default is None:
                raise self.error(f"{self.where}: missing {key!r}")
            return default
        v = self.table[key]
        if not isinstance(v, str) or (choices and v not in choices):
            raise self.fail(key, f"one of {', '.join(choices)}" if choices else "a string")
        return v

    def label(self, key: str, default: str | None = None) -> str:
        """A string shown on one line (a name, a title), at most :data:`LABEL_MAX` characters.

        A line break (any that ``str.splitlines`` splits at) is refused; the message quotes
        a long value cut short.
        """
        v = self.string(key, default)
        if len(v) > LABEL_MAX or "".join(v.splitlines()) != v:
            raise self.error(
                f"{self.where}: {key} {shortened(v)!r} ({len(v)} characters): expected one line "
                f"of at most {LABEL_MAX} characters"
            )
        return v

    def boolean(self, key: str) -> bool | None:
        """``true`` or ``false`` (None if absent)."""
        if key not in self.table:
            return None
        v = self.table[key]
        if not isinstance(v, bool):
            raise self.fail(key, "true or false")
        return v

    def number(self, key: str) -> float | None:
        """A finite number (None if absent)."""
        if key not in self.table:
            return None
        v = finite_number(self.table[key])
        if v is None:
            raise self.fail(key, f"a finite number ({FORMS})")
        return v

    def numbers(self, key: str, n: int | None = None) -> tuple[float, ...] | None:
        """A list of finite numbers (of length ``n`` if given; None if absent)."""
        if key not in self.table:
            return None
        v = self.table[key]
        vals = [finite_number(x) for x in v] if isinstance(v, list) else [None]
        if None in vals or (n is not None and len(vals) != n):
            raise self.fail(key, f"a list of {n or 'finite'} {'finite ' if n else ''}numbers")
        return tuple(float(x) for x in vals)  # type: ignore[arg-type]

    def pair(self, key: str) -> tuple[float, float] | None:
        """``[lower, upper]``: two finite numbers (None if absent)."""
        if key not in self.table:
            return None
        v = self.table[key]
        vals = [finite_number(x) for x in v] if isinstance(v, list) and len(v) == 2 else [None]
        if None in vals:
            raise self.fail(key, f"[lower, upper], two finite numbers ({FORMS})")
        return float(vals[0]), float(vals[1])  # type: ignore[arg-type]

    def strings(self, key: str) -> tuple[str, ...] | None:
        """A list of strings (None if absent)."""
        if key not in self.table:
            return None
        v = self.table[key]
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self.fail(key, 'a list of strings, e.g. ["a", "b"]')
        return tuple(v)

    def pairs(self, key: str) -> tuple[tuple[float, float], ...] | None:
        """A list of ``[lo, hi]`` pairs of finite numbers (None if absent)."""
        if key not in self.table:
            return None
        v = self.table[key]
        ok = isinstance(v, list) and all(isinstance(p, list) and len(p) == 2 for p in v)
        vals = [[finite_number(x) for x in p] for p in v] if ok else [[None]]
        if any(None in p for p in vals):
            raise self.fail(key, f"a list of [lower, upper] pairs of numbers ({FORMS})")
        return tuple((float(p[0]), float(p[1])) for p in vals)  # type: ignore[arg-type]
