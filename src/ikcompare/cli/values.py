"""Parsing of the command line's value formats: targets, q0, lengths and limits.

Numbers may be written as floats or as multiples of π: ``pi``, ``-pi``,
``2pi``, ``pi/2``, ``-3*pi/4``.
"""

from __future__ import annotations

import math
import re

from ikcompare.models.exceptions import IKCompareError

_PI = re.compile(r"^([+-]?)(\d*\.?\d*)\*?pi(?:/(\d+(?:\.\d*)?))?$")


class ArgumentError(IKCompareError, ValueError):
    """A command-line value is malformed."""


def parse_number(text: str, what: str) -> float:
    """A float or a multiple of π; raise :class:`ArgumentError` naming ``what``."""
    s = text.strip().lower()
    try:
        return float(s)
    except ValueError:
        pass
    m = _PI.match(s)
    if m:
        sign = -1.0 if m.group(1) == "-" else 1.0
        factor = float(m.group(2)) if m.group(2) not in ("", ".") else 1.0
        div = float(m.group(3)) if m.group(3) else 1.0
        if div == 0.0:
            raise ArgumentError(f"{what}: {text!r} divides by zero (expected e.g. pi/2)")
        return sign * factor * math.pi / div
    raise ArgumentError(f"{what}: {text!r} is not a number (expected e.g. 1.2, -0.5, pi/2)")


def parse_list(text: str, what: str) -> list[float]:
    """Comma-separated finite numbers."""
    parts = [p for p in text.split(",")]
    if not text.strip() or any(not p.strip() for p in parts):
        raise ArgumentError(f"{what}: {text!r} is not a comma-separated list of numbers")
    out = [parse_number(p, what) for p in parts]
    for p, v in zip(parts, out, strict=True):
        if not math.isfinite(v):
            raise ArgumentError(f"{what}: {p.strip()!r} is not a finite number")
    return out


def parse_limits(text: str) -> list[tuple[float, float]]:
    """``lo:hi,lo:hi,...`` (one pair per joint, in order)."""
    out = []
    for part in text.split(","):
        bits = part.split(":")
        if len(bits) != 2:
            raise ArgumentError(
                f"--limits: {part!r} is not lo:hi (expected one lo:hi per joint, "
                "e.g. --limits=-3.1416:3.1416,0.1:2.6)"
            )
        pair = (parse_number(bits[0], "--limits"), parse_number(bits[1], "--limits"))
        if not all(math.isfinite(v) for v in pair):
            raise ArgumentError(f"--limits: {part!r} must be finite numbers lo:hi")
        out.append(pair)
    return out
