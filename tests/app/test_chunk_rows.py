"""A chunk's rows: the verdict shared by its solvers and the seam test, one row at a time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ikcompare.compare import chunk_rows, verify
from ikcompare.compare.plan import RunSpec, make_chunks
from ikcompare.compare.targets import make_targets
from ikcompare.compare.worker import chunk_items, chunk_model, solve_items
from ikcompare.models import load_chain
from ikcompare.solvers.closed_form.solutions import Branches


def _chunk(chain: str, solvers: tuple[str, ...]):  # type: ignore[no-untyped-def]
    spec = RunSpec(chain, load_chain(chain), solvers, n_legal=40, n_disc=40, n_random=2)
    model = chunk_model(spec)
    targets = make_targets(spec.chain, model, 40, 40, 0, spec.pose, spec.seed)
    chunk = make_chunks(spec, targets)[0]
    items = chunk_items(spec, chunk)
    batches = [solve_items(spec, spec.solver(model, s), items)[0] for s in solvers]
    return spec, model, items, batches


@pytest.mark.parametrize("chain", ["rr_limited", "rrr"])
def test_a_configuration_verified_once_gets_the_verdict_of_its_own(chain: str) -> None:
    solvers = ("dls", "dls_restarts", "dls_nolimits", "qp")
    spec, model, items, batches = _chunk(chain, solvers)
    targets = [t.values for t, _, _, _ in items]
    sols = [s for _, s, _, _ in items]
    seen: verify.Seen = {}
    shared = [
        verify.verdict_columns(model, targets, sols, b, spec.tolerances, seen) for b in batches
    ]
    alone = [verify.verdict_columns(model, targets, sols, b, spec.tolerances) for b in batches]
    assert len(seen) < len(items) * len(solvers)  # solvers did reach the same configurations
    for a, b in zip(shared, alone, strict=True):
        for name in a:
            x, y = a[name], b[name]
            if x.dtype.kind == "f":
                assert x.tobytes() == y.tobytes(), name  # the bits, signed zeros included
            else:
                assert x.tolist() == y.tolist(), name


def test_one_configuration_for_many_targets_is_verified_for_each() -> None:
    """A solver that hands back its start: one q for every target of a fixed guess."""
    spec, model, items, batches = _chunk("rr_limited", ("dls", "qp"))
    targets = [t.values for t, _, _, _ in items]
    sols = [s for _, s, _, _ in items]
    same_q = np.tile(items[0][3], (len(items), 1))
    stuck = [dataclasses.replace(b, q=same_q.copy()) for b in batches]
    seen: verify.Seen = {}
    shared = [verify.verdict_columns(model, targets, sols, b, spec.tolerances, seen) for b in stuck]
    alone = verify.verdict_columns(model, targets, sols, stuck[0], spec.tolerances)
    assert len(set(alone["error"].tolist())) > 10  # one q, a different error per target
    for cols in shared:
        assert cols["error"].tobytes() == alone["error"].tobytes()
        assert cols["branch"].tolist() == alone["branch"].tolist()


def _across(chain, sol, q0) -> bool:  # type: ignore[no-untyped-def]
    """The seam's definition, one legal solution and one joint at a time."""
    two_pi = 2.0 * math.pi
    legal = (
        [r for b in sol.legal for r in (b.representatives or (b.q,))]
        if isinstance(sol, Branches)
        else [r for fam in sol.family for r in fam.representatives]
    )
    if not legal or not any(chain.full_circle):
        return False

    def wrap(v: float, j: int) -> float:
        return float(chain.lower[j] + np.remainder(v - chain.lower[j], two_pi))

    return all(
        any(
            chain.full_circle[j] and abs(wrap(float(q[j]), j) - wrap(float(q0[j]), j)) > math.pi
            for j in range(chain.n)
        )
        for q in legal
    )


@pytest.mark.parametrize("chain", ["rr", "rr_limited"])
def test_the_seam_column_is_the_definition_item_by_item(chain: str) -> None:
    _, model, items, _ = _chunk(chain, ("dls",))
    got = chunk_rows._seams(model.chain, items)
    want = [_across(model.chain, sol, q0) for _, sol, _, q0 in items]
    assert got.tolist() == want
    assert 0 < sum(want) < len(want)  # both answers occur
