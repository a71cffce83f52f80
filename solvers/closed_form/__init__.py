"""The closed form: every exact IK branch of a planar chain, the ground truth.

:func:`solve` gives :data:`~ikcompare.solvers.closed_form.solutions.Solutions`
(``Branches | Family``); :func:`classify` the target classes of many targets at once.
One file per chain kind (:mod:`rp`, :mod:`rr`, :mod:`rrr`, the RRR self-motion
:mod:`family`), the vectorised forms (:mod:`vectorized`) and the solution types
(:mod:`solutions`).
"""

from ikcompare.solvers.closed_form.exact import CLOSED_FORMS, classify, fk_error, solve

__all__ = ["CLOSED_FORMS", "classify", "fk_error", "solve"]
