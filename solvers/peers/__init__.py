"""Other IK libraries behind the solver interface.

One adapter file per library, and their registry, config, loop and solver.
"""
