"""The self-motion family of a 3-link arm for a position target, and where DLS lands on it.

Run: ``python examples/rrr_family.py``.
"""

import numpy as np

from ikcompare.compare.verify import verify
from ikcompare.models import load_chain
from ikcompare.solvers import closed_form, run_solver

chain = load_chain("rrr")  # l = (1.0, 0.7, 0.4) m, every joint in [-2.5, 2.5] rad
model = chain.build()
target = (1.2, 0.6)

family = closed_form.solve(chain, target, model=model)
print(f"target {target}: {family.target_class}")
for fam in family.family or ():
    legal = ", ".join(f"[{lo:.3f}, {hi:.3f}]" for lo, hi in fam.legal)
    print(f"  {fam.elbow:<10} legal phi intervals: {legal or 'none'}")

rng = np.random.default_rng(0)
for _ in range(3):
    q0 = rng.uniform(-2.5, 2.5, 3)
    v = verify(model, family, run_solver("dls", model, target, q0), target, q0)
    print(
        f"  dls from {np.round(q0, 2)}: {v.status}, {v.branch}, phi = {v.phi:.3f}, "
        f"on a legal interval: {v.on_legal_family}"
    )
