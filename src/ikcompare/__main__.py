"""``python -m ikcompare``: the command line."""

import sys

from ikcompare.cli.entry import main

sys.exit(main())
