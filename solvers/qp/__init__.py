"""QP IK's problem and its backends.

The exact box QP, the backend protocol, one file per backend, and the backends'
settings with their reasons.
"""
