"""`bnc step` on 10^6 Khepera input lines: peak memory and time, and how soon a bad last
line is reported.

The command streams its input and writes the trace to a temporary file before copying it
to stdout, so its peak resident memory should not grow with the input: the target is
under 200 MB for 10^6 lines (about 180 MB of input).  Each run is a fresh `bnc` process;
its peak RSS comes from ``wait4``.  ``--quick`` runs 10^5 lines.  The ratio of the peak
at 10^6 lines to the peak at 10^4 lines shows that memory stays flat.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KHEPERA = ROOT / "examples" / "khepera.bn"
TARGET_MB = 200.0


def write_inputs(path: Path, lines: int, bad_last: bool = False) -> None:
    """``lines`` input objects for examples/khepera.bn (a fixed pseudo-random walk)."""
    rng = random.Random(7)
    with path.open("w", encoding="utf-8") as handle:
        for _ in range(lines):
            record = {
                "ir": [rng.choice((0.0, 0.0, 0.0, rng.uniform(0, 1023))) for _ in range(8)],
                "light": [round(rng.uniform(0, 500), 1) for _ in range(8)],
                "battery": round(rng.uniform(0, 1000), 1),
                "light_dist": round(rng.uniform(0, 1500), 1),
                "in_area": rng.random() < 0.01,
            }
            handle.write(json.dumps(record) + "\n")
        if bad_last:
            handle.write('{"ir": [1, 2,\n')


def run_step(inputs: Path) -> tuple[int, float, float]:
    """(exit status, seconds, peak RSS in MB) of `bnc step` on ``inputs``, stdout discarded."""
    start = time.perf_counter()
    with open(os.devnull, "w") as sink:
        process = subprocess.Popen([sys.executable, "-m", "bndsl", "step", str(KHEPERA), "--inputs", str(inputs)],
                                   stdout=sink, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(process.pid, 0)
    seconds = time.perf_counter() - start
    return os.waitstatus_to_exitcode(status), seconds, usage.ru_maxrss / 1024.0


def main(argv: list[str]) -> int:
    lines = 100_000 if "--quick" in argv else 1_000_000
    print(f"bnc step examples/khepera.bn on {lines:,} input lines (fresh process each; the machine may be loaded)")
    with tempfile.TemporaryDirectory() as tmp:
        small, large, bad = Path(tmp) / "small.jsonl", Path(tmp) / "large.jsonl", Path(tmp) / "bad.jsonl"
        write_inputs(small, 10_000)
        write_inputs(large, lines)
        write_inputs(bad, lines, bad_last=True)
        size_mb = large.stat().st_size / 1e6
        status_small, seconds_small, peak_small = run_step(small)
        status, seconds, peak = run_step(large)
        status_bad, seconds_bad, peak_bad = run_step(bad)
    print(f"{'lines':>10} {'input MB':>9} {'exit':>5} {'seconds':>8} {'peak RSS MB':>12}")
    print(f"{10_000:>10,} {'':>9} {status_small:>5} {seconds_small:>8.1f} {peak_small:>12.1f}")
    print(f"{lines:>10,} {size_mb:>9.1f} {status:>5} {seconds:>8.1f} {peak:>12.1f}")
    print(f"{lines + 1:>10,} {'(bad last)':>9} {status_bad:>5} {seconds_bad:>8.1f} {peak_bad:>12.1f}")
    print(f"peak RSS ratio {lines:,} / 10,000 lines: {peak / peak_small:.2f} (flat memory: about 1)")
    ok = status == 0 and status_bad == 1 and peak < TARGET_MB and peak_bad < TARGET_MB
    print(f"target: peak under {TARGET_MB:.0f} MB with a good and a bad file: {'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
