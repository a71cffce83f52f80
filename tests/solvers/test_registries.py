"""Registries gather the entries declared beside their implementations; no name falls through."""

from __future__ import annotations

import importlib
import pkgutil

import pytest

from ikcompare.models.exceptions import SolverError
from ikcompare.solvers import methods, qp
from ikcompare.solvers.config.resolve import resolve
from ikcompare.solvers.methods.registry import METHODS
from ikcompare.solvers.qp.registry import DIRECT_BACKENDS, make_backend


def _modules(package) -> list:
    return [importlib.import_module(f"{package.__name__}.{m.name}")
            for m in pkgutil.iter_modules(package.__path__)]  # fmt: skip


def test_every_method_module_declares_its_entry_and_the_registry_has_them_all() -> None:
    declared = {m.METHOD.name: m.METHOD for m in _modules(methods) if hasattr(m, "METHOD")}
    assert declared == METHODS and set(METHODS) == {"dls", "lm", "lsq", "qp"}


def test_every_direct_backend_file_declares_its_entry() -> None:
    declared = {m.BACKEND.name: m.BACKEND for m in _modules(qp) if hasattr(m, "BACKEND")}
    assert declared == DIRECT_BACKENDS and set(declared) == {"exact", "osqp", "daqp"}
    for name, entry in DIRECT_BACKENDS.items():
        assert type(make_backend(name, "direct")) is entry.make and entry.why


def test_a_backends_own_defaults_run_through_qpsolvers_and_say_so() -> None:
    config = resolve("qp[backend=osqp,defaults=true]")
    assert config.options.interface == "qpsolvers"  # it was recorded as direct
    assert config.to_dict()["backend_settings"]["reason"].startswith("the backend's own")
    for spec in ("qp[defaults=true]", "qp[backend=daqp,interface=direct,defaults=true]"):
        with pytest.raises(SolverError, match="own defaults are qpsolvers'"):
            resolve(spec)


def _capability_specs() -> list[str]:
    from ikcompare.solvers.config.presets import PRESETS
    from ikcompare.solvers.qp.registry import installed_backends

    return list(PRESETS) + [f"qp[backend={b}]" for b in installed_backends()]


@pytest.mark.parametrize("spec", _capability_specs())
def test_a_configs_batch_capability_is_what_its_method_is(spec) -> None:
    """``batch_reason`` is read from the config alone, and agrees with the method ``make`` gives.

    Capabilities are protocols checked with ``isinstance``: a batched method is a
    ``BatchStepper``, a method that runs whole starts a ``StartRunner`` (and not a stepper).
    """
    from ikcompare.models import load_chain
    from ikcompare.solvers.core.method import BatchStepper, StartRunner
    from ikcompare.solvers.solver import make_solver

    config = resolve(spec)
    solver = make_solver(load_chain("rr").build(), spec)
    batched = METHODS[config.method].batched(config.options)
    assert isinstance(solver.method, BatchStepper) == batched
    assert (config.batch_reason == "") == batched == (solver.batch_reason == "")
    assert isinstance(solver.method, StartRunner) == (config.method == "lsq")
