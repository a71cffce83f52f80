r"""Numbers written as text: a float or a multiple of π.

``1.2``, ``pi``, ``-pi``, ``2pi``, ``pi/2``, ``-5*pi/6``: on the command line and in
chain, case and study files alike.
"""

from __future__ import annotations

import math
import re
from typing import Any

_PI = re.compile(r"^([+-]?)(\d*\.?\d*)\*?pi(?:/(\d+(?:\.\d*)?))?$")
#: How a number may be written, for messages.
FORMS = "e.g. 1.2, -0.5, pi, -pi/2, 3*pi/4"


def number_from_text(text: str) -> float:
    """The value of ``text``; :class:`ValueError` with the reason if it is not a number."""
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
            raise ValueError(f"{text!r} divides by zero (expected e.g. pi/2)")
        return sign * factor * math.pi / div
    raise ValueError(f"{text!r} is not a number ({FORMS})")


def finite_number(value: Any) -> float | None:
    """``value`` (a TOML int, float or such a string) as a finite float, else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, str):
        try:
            v = number_from_text(value)
        except ValueError:
            return None
    elif isinstance(value, int | float):
        v = float(value)
    else:
        return None
    return v if math.isfinite(v) else None
