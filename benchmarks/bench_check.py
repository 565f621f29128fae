"""`bnc check` on generated networks of 1,000, 10,000 and 20,000 behaviors.

Runs the real command in a fresh interpreter per size (so import and grammar loading
count, as they do for a user), best of three, and reports the 20k/10k ratio to show
the growth is linear.  Target (issue 2): 10,000 behaviors under 5 s, ratio <= 2.3.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from generate import random_network_source  # noqa: E402

SIZES = (1_000, 10_000, 20_000)


def time_check(path: Path, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = subprocess.run([sys.executable, "-m", "bndsl", "check", "--quiet", str(path)],
                                capture_output=True, check=False)
        best = min(best, time.perf_counter() - start)
        if result.returncode != 0:
            raise SystemExit(f"check failed on {path}: {result.stderr.decode()[:500]}")
    return best


def main() -> None:
    print("bnc check on generated networks (3 pre, 3 add, 1 del per behavior; best of 3)")
    print(f"{'behaviors':>10} {'source MB':>10} {'seconds':>9} {'µs/behavior':>12}")
    timings = {}
    with tempfile.TemporaryDirectory() as tmp:
        for size in SIZES:
            path = Path(tmp) / f"random_{size}.bn"
            path.write_text(random_network_source(size))
            seconds = time_check(path)
            timings[size] = seconds
            print(f"{size:>10} {path.stat().st_size / 1e6:>10.2f} {seconds:>9.2f} {seconds / size * 1e6:>12.0f}")
    print(f"ratio 20k/10k: {timings[20_000] / timings[10_000]:.2f}  (linear = 2.0; target <= 2.3)")
    print(f"10k target (< 5 s): {'met' if timings[10_000] < 5 else 'NOT met'}")


if __name__ == "__main__":
    main()
