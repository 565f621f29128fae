"""`make demo`: the main job, end to end.

Checks every example, writes the Khepera link graph (Figure 5), runs the symbolic
examples with and without the behavior search tree beside the breadth-first optimum,
and runs a short version of the paper's Khepera experiment (network alone vs with
planning, same start poses) with its table and plots.  Each step says where its output is.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import shutil
import sys
from pathlib import Path

from bndsl.cli.main import main as bnc

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def step(title: str) -> None:
    print(f"\n== {title}", flush=True)


def run_demo(out: Path, trials: int = 4) -> int:
    out.mkdir(parents=True, exist_ok=True)
    step("bnc check: every example")
    for path in sorted(EXAMPLES.glob("*.bn")):
        if path.name == "broken.bn":    # the README's example of a diagnostic, wrong on purpose
            continue
        if bnc(["check", str(path)]) != 0:
            return 1
    step("bnc graph: the Khepera link graph (the paper's Figure 5)")
    khepera = str(EXAMPLES / "khepera.bn")
    bnc(["graph", khepera, "--format", "json", "-o", str(out / "khepera_graph.json")])
    bnc(["graph", khepera, "--format", "dot", "-o", str(out / "khepera_graph.dot")])
    print(f"wrote {out / 'khepera_graph.json'} and {out / 'khepera_graph.dot'}")
    bnc(["graph", khepera, "--format", "svg", "-o", str(out / "khepera_graph.svg")])
    print(f"wrote {out / 'khepera_graph.svg'} ({'Graphviz' if shutil.which('dot') else 'matplotlib: no Graphviz here'})")

    step("bnc run --world symbolic: selections to reach every goal, without and with planning")
    print(f"{'example':<20} {'network':>8} {'planning':>9} {'optimum':>8}")
    for name in SYMBOLIC_EXAMPLES:
        counts = [_symbolic_selections(EXAMPLES / f"{name}.bn", plan) for plan in (False, True)]
        print(f"{name:<20} {counts[0][0]:>8} {counts[1][0]:>9} {counts[0][1]:>8}")

    step("bnc experiment (short): the paper's Khepera comparison")
    from bndsl.runtime.experiment_report import demo as khepera_demo

    khepera_demo(out / "experiment", trials=trials)
    print("for the full experiment (about 5 minutes on 2 cores): bnc experiment examples/khepera.bn "
          f"--world khepera --trials 40 --seed 2026 --workers 2 --out {out}/full")
    return 0


SYMBOLIC_EXAMPLES = ("chain", "two_handed_robot", "blocks_world")


def _symbolic_selections(path: Path, plan: bool) -> tuple[int, int]:
    """(selections until every goal holds, breadth-first optimum) from `bnc run --json`."""
    buffer = io.StringIO()
    args = ["run", str(path), "--world", "symbolic", "--json"] + (["--plan"] if plan else [])
    with contextlib.redirect_stdout(buffer):
        bnc(args)
    summary = json.loads(buffer.getvalue().strip().splitlines()[-1])
    return summary["selections"], summary["optimum"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out", help="directory for the demo's outputs")
    parser.add_argument("--trials", type=int, default=4, help="trials of the short Khepera experiment (default 4)")
    args = parser.parse_args(argv)
    return run_demo(Path(args.out), args.trials)


if __name__ == "__main__":
    sys.exit(main())
