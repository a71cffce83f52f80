"""Entry point of ``python -m ikcompare``."""

import sys

from ikcompare.cli.main import main

sys.exit(main())
