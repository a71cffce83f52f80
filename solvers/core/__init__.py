"""The solver core, which imports nothing above it.

Specs, options, the problem, kinematics, the result, the method protocol, the
per-target loop and its stop rule, damping, targets, and the small linear algebra
that the loop and the batched engine share.
"""
