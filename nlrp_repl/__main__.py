"""Entry point for ``python -m nlrp_repl``."""

import sys

from nlrp_repl.cli import main

sys.exit(main())
