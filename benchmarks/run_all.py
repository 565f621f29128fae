"""Run every `benchmarks/bench_*.py` in turn and print its output (`make bench`).

Each benchmark is its own process, so one's imports and caches do not warm another's,
and a failing benchmark is reported without stopping the others.  Extra arguments
(e.g. ``--quick``) are passed to every benchmark.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(argv: list[str]) -> int:
    failures = 0
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"== {script.name}", flush=True)
        start = time.perf_counter()
        status = subprocess.call([sys.executable, str(script), *argv])
        print(f"-- {script.name}: exit {status}, {time.perf_counter() - start:.1f} s\n", flush=True)
        failures += status != 0
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
