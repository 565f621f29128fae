"""The STRIPS corpus (`benchmarks/pddl_corpus.py`): the network alone and with planning.

Every instance is imported with `bnc import` and run in the symbolic world with the
settings the importer writes, at most 100 selections: once the network alone, once with
`--plan`.  The optimum is our breadth-first search (`shortest_plan`, up to 150,000
states) and, when the optional `pyperplan` is installed (`.venv/bin/pip install -e
'.[test,bench]'`, which keeps the editable install; GPL, so only run here as a separate
program, never imported), pyperplan's breadth-first search
as an independent check (on the domains without equality and negative preconditions,
which it does not read: `strips_only`).  A planned run whose trees use more than two
minutes of CPU is cut off (`cut`).  Times are CPU time of this process per decision (one tree built)
and in total; the machine is shared, so wall time would mostly measure the others.
`ticks` counts the network ticks the searches ran besides each decision's real tick: the
search ticks a node only where more behaviors are executable than the breadth keeps.

    python benchmarks/bench_pddl.py [--quick]     # --quick: instances of up to 50 operators
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import pddl_corpus  # noqa: E402

from bndsl import loads  # noqa: E402
from bndsl.pddl_import import import_pddl  # noqa: E402
from bndsl.runtime.interpreter import Interpreter  # noqa: E402
from bndsl.runtime.runner import run  # noqa: E402
from bndsl.runtime.worlds.symbolic import SearchBoundExceeded, SymbolicWorld, shortest_plan  # noqa: E402

MAX_SELECTIONS = 100
ACCEPTANCE_OPERATORS = 100
BFS_STATES = 150_000
PYPERPLAN_SECONDS = 120
PLANNING_CPU_SECONDS = 120.0
"""A planned run is cut off past this much CPU in its trees (reported as `cut`)."""


def strips_only(domain: str) -> str:
    """The domain without equality and negative preconditions, which pyperplan does not
    read.  In these domains that changes no optimal plan length: an action with equal
    arguments either cannot run (stack x x needs x held and clear at once) or changes
    nothing (move from a room to itself), and miconic's `(not (boarded ?p))` only stops a
    second boarding that would change nothing either."""
    domain = re.sub(r"\s*\(not \(= \?[\w-]+ \?[\w-]+\)\)", "", domain)
    domain = re.sub(r"\s*\(not \((?:boarded|served) \?p\)\)", "", domain)
    return domain.replace(" :equality", "").replace(" :negative-preconditions", "")


def pyperplan_length(domain: Path, problem: Path) -> int | None:
    """pyperplan's breadth-first plan length, or None when it is not installed or fails."""
    beside = Path(sys.executable).parent / "pyperplan"
    program = str(beside) if beside.exists() else shutil.which("pyperplan")
    if program is None:
        return None
    plain = domain.with_name(domain.stem + "-strips.pddl")
    plain.write_text(strips_only(domain.read_text()))
    try:
        done = subprocess.run([program, "-s", "bfs", str(plain), str(problem)], capture_output=True, text=True,
                              timeout=PYPERPLAN_SECONDS)
    except (subprocess.SubprocessError, OSError):
        return None
    found = re.search(r"Plan length: (\d+)", done.stdout + done.stderr)
    return int(found.group(1)) if found else None


class OverBudget(Exception):
    """A planned run's trees used more than `PLANNING_CPU_SECONDS`."""


def measure(instance, domain: Path, problem: Path, max_operators: int | None = None) -> dict | None:
    """One row of the table (None for an instance above ``max_operators``)."""
    network = loads(import_pddl(domain, problem))
    if max_operators is not None and len(network.behaviors) > max_operators:
        return None
    interpreter = Interpreter(network)
    started = time.process_time()
    try:
        best = shortest_plan(interpreter, network.init, max_states=BFS_STATES)
    except SearchBoundExceeded:
        best = None                     # the table's "-": no optimum within the bound
    bfs_seconds = time.process_time() - started
    alone = run(network, SymbolicWorld(network), max_ticks=MAX_SELECTIONS)
    trees: list = []

    def on_tree(tree) -> None:
        trees.append(tree)
        if sum(t.cpu_seconds for t in trees) > PLANNING_CPU_SECONDS:
            raise OverBudget

    try:
        planned = run(network, SymbolicWorld(network), planning=True, max_ticks=MAX_SELECTIONS, on_tree=on_tree)
    except OverBudget:
        planned = None
    cpu = [t.cpu_seconds for t in trees]
    return {
        "name": instance.name, "operators": len(network.behaviors), "atoms": len(network.sensors),
        "optimum": None if best is None else len(best), "bfs_s": bfs_seconds,
        "pyperplan": pyperplan_length(domain, problem),
        "alone": alone.selections if alone.achieved else None, "alone_stop": alone.stop,
        "alone_behavior": alone_pattern(alone),
        "planned": planned.selections if planned is not None and planned.achieved else None,
        "cut": planned is None,
        "decisions": len(trees), "expanded": sum(t.expanded for t in trees), "ticks": sum(t.ticks for t in trees),
        "ms_per_decision": 1000 * sum(cpu) / len(cpu) if cpu else 0.0,
        "ms_total": 1000 * sum(cpu),
    }


