"""``python -m clawlike.cli ...``: the same as the ``clawlike`` console script."""

import sys

from clawlike.cli import console_main

sys.exit(console_main())
