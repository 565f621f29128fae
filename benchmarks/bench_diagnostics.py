"""`bnc check` on files made of errors: many unknown names, and one huge line of them.

Two hostile files, each checked by the real command in a fresh interpreter, timed in CPU
seconds of the child (the machine is shared; wall time would measure the others):

- 4,000 declared state propositions and 4,000 behaviors, each listing a misspelt one in
  `pre`: every unknown name needs a "did you mean" among 4,000 names (target: < 5 s);
- one 20 KB line holding 2,000 assignments of one output in a `do` block: 1,999 BN0306
  diagnostics that would each echo the whole line (target: a bounded report).

`--max-errors 0` prints every diagnostic, so the time includes rendering them all.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
from pathlib import Path

UNKNOWN = 4_000
DUPLICATES = 2_000


def unknown_names_source(count: int) -> str:
    lines = ["network typos", "output o : real = 0", "goal g = 1"]
    lines += [f"sensor state{k:05d}" for k in range(count)]
    lines += [f"behavior b{k} {{ pre stat{k:05d}e add g }}" for k in range(count)]
    return "\n".join(lines) + "\n"


def long_line_source(count: int) -> str:
    assignments = " ".join("o = 1" for _ in range(count))
    return f"network wide\noutput o : real = 0\ngoal g = 1\nbehavior b {{ add g do {{ {assignments} }} }}\n"


def check(path: Path, *options: str) -> tuple[float, int, int]:
    """(child CPU seconds, exit status, bytes printed) of `bnc check OPTIONS PATH`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run([sys.executable, "-m", "bndsl", "check", *options, str(path)], capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if b"Traceback" in result.stderr:
        raise SystemExit(result.stderr.decode()[-2000:])
    return cpu, result.returncode, len(result.stdout) + len(result.stderr)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        typos = Path(tmp) / "typos.bn"
        typos.write_text(unknown_names_source(UNKNOWN))
        wide = Path(tmp) / "wide.bn"
        wide.write_text(long_line_source(DUPLICATES))
        print(f"{'file':<44} {'CPU s':>7} {'exit':>5} {'printed':>10}")
        rows = [
            (f"{UNKNOWN:,} unknown names among {UNKNOWN:,} (all shown)", typos, ("--max-errors", "0")),
            (f"{UNKNOWN:,} unknown names (default: first 50)", typos, ()),
            (f"{DUPLICATES:,} duplicates on one 20 KB line (all shown)", wide, ("--max-errors", "0")),
        ]
        results = {}
        for label, path, options in rows:
            cpu, status, printed = check(path, *options)
            results[label] = cpu
            print(f"{label:<44} {cpu:>7.2f} {status:>5} {printed:>10,}")
        worst = max(results[rows[0][0]], results[rows[1][0]])
        print(f"target: {UNKNOWN:,} unknown names under 5 s CPU: {'met' if worst < 5 else 'NOT met'} ({worst:.2f} s)")


if __name__ == "__main__":
    main()