def alone_pattern(record) -> str:
    """How a run of the network alone that missed its goals went: it *stalls* when most
    ticks select nothing, it *loops* when its last selections repeat a short cycle."""
    if record.achieved:
        return ""
    if record.selections < record.ticks / 2:
        return f"stalls: {record.selections} selections in {record.ticks} ticks"
    tail = record.sequence[-12:]
    for period in range(1, 7):
        if len(tail) >= 2 * period and all(tail[i] == tail[i - period] for i in range(period, len(tail))):
            return f"loops: {' / '.join(tail[-period:])}"
    return f"wanders: {record.selections} selections"


def show(value) -> str:
    return "—" if value is None else str(value)


def table(rows: list[dict]) -> str:
    lines = ["| instance | ops | optimum (BFS) | pyperplan BFS | network alone | with planning | decisions "
             "| expanded | ticks | CPU ms / decision | CPU ms total |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        alone = show(r["alone"]) if r["alone"] is not None else f"fails ({r['alone_behavior']})"
        planned = show(r["planned"]) if r["planned"] is not None else ("cut" if r["cut"] else "fails")
        lines.append(f"| {r['name']} | {r['operators']} | {show(r['optimum'])} | {show(r['pyperplan'])} | {alone} "
                     f"| {planned} | {r['decisions']} | {r['expanded']} | {r['ticks']} | {r['ms_per_decision']:.1f} "
                     f"| {r['ms_total']:.0f} |")
    return "\n".join(lines)


def summary(rows: list[dict]) -> str:
    small = [r for r in rows if r["operators"] <= ACCEPTANCE_OPERATORS]
    solved = [r for r in small if r["planned"] is not None]
    known = [r for r in solved if r["optimum"]]
    ratios = [r["planned"] / r["optimum"] for r in known]
    optimal = sum(r["planned"] == r["optimum"] for r in known)
    longer = sum(r["planned"] > r["optimum"] for r in known)
    alone = sum(r["alone"] is not None for r in small)
    agree = [r for r in rows if r["pyperplan"] is not None and r["optimum"] is not None]
    lines = [
        f"instances with at most {ACCEPTANCE_OPERATORS} operators: {len(small)}; with planning solved within "
        f"{MAX_SELECTIONS} selections: {len(solved)}; network alone: {alone}",
        f"plans of optimal length: {optimal} of {len(known)}; longer than optimal: {longer}; "
        f"mean plan length / optimum: {sum(ratios) / len(ratios):.3f}" if ratios else "no optimum known",
        f"CPU ms per decision, mean over these instances: "
        f"{sum(r['ms_per_decision'] for r in small) / max(1, len(small)):.1f}; "
        f"mean of total planning CPU ms per run: {sum(r['ms_total'] for r in small) / max(1, len(small)):.1f}",
        (f"pyperplan's BFS agrees with ours on {sum(r['pyperplan'] == r['optimum'] for r in agree)} of "
         f"{len(agree)} instances" if agree else "pyperplan not installed: no independent optimum"),
    ]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    rows = []
    with tempfile.TemporaryDirectory() as directory:
        for instance, domain, problem in pddl_corpus.write(directory):
            row = measure(instance, domain, problem, 50 if quick else None)
            if row is None:
                continue
            rows.append(row)
            print(f"  {row['name']}: done", file=sys.stderr, flush=True)
    print("STRIPS corpus, symbolic world, settings as `bnc import` writes them (CPU time; shared machine)\n")
    print(table(rows))
    print()
    print(summary(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
