"""Comparison runs: targets × initial guesses × solvers, verified and classified rows.

:mod:`plan` (what to run, in chunks), :mod:`worker` (one chunk), :mod:`run`
(the whole run), :mod:`targets` (target sets and initial guesses), :mod:`verify`.
"""
