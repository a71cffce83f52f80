"""A solver's typed config (method + method options + loop options), resolved from a spec.

Resolution of a spec ``NAME[key=value,...]`` with *common* options (those the
user set for every solver, e.g. command-line flags):

1. ``NAME`` is a preset (:data:`~ikcompare.solvers.config.presets.PRESETS`);
   its method defines which keys exist (the method's options and the loop's).
2. Values, lowest first: the dataclass defaults, the common options that apply
   to this method, the preset's fixed options, the spec's own keys.
3. A common option that contradicts a value the preset fixes or the spec sets
   is an error, as is an unknown key or a bad value: :class:`SolverError`
   names the key, the value and the choices.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ikcompare.models.exceptions import SolverError, UnknownSolverError
from ikcompare.solvers.config.presets import PRESETS
from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.option_fields import (
    check_value,
    field_types,
    parse_value,
    to_json_value,
)
from ikcompare.solvers.core.spec import parse_spec
from ikcompare.solvers.methods.registry import METHODS
from ikcompare.solvers.peers.config import PeerConfig, resolve_peer
from ikcompare.solvers.peers.registry import is_peer, peer_names
from ikcompare.solvers.qp.registry import resolve_interface, settings_entry

CLOSED_FORM = "closed_form"


@dataclass(frozen=True)
class SolverConfig:
    """Everything that defines a numerical solver.

    Attributes:
        spec: The spec string as given.
        preset: The preset it starts from.
        method: The method name.
        options: The method's options (a dataclass of the method's type).
        loop: The loop options.
    """

    spec: str
    preset: str
    method: str
    options: Any
    loop: LoopOptions

    def to_dict(self) -> dict[str, Any]:
        """The resolved config, every option (``config`` in ``run.json`` and ``solve --json``).

        A QP solver also states its backend's settings and why (``backend_settings``).
        """
        out: dict[str, Any] = {
            "preset": self.preset,
            "method": self.method,
            "options": {k: to_json_value(v) for k, v in dataclasses.asdict(self.options).items()},
            "loop": {k: to_json_value(v) for k, v in dataclasses.asdict(self.loop).items()},
        }
        opt = self.options
        if hasattr(opt, "backend") and hasattr(opt, "interface"):
            out["backend_settings"] = settings_entry(opt.backend, opt.interface, opt.defaults)
        return out

    @property
    def baseline(self) -> str:
        """Why this solver is a baseline, or "" for a candidate (``run.json``).

        Its preset's reason, or a QP backend at its own default settings.
        """
        if getattr(self.options, "defaults", False):
            return "the QP backend's own default settings, not ikcompare's"
        return PRESETS[self.preset].baseline

    @property
    def batch_reason(self) -> str:
        """Why this config cannot run batched, or "" when it can (no solver is built to ask)."""
        loop = self.loop
        if not METHODS[self.method].batched(self.options):
            return f"method {self.method!r} with these options has no batched step"
        if loop.time_limit_ms > 0.0:
            return "a time limit is per solve"
        if loop.trace:
            return "a trace is per solve"
        if loop.kinematics != "planar":
            return f"kinematics={loop.kinematics} runs per target"
        return ""

    @property
    def summary(self) -> str:
        """The preset's one-line description, the QP solver QP IK runs, the spec's own keys.

        The QP solver as resolved (a spec key, ``--qp-solver`` or the preset's), so the
        description never names another one than what runs.
        """
        text = PRESETS[self.preset].summary
        qp_solver = getattr(self.options, "qp_solver", "")
        text += f"; {qp_solver}" if qp_solver else ""
        keys = parse_spec(self.spec).keys
        return text + (" — " + ", ".join(f"{k}={v}" for k, v in keys) if keys else "")


def solver_names() -> list[str]:
    """Every preset name (the closed form is not one: it is the ground truth)."""
    return list(PRESETS)


def option_keys(method: str) -> dict[str, type]:
    """Every key a spec of ``method`` accepts → the dataclass that owns it."""
    out: dict[str, type] = dict.fromkeys(field_types(LoopOptions), LoopOptions)
    out.update(dict.fromkeys(field_types(METHODS[method].options), METHODS[method].options))
    return out


def common_keys() -> set[str]:
    """Every option key of any method or of the loop (what a common option may name)."""
    keys: set[str] = set()
    for method in METHODS:
        keys.update(option_keys(method))
    return keys


def check_common(common: object) -> None:
    """Refuse common options that are not a mapping, or that name no option of any solver."""
    if common is None:
        return
    if not isinstance(common, Mapping):
        raise SolverError(
            f"common options = {common!r}: expected a mapping of option names to values",
            value=common,
        )
    known = common_keys()
    for key in common:
        if key not in known:
            raise SolverError(
                f"unknown common option {key!r}; expected one of {', '.join(sorted(known))}",
                value=key,
            )


def resolve(spec: str, common: Mapping[str, Any] | None = None) -> SolverConfig | PeerConfig:
    """The config of ``spec`` with ``common`` options (see the module docstring)."""
    check_common(common)
    parsed = parse_spec(spec)
    if is_peer(parsed.name):
        return resolve_peer(spec, common)
    if parsed.name == CLOSED_FORM:
        raise SolverError(
            f"{CLOSED_FORM!r} is the ground truth, not a numerical solver: "
            f"use closed_form.solve, or one of {', '.join(PRESETS)}",
            value=spec,
        )
    if parsed.name not in PRESETS:
        raise UnknownSolverError(parsed.name, [CLOSED_FORM, *PRESETS, *peer_names()])
    preset = PRESETS[parsed.name]
    keys = option_keys(preset.method)
    where = f"solver {parsed.text!r}"
    own: dict[str, Any] = {}
    for key, text in parsed.keys:
        if key not in keys:
            raise SolverError(
                f"{where}: unknown option {key!r}; expected one of {', '.join(sorted(keys))}",
                value=key,
            )
        own[key] = parse_value(keys[key], key, text, where)
    values: dict[str, Any] = {}
    for key, value in (common or {}).items():
        if key not in keys:
            continue  # an option of another method (e.g. a QP backend for DLS)
        check_value(keys[key], key, value, f"option {key}")
        if key in own and own[key] != value:
            raise SolverError(
                f"{where} sets {key}={own[key]!r} but the common option says {key}={value!r}; "
                "drop one of them",
                value=value,
            )
        if key not in own and key in preset.fixed and preset.fixed[key] != value:
            raise SolverError(
                f"{key}={value!r} contradicts solver {parsed.name!r}, which fixes "
                f"{key}={preset.fixed[key]!r}; write {parsed.name}[{key}={value}] to change it "
                f"on purpose, or drop the option",
                value=value,
            )
        values[key] = value
    values.update(preset.fixed)
    values.update(own)
    method_cls = METHODS[preset.method].options
    method_keys = field_types(method_cls)
    method_values = {k: v for k, v in values.items() if k in method_keys}
    if "interface" in method_keys:  # resolve ``auto`` so the config states what runs
        interface = method_values.get("interface", "auto")
        # unset backend: our exact box QP, or OSQP when qpsolvers is asked for
        backend = method_values.get("backend", "osqp" if interface == "qpsolvers" else "exact")
        check_value(method_cls, "backend", backend, where)
        method_values["backend"] = backend
        defaults = bool(method_values.get("defaults", False))
        method_values["interface"] = resolve_interface(backend, interface, defaults)
    options = method_cls(**method_values)
    loop = LoopOptions(**{k: v for k, v in values.items() if k not in method_keys})
    return SolverConfig(parsed.text, parsed.name, preset.method, options, loop)
