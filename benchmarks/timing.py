"""The one rate measurement the benchmarks share.

CPU time of this process, not wall time: the machine is shared, and wall time mostly
measures the other processes.  The C driver measures its own CPU time the same way, so
ratios between the backends compare like with like.
"""

from __future__ import annotations

import time
from typing import Callable


def rate(run_tick: Callable[[object], object], records: list, budget: float) -> float:
    """Calls per CPU second of ``run_tick(record)`` over ``records`` (cycled) for ``budget`` s."""
    done = 0
    start = time.process_time()
    while True:
        for record in records:
            run_tick(record)
            done += 1
        elapsed = time.process_time() - start
        if elapsed >= budget:
            return done / elapsed
