"""The success-probability map: cells, seeded starts, outcomes checked by independent solves."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ikcompare.compare.maps import MapPlan, probability_cells
from ikcompare.compare.plan import RunSpec
from ikcompare.compare.run import run
from ikcompare.compare.study import load_study
from ikcompare.compare.verify import verify_many
from ikcompare.models import load_chain
from ikcompare.report.summary import success_probability
from ikcompare.solvers import closed_form
from ikcompare.solvers.solver import make_solver

ROOT = Path(__file__).resolve().parents[2]


def test_every_cell_outcome_is_an_independent_verified_solve() -> None:
    spec = RunSpec("p", load_chain("rr_limited"), ("dls", "lsq"), n_legal=5, n_disc=5, grid=24,
                   basin_grid=0, starts=0, prob_grid=24, prob_starts=4, seed=2)  # fmt: skip
    out = run(spec, workers=1, progress=False)
    data = next(m for m in out.maps if m.kind == "probability")
    assert data.iy.size == 576 * 4 and set(data.ix.tolist()) == {0, 1, 2, 3}
    targets, q0, _, _ = probability_cells(MapPlan("probability", 24, starts=4), spec)
    model = spec.chain.build()
    solver = make_solver(model, "dls")
    classes = [closed_form.solve(model, t).target_class for t in targets]
    for k in range(0, targets.shape[0], 13):
        res = solver.solve(targets[k], q0[k])
        conv, within = verify_many(model, res.q[None, :], targets[k : k + 1], spec.tolerances)
        want = (
            ("success" if conv[0] and within[0] else "failed (feasible)")
            if classes[k] == "feasible"
            else "infeasible"
        )
        got = data.outcomes["dls"][k]
        assert got == want or (want != "success" and got in ("outside limits", want)), (k, got)
    # lsq runs per target: a sub-grid of cells, every start of each
    ran = [o != "" for o in data.outcomes["lsq"]]
    assert 0 < sum(ran) < len(ran) and sum(ran) % 4 == 0
    sp = success_probability(data, ["dls", "lsq"])
    assert sp["starts"] == 4 and 0.9 <= sp["solvers"]["dls"]["mean"] <= 1.0
    assert sp["solvers"]["lsq"]["cells"] < sp["solvers"]["dls"]["cells"]


def test_the_example_study_of_the_half_plane_arm_loads() -> None:
    spec = load_study(ROOT / "examples" / "half_plane_arm.toml")
    assert spec.prob_grid == 40 and spec.prob_starts == 16
    assert spec.chain.lengths.tolist() == [0.5, 0.3]
    assert np.allclose(spec.chain.upper, [np.pi / 2, 5 * np.pi / 6])
