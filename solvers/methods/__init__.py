"""The iterative methods (DLS, LM, bounded least squares, QP IK) and their registry."""
