"""`make demo`: the main job, end to end, on the reference program.

Checks every example, writes the Khepera link graph (Figure 5), and then runs what the
later stages provide.  Each step prints what it did and where its output is.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from bndsl.cli import main as bnc

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def step(title: str) -> None:
    print(f"\n== {title}", flush=True)


def run_demo(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    step("bnc check: every example")
    for path in sorted(EXAMPLES.glob("*.bn")):
        if bnc(["check", str(path)]) != 0:
            return 1
    step("bnc graph: the Khepera link graph (the paper's Figure 5)")
    khepera = str(EXAMPLES / "khepera.bn")
    bnc(["graph", khepera, "--format", "json", "-o", str(out / "khepera_graph.json")])
    bnc(["graph", khepera, "--format", "dot", "-o", str(out / "khepera_graph.dot")])
    print(f"wrote {out / 'khepera_graph.json'} and {out / 'khepera_graph.dot'}")
    if shutil.which("dot"):
        bnc(["graph", khepera, "--format", "svg", "-o", str(out / "khepera_graph.svg")])
        print(f"wrote {out / 'khepera_graph.svg'}")
    else:
        print("(Graphviz `dot` is not installed: skipping the SVG rendering)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out", help="directory for the demo's outputs")
    args = parser.parse_args(argv)
    return run_demo(Path(args.out))


if __name__ == "__main__":
    sys.exit(main())
