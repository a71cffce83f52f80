"""Validation of IK targets and initial guesses, on every path (fast paths included).

A target is (x, y) [m] or (x, y, φ) [m, m, rad]; q0 one value per joint [rad] or [m].
Both are real, finite numbers: a string, bytes, a bool or a complex number is refused,
never read as something else (``b"12"`` is not the target (49, 50)).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Set
from typing import Any

import numpy as np

from ikcompare.models.exceptions import SolverError, TargetError

#: Largest number of targets of one batched call (memory is bounded by blocks).
MAX_BATCH = 10_000_000
#: Largest |φ| [rad] of a pose target. Float spacing near 1e6 is 1.2e-10 rad, so the
#: angle error φ − 2π·round(φ / 2π) keeps four digits below the default tolerances; an
#: angle such as 1e300 has none left, and a solver would "converge" to noise.
PHI_MAX = 1e6


def angle_in_range(values: tuple[Any, ...] | list[Any]) -> bool:
    """Whether a plain target's φ (if it has one) is within ±:data:`PHI_MAX` (NaN: no)."""
    return len(values) != 3 or -PHI_MAX <= values[2] <= PHI_MAX


#: The number types the fast paths (the kernels, the peers) take as they are; anything
#: else goes through the full validation.
_REALS = frozenset({float, int, np.float64, np.float32, np.int64, np.int32})
#: The array types whose ``tolist()`` holds Python floats or ints only (no element test).
_REAL_DTYPES = frozenset(np.dtype(t) for t in (np.float64, np.float32, np.int64, np.int32))


def plain_values(v: object) -> list[Any] | tuple[Any, ...] | None:
    """``v`` as a flat sequence of plain real numbers, or None (then the full checks run).

    A 1-D float or int array, list or tuple of :data:`_REALS` passes (an array as its
    ``tolist()``); a string, a bool, a complex number, a nested or other container does
    not. Finiteness is the caller's test (one ``math.isfinite`` of a sum).
    """
    kind = type(v)
    if kind is np.ndarray:
        if v.ndim != 1:  # type: ignore[attr-defined]
            return None
        if v.dtype in _REAL_DTYPES:  # type: ignore[attr-defined]
            return v.tolist()  # type: ignore[attr-defined]
        v = v.tolist()  # type: ignore[attr-defined]
    elif kind is not tuple and kind is not list:
        return None
    for x in v:  # type: ignore[attr-defined]
        number = type(x)
        if number not in _REALS or (number is int and abs(x) > FLOAT_MAX):
            return None  # a Python int beyond float range goes to the full checks too
    return v  # type: ignore[return-value]


#: The largest finite float64; a Python int above it has no float value.
FLOAT_MAX = float(np.finfo(np.float64).max)


#: Array kinds that hold real numbers (float, signed and unsigned integers).
REAL_KINDS = "fiu"


def target_sizes(topology: str) -> tuple[int, ...]:
    """The target lengths a chain of ``topology`` takes: poses (x, y, φ) on RRR only.

    A two-joint chain cannot place its tip at an arbitrary (x, y, φ); its targets
    are positions.
    """
    return (2, 3) if topology == "RRR" else (2,)


def real_values(values: Any, what: str, error: type[Exception]) -> tuple[float, ...]:
    """``values`` as floats, each a real number (no str, bytes, bool, complex); ``error`` else."""
    if isinstance(values, str | bytes | bytearray):  # "12" is not (1, 2)
        raise error(f"{what} {values!r} is a string; expected a sequence of numbers")
    if isinstance(values, Set | Mapping):  # no order: {0.5, 0.6} is not (x, y)
        kind = "set" if isinstance(values, Set) else "mapping"
        raise error(f"{what} {values!r} is a {kind}; expected an ordered sequence of numbers")
    arr = values if isinstance(values, np.ndarray) else None
    if arr is not None and arr.dtype.kind not in REAL_KINDS:
        raise error(f"{what} has dtype {arr.dtype}; expected real numbers")
    try:
        items = list(values)
    except TypeError as exc:
        raise error(f"{what} {values!r} is not a sequence of numbers") from exc
    for v in items:
        if isinstance(v, bool | np.bool_) or not isinstance(
            v, int | float | np.integer | np.floating
        ):
            raise error(f"{what} {values!r} holds {v!r}; expected real numbers")
        if isinstance(v, int | np.integer) and abs(int(v)) > FLOAT_MAX:
            raise error(
                f"{what} holds an integer of {int(v).bit_length()} bits, beyond the float "
                f"range (|v| <= {FLOAT_MAX:.4g}); expected a finite number"
            )
    return tuple(float(v) for v in items)


