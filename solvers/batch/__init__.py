"""The batched engine: many targets per call, row i equal to ``solve(i)`` bit for bit."""
