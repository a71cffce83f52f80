"""Solver presets and the resolution of a spec string into a typed config."""
