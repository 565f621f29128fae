import sys

from bndsl.cli import main

sys.exit(main())
