"""What happens to stdout when its reader goes away (``bnc ... | head``)."""

from __future__ import annotations

import os
import sys


def discard_stdout() -> None:
    """Send whatever is still buffered for stdout to /dev/null, so the interpreter's final
    flush does not raise BrokenPipeError again at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):      # stdout is not a real file (a test's capture)
        pass
