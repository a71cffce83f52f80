"""Typed option dataclasses: their keys, value parsing from spec strings, validation.

Every option dataclass of a solver (:class:`~ikcompare.solvers.core.loop_options.LoopOptions`,
a method's options) is a frozen dataclass whose fields are ``bool``, ``int``,
``float`` or ``str``. A field may declare its valid choices
(``metadata={"choices": (...)}``) and its lower bound (``metadata={"min": x}``).
This module turns the text of a spec string (``restarts=5``) into the field's
type, and validates values, raising :class:`SolverError` that names the key,
the value and what was expected.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from functools import cache
from typing import Any

from ikcompare.models.exceptions import SolverError

_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")


@cache
def field_types(cls: Any) -> dict[str, type]:
    """Field name → Python type (``bool``, ``int``, ``float`` or ``str``) of dataclass ``cls``."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def field_meta(cls: Any, name: str) -> dict[str, Any]:
    """The metadata of field ``name`` of dataclass ``cls``."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return dict(f.metadata)
    raise KeyError(name)


def _expected(typ: type, meta: dict[str, Any]) -> str:
    if "choices" in meta:
        return "one of " + ", ".join(meta["choices"])
    if typ is bool:
        return "true or false"
    if typ is int:
        top = f" and <= {meta['max']}" if "max" in meta else ""
        return f"an integer >= {meta.get('min', 0)}{top}"
    low = meta.get("min")
    parts = ["> 0"] if meta.get("positive") else [f">= {low:g}"] if low is not None else []
    if "max" in meta:
        parts.append(f"<= {meta['max']:g}")
    finite = not meta.get("inf", True) or "max" in meta
    text = "a finite number" if finite else "a number"
    return (
        text + (" " + " and ".join(parts) if parts else "") + ("" if finite else " (inf allowed)")
    )


def parse_value(cls: type, name: str, text: str, where: str) -> object:
    """The value of option ``name`` written as ``text`` in a spec string, typed."""
    typ = field_types(cls)[name]
    meta = field_meta(cls, name)
    s = text.strip()
    value: object
    try:
        if typ is bool:
            low = s.lower()
            if low not in _TRUE + _FALSE:
                raise ValueError(s)
            value = low in _TRUE
        elif typ is int:
            value = int(s)
        elif typ is float:
            value = float(s)
        else:
            value = s
    except ValueError:
        raise SolverError(
            f"{where}: {name} = {text!r}: expected {_expected(typ, meta)}", value=text
        ) from None
    check_value(cls, name, value, where)
    return value


def check_value(cls: type, name: str, value: object, where: str) -> None:
    """Raise :class:`SolverError` unless ``value`` is valid for option ``name``."""
    typ = field_types(cls)[name]
    meta = field_meta(cls, name)
    bad = False
    if typ is bool:
        bad = not isinstance(value, bool)
    elif typ is int:
        bad = isinstance(value, bool) or not isinstance(value, int)
        bad = bad or value < meta.get("min", 0)
        bad = bad or ("max" in meta and value > meta["max"])
    elif typ is float:
        bad = isinstance(value, bool) or not isinstance(value, (int, float))
        if not bad:
            v = float(value)  # type: ignore[arg-type]
            bad = math.isnan(v) or v < meta.get("min", -math.inf)
            bad = bad or (meta.get("positive", False) and v <= 0.0)
            bad = bad or (not meta.get("inf", True) and math.isinf(v))
            bad = bad or ("max" in meta and v > meta["max"])
    else:
        bad = not isinstance(value, str) or ("choices" in meta and value not in meta["choices"])
    if bad:
        raise SolverError(
            f"{where}: {name} = {value!r}: expected {_expected(typ, meta)}", value=value
        )


def validate(obj: object, where: str) -> None:
    """Check every field of dataclass instance ``obj``."""
    cls: Any = type(obj)
    for name in field_types(cls):
        check_value(cls, name, getattr(obj, name), where)


def to_json_value(value: object) -> object:
    """A JSON-ready option value (infinite floats as the string ``"inf"``)."""
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value
