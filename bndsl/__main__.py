"""`python -m bndsl`: the `bnc` command line."""

import sys

from bndsl.cli.main import main

sys.exit(main())