def check_target(target: Any, sizes: tuple[int, ...] = (2, 3)) -> tuple[float, ...]:
    """The target as a tuple of 2 or 3 finite floats; raise :class:`TargetError` otherwise.

    ``sizes``: the target lengths the chain takes ((2,) for a position-only chain).
    A flat sequence of plain finite reals (:func:`plain_values`) is taken as it is;
    anything else goes through every check.
    """
    plain = plain_values(target)
    if (
        plain is not None
        and len(plain) in sizes
        and math.isfinite(sum(plain))
        and angle_in_range(plain)
    ):
        return tuple(map(float, plain))
    values = real_values(target, "target", TargetError)
    if len(values) not in sizes:
        raise TargetError(
            f"target {list(values)} has {len(values)} values; expected "
            + " or ".join(SIZE_NAMES[k] for k in sizes),
            value=values,
        )
    for name, v in zip(("x", "y", "phi"), values, strict=False):
        if not math.isfinite(v):
            raise TargetError(
                f"target {name} = {v!r} must be a finite number (got target {list(values)})",
                value=values,
            )
    if not angle_in_range(values):
        raise TargetError(_phi_message(values[2]), value=values)
    return values


def _phi_message(phi: float) -> str:
    """The one line of a pose angle beyond ±:data:`PHI_MAX`."""
    return (
        f"target phi = {phi!r} rad: expected |phi| <= {PHI_MAX:g} rad (an angle that large "
        "has no precision left modulo 2 pi; give it in (-pi, pi])"
    )


#: What a target of each length is.
SIZE_NAMES = {2: "2 (x, y)", 3: "3 (x, y, phi)"}


def real_array(values: Any, what: str, error: type[Exception]) -> np.ndarray:
    """``values`` as a float64 array of real numbers (no str, bool, complex); ``error`` else."""
    try:
        raw = np.asarray(values)
    except (TypeError, ValueError) as exc:
        raise error(f"{what} are not an array of numbers") from exc
    if raw.dtype.kind not in REAL_KINDS:
        raise error(f"{what}: dtype {raw.dtype}; expected real numbers")
    return raw.astype(np.float64, copy=False)


def check_targets(targets: Any, sizes: tuple[int, ...] = (2, 3)) -> np.ndarray:
    """Targets as an (N, 2) or (N, 3) float array of finite values; :class:`TargetError` else.

    ``sizes``: the row lengths the chain takes ((2,) for a position-only chain).
    """
    arr = real_array(targets, "targets", TargetError)
    if arr.ndim != 2 or arr.shape[1] not in sizes:
        expected = " or ".join(f"(N, {k}) for {SIZE_NAMES[k][3:-1]}" for k in sizes)
        raise TargetError(f"targets have shape {arr.shape}; expected {expected}", value=arr.shape)
    if arr.shape[0] > MAX_BATCH:
        raise TargetError(f"{arr.shape[0]} targets; expected at most {MAX_BATCH}", value=arr.shape)
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(v[0]) for v in np.nonzero(bad))
        raise TargetError(
            f"target {i} {('x', 'y', 'phi')[j]} = {arr[i, j]!r} must be a finite number",
            value=arr[i].tolist(),
        )
    if arr.shape[1] == 3 and arr.shape[0] and float(np.abs(arr[:, 2]).max()) > PHI_MAX:
        i = int(np.argmax(np.abs(arr[:, 2])))
        raise TargetError(f"target {i}: " + _phi_message(float(arr[i, 2])), value=arr[i].tolist())
    return arr


def check_q0(q0: Any, n: int, chain: str) -> np.ndarray:
    """``q0`` as an (n,) float array of finite real numbers; :class:`SolverError` otherwise."""
    flat = q0.ravel() if isinstance(q0, np.ndarray) else q0
    q = np.asarray(real_values(flat, "q0", SolverError))
    if q.shape != (n,):
        raise SolverError(
            f"q0 has {q.size} values {q.tolist()}; expected {n} (one per joint of {chain!r})",
            value=q.tolist(),
        )
    if not np.all(np.isfinite(q)):
        raise SolverError(f"q0 = {q.tolist()} must be finite", value=q.tolist())
    return q
