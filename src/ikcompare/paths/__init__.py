"""IK along Cartesian paths: path geometry, tracking, the exact track, the per-solver summary."""
