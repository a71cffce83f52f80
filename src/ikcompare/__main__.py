"""``python -m ikcompare``: the command line."""

from ikcompare.cli.entry import run

run()
