"""Every exact branch of a target, and what DLS and QP IK do from one initial guess.

Run: ``python examples/branches_and_solvers.py`` (after ``./run test`` set up .venv).
"""

import numpy as np

from ikcompare.compare.verify import verify
from ikcompare.models import load_chain
from ikcompare.solvers import closed_form, run_solver

chain = load_chain("rr").with_limits([(-np.pi, np.pi), (0.1, 2.6)])  # q2 >= 0.1: no elbow_up
model = chain.build()  # a pin.Model with an "ee" frame
target = (1.2, 0.4)

branches = closed_form.solve(chain, target, model=model)
print(f"target {target}: {branches.target_class}")
for b in branches.branches:
    print(f"  {b.label:<10} q = {np.round(b.q, 4)}  within limits: {b.within_limits}")

q0 = np.array([0.8, -1.0])  # near the illegal elbow_up branch
for name in ("dls", "dls_nolimits", "qp"):
    result = run_solver(name, model, target, q0)
    v = verify(model, branches, result, target, q0)
    print(
        f"  {name:<13} {v.status:<10} success={v.success!s:<5} branch={v.branch} "
        f"limit violation={v.max_limit_violation:.2g}"
    )
