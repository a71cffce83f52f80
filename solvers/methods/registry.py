"""The registry of iterative IK methods: name → its entry, one line per method.

Each method module declares its ``METHOD`` (:class:`~ikcompare.solvers.core.method.MethodEntry`:
name, options type, constructor, summary) beside its implementation; adding a method is
that module and one line here. Presets that use it go in :mod:`~ikcompare.solvers.config.presets`.
"""

from __future__ import annotations

from ikcompare.solvers.core.method import MethodEntry
from ikcompare.solvers.methods import dls, lm, lsq, qp

#: Every method, by name.
METHODS: dict[str, MethodEntry] = {
    m.name: m for m in (dls.METHOD, qp.METHOD, lm.METHOD, lsq.METHOD)
}
