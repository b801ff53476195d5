"""`python -m gforce` does what the `gforce` command does."""

import sys

from .cli import main

sys.exit(main())
