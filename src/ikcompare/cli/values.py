"""Parsing of the command line's value formats: targets, q0, lengths and limits.

Numbers may be written as floats or as multiples of π: ``pi``, ``-pi``,
``2pi``, ``pi/2``, ``-3*pi/4``.
"""

from __future__ import annotations

import math

from ikcompare.models.exceptions import IKCompareError
from ikcompare.models.numbers import number_from_text


class ArgumentError(IKCompareError, ValueError):
    """A command-line value is malformed."""


def parse_number(text: str, what: str) -> float:
    """A float or a multiple of π (:mod:`ikcompare.models.numbers`); ArgumentError else."""
    try:
        return number_from_text(text)
    except ValueError as exc:
        raise ArgumentError(f"{what}: {exc}") from None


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
