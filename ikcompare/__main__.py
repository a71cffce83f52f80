"""Entry point of ``python -m ikcompare``."""

import sys

from ikcompare.cli import main

sys.exit(main())
