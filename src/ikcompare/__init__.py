"""ikcompare: optimisation-based inverse kinematics against the exact answer.

Kept light on purpose: importing :mod:`ikcompare` does not import Pinocchio.
Use :mod:`ikcompare.models` for chains and :mod:`ikcompare.solvers` for solvers.
"""

__version__ = "0.1.0"
