"""`bnc step` on a 200-behavior network: the C backend's command against the Python one's.

The network is bench_interpreter.py's random one (3 preconditions, 3 adds, 1 delete over
400 state propositions), 1,000 input lines each setting every proposition, so a trace line
holds 200 activations: the C driver's reading of the keys and printing of shortest
round-trip numbers (at most three correctly rounded tries each) are what this measures,
beside the interpreter's ticks.  Both commands run as processes, CPU seconds of the
process and its children, the median of alternating runs.  Target (issue 17): the C
command at least as fast as the Python one.  Run: ``python benchmarks/bench_step.py [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_interpreter import random_counts, random_network  # noqa: E402
from bn_source import source  # noqa: E402


def cpu_seconds(command: list[str]) -> float:
    """CPU seconds (user + system) of ``command`` and its children."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer lines and runs")
    args = parser.parse_args(argv)
    ticks, runs = (300, 2) if args.quick else (1000, 3)
    with tempfile.TemporaryDirectory() as tmp:
        network = random_network(200, seed=3)
        program, inputs = Path(tmp) / "random200.bn", Path(tmp) / "inputs.jsonl"
        program.write_text(source(network))
        inputs.write_text("".join(json.dumps(r) + "\n" for r in random_counts(network, ticks)))
        os.environ.setdefault("BNDSL_CACHE", str(Path(tmp) / "cache"))
        base = [sys.executable, "-m", "bndsl", "step", str(program), "--inputs", str(inputs)]
        commands = {"py": base, "c": base + ["--backend", "c"]}
        cpu_seconds(commands["c"])     # compile once: the build is cached, as on a user's machine
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(runs):
            for name, command in commands.items():
                times[name].append(cpu_seconds(command))
    py, c = statistics.median(times["py"]), statistics.median(times["c"])
    print(f"bnc step, 200 behaviors, {ticks} lines (CPU s, median of {runs} alternating runs)")
    print(f"{'backend':<10}{'CPU s':>10}")
    print(f"{'py':<10}{py:>10.2f}")
    print(f"{'c':<10}{c:>10.2f}")
    print(f"ratio py/c: {py / c:.2f}  target >= 1")
    return 0


if __name__ == "__main__":
    sys.exit(main())
