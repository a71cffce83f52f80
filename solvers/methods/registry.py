"""The registry of iterative IK methods: name → options type and constructor.

Adding a method is one module (its options dataclass and its
:class:`~ikcompare.solvers.core.method.IKMethod`) and one entry here; presets
that use it go in :mod:`solver_presets`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ikcompare.solvers.core.loop_options import LoopOptions
from ikcompare.solvers.core.method import IKMethod
from ikcompare.solvers.methods.dls import DLSMethod, DLSOptions
from ikcompare.solvers.methods.lm import LMMethod, LMOptions
from ikcompare.solvers.methods.lsq import LSQMethod, LSQOptions
from ikcompare.solvers.methods.qp import QPMethod, QPOptions

if TYPE_CHECKING:
    from ikcompare.models import ChainModel


@dataclass(frozen=True)
class MethodEntry:
    """A registered method.

    Attributes:
        name: Method name (``config.method``).
        options: Its options dataclass.
        make: ``make(options, model, loop) -> IKMethod`` (a new instance per solver).
        summary: One line for help texts.
    """

    name: str
    options: type
    make: Callable[[Any, ChainModel, LoopOptions], IKMethod]
    summary: str


METHODS: dict[str, MethodEntry] = {
    "dls": MethodEntry(
        "dls", DLSOptions, lambda o, m, loop: DLSMethod(o, m), "damped least squares"
    ),
    "qp": MethodEntry(
        "qp",
        QPOptions,
        lambda o, m, loop: QPMethod(o, m, loop.step_max),
        "QP IK: damped least squares with the joint limits as bounds",
    ),
    "lm": MethodEntry(
        "lm",
        LMOptions,
        lambda o, m, loop: LMMethod(o, m),
        "Levenberg-Marquardt: damped steps kept only if they reduce the error, adaptive damping",
    ),
    "lsq": MethodEntry(
        "lsq",
        LSQOptions,
        lambda o, m, loop: LSQMethod(o, m),
        "bounded nonlinear least squares (scipy.optimize.least_squares, TRF)",
    ),
}
