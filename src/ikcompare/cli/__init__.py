"""The ``ikcompare`` command line: one module per command, registered in :mod:`main`."""

from ikcompare.cli.main import main

__all__ = ["main"]
