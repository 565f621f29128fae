"""The C backend's speed: compiled networks against the interpreter, in the same run.

- Ticks per second of the compiled Khepera network and of compiled random networks of
  1,000 behaviors (mkc and maes89; the networks and inputs of bench_interpreter.py: 3
  preconditions, 3 adds, 1 delete over 2N state propositions, fresh random truths every
  tick: 1,000 input rows, more truth patterns than the interpreter's link cache keeps),
  against `runtime.interpreter.Interpreter` on the same inputs, both in CPU seconds.  The C figure is
  measured inside a small C driver (below), so it is the generated code's speed, not
  ctypes'; inputs are read from a precomputed table of `NAME_inputs` structs, as from a
  robot's sensor buffer (the interpreter likewise gets its records ready-made).
- The time of one generated breadth-2 / depth-8 symbolic decision (`NAME_plan`) on the
  symbolic Khepera model, and on a variant whose goals are unreachable (so the tree is
  grown to its full depth), against `runtime.planner.Planner` on the same model.

Targets (issue 6): >= 100x the interpreter on Khepera, >= 10x at 1,000 behaviors, a
b2/d8 symbolic decision under 1 ms.  Run: ``python benchmarks/bench_c.py [--quick]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT.parent / "tests"))

import bndsl  # noqa: E402
from bndsl import codegen, ir  # noqa: E402
from bench_interpreter import count_arrays, khepera_inputs, random_counts, random_network  # noqa: E402
from bndsl.runtime import c_backend  # noqa: E402
from bndsl.runtime.interpreter import Interpreter  # noqa: E402
from timing import rate  # noqa: E402

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include "@P@.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* bench ticks FILE ROWS N_INPUT_VALUES N_COUNTS SECONDS | bench plan SECONDS */
int main(int argc, char **argv)
{
    static @P@_state state;
    static @P@_inputs inputs;
    static @P@_outputs outputs;
    long done = 0, checksum = 0;
    double start, elapsed;
    @P@_init(&state);
    @P@_init_inputs(&inputs);
    if (argc == 7 && strcmp(argv[1], "ticks") == 0) {
        long rows = atol(argv[3]), width = atol(argv[4]), counts = atol(argv[5]), r;
        double seconds = atof(argv[6]);
        double *values = malloc(sizeof(double) * (size_t)(rows * (width + counts) + 1));
        int *truths = malloc(sizeof(int) * (size_t)(rows * counts + 1));
        @P@_inputs *table = malloc(sizeof(@P@_inputs) * (size_t)rows);
        FILE *file = fopen(argv[2], "rb");
        if (!values || !truths || !table || !file
            || fread(values, sizeof(double), (size_t)(rows * (width + counts)), file)
                   != (size_t)(rows * (width + counts))) {
            return 1;
        }
        fclose(file);
        for (r = 0; r < rows; ++r) {   /* inputs as structs, counts as ints, up front: the sensor
                                          buffer a host hands over */
            long i;
            @P@_init_inputs(&table[r]);
            if (width) {
                @P@_inputs_from_doubles(&table[r], values + r * (width + counts));
            }
            for (i = 0; i < counts; ++i) {
                truths[r * counts + i] = (int)values[r * (width + counts) + width + i];
            }
        }
        start = now();
        do {
            for (r = 0; r < rows; ++r) {
                if (counts) {
                    memcpy(state.count, truths + r * counts, sizeof(int) * (size_t)counts);
                }
                checksum += @P@_step(&state, &table[r], &outputs);
                ++done;
            }
            elapsed = now() - start;
        } while (elapsed < seconds);
        printf("%ld %.9f %ld\n", done, elapsed, checksum);
        free(values);
        free(truths);
        free(table);
        return 0;
    }
#ifdef @PU@_PLAN_DEPTH
    if (argc == 3 && strcmp(argv[1], "plan") == 0) {
        static @P@_planner planner;
        double seconds = atof(argv[2]);
        long nodes = 0;
        start = now();
        do {
            checksum += @P@_plan(&planner, &state, &inputs, 0);
            nodes = @P@_plan_nodes(&planner);
            ++done;
            elapsed = now() - start;
        } while (elapsed < seconds);
        printf("%ld %.9f %ld %ld\n", done, elapsed, checksum, nodes);
        return 0;
    }
#endif
    return 2;
}
"""




OPT_LEVELS = ("-O2", "-O3")
"""The builds measured: -O2, what the backend and the acceptance build use, and -O3, a usual
release setting (neither lets the compiler reassociate or contract floating-point
arithmetic, so both give the same trace)."""


def driver(network: ir.Network, rule: str | None = None, flags: tuple[str, ...] = ()) -> Path:
    generated = codegen.generate(network, rule=rule)
    text = DRIVER.replace("@PU@", generated.context.PREFIX).replace("@P@", generated.context.prefix)
    return c_backend.build(generated, "exe", extra_flags=flags, extra_files={"bench.c": text})


def paired(py_rate, c_rate, budget: float, repeats: int):
    """The interpreter's median rate, and per optimization level the C median rate and the
    (lowest, median, highest) of the per-run ratios.  The two sides alternate, each run
    timing the interpreter and then every C build for ``budget / repeats`` CPU seconds, so a
    change in the machine's load reaches both sides of a ratio alike."""
    share = budget / repeats
    py_runs, c_runs = [], {flag: [] for flag in OPT_LEVELS}
    for _ in range(repeats):
        py_runs.append(py_rate(share))
        for flag in OPT_LEVELS:
            c_runs[flag].append(c_rate(share, (flag,)))
    out = {}
    for flag, runs in c_runs.items():
        ratios = sorted(c / py for c, py in zip(runs, py_runs))
        out[flag] = (statistics.median(runs), (ratios[0], statistics.median(ratios), ratios[-1]))
    return statistics.median(py_runs), out


def c_tick_rater(network: ir.Network, rows: np.ndarray, n_inputs: int, directory: Path, rule=None):
    """``rate(budget, flags)``: compiled ticks per CPU second of ``network`` on ``rows``.
    The rows file is written once and each build made once; a call only runs the driver."""
    data = directory / f"{network.name}-{rule}.bin"
    data.write_bytes(np.ascontiguousarray(rows, dtype=np.float64).tobytes())
    binaries = {flag: driver(network, rule, (flag,)) for flag in OPT_LEVELS}

    def rate_of(budget: float, flags: tuple[str, ...]) -> float:
        out = subprocess.run([str(binaries[flags[0]]), "ticks", str(data), str(len(rows)), str(n_inputs),
                              str(rows.shape[1] - n_inputs), str(budget)], capture_output=True, text=True,
                             check=True)
        done, elapsed, _ = out.stdout.split()
        return int(done) / float(elapsed)
    return rate_of


def c_plan_time(network: ir.Network, budget: float) -> tuple[float, int]:
    out = subprocess.run([str(driver(network)), "plan", str(budget)], capture_output=True, text=True, check=True)
    done, elapsed, _, nodes = out.stdout.split()
    return float(elapsed) / int(done), int(nodes)


def py_plan_time(network: ir.Network, budget: float) -> tuple[float, int]:
    from bndsl.runtime.planner import Planner
    from bndsl.runtime.worlds.symbolic import SymbolicModel

    interpreter = Interpreter(network)
    planner = Planner(interpreter, SymbolicModel(interpreter, network.init), network.plan)
    times, nodes = [], 0
    start = time.process_time()
    while time.process_time() - start < budget or not times:
        t = time.process_time()
        tree = planner.build(interpreter.initial_state())
        times.append(time.process_time() - t)
        nodes = tree.nodes
    return sum(times) / len(times), nodes


def khepera_rows(records: list[dict]) -> np.ndarray:
    return np.array([[*r["ir"], *r["light"], r["battery"], r["light_dist"], float(r["in_area"])] for r in records])


def count_rows(network: ir.Network, records: list[dict]) -> np.ndarray:
    names = [s.name for s in network.sensors]
    return np.array([[float(r.get(n, False)) for n in names] for r in records])


def unreachable(network: ir.Network) -> ir.Network:
    """The network with every add of a goal's sensor dropped: no leaf achieves a goal, so
    the tree is grown to its full depth wherever two behaviors are executable."""
    targets = {g.sensor for g in network.goals if g.sensor is not None}
    behaviors = tuple(dataclasses.replace(b, add_sensors=tuple(s for s in b.add_sensors if s not in targets),
                                          add_goals=()) for b in network.behaviors)
    return dataclasses.replace(network, name=network.name + "_unreachable", behaviors=behaviors,
                               plan=dataclasses.replace(network.plan, transpositions=False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short timing budgets")
    args = parser.parse_args(argv)
    budget = 0.9 if args.quick else 5.0
    if not c_backend.available():
        print("bench_c: no C compiler, skipped")
        return 0
    repeats = 3 if args.quick else 5
    rows = []
    khepera = bndsl.load(ROOT.parent / "examples" / "khepera.bn")
    records = khepera_inputs(2000)
    interpreter = Interpreter(khepera)
    state = interpreter.initial_state()
    scratch = Path(tempfile.mkdtemp(prefix="bench_c-"))
    rows.append(("khepera", 4, ">= 100x", *paired(
        lambda b: rate(lambda r: interpreter.tick(state, r), records, b),
        c_tick_rater(khepera, khepera_rows(records), 19, scratch), budget, repeats)))
    for rule in ("mkc", "maes89"):
        network = random_network(1000, rule=rule)
        records = random_counts(network, 1000)   # more patterns than the interpreter's cache holds
        interpreter = Interpreter(network)
        state = interpreter.initial_state()
        arrays = count_arrays(network, records)
        rows.append((f"random-1000 ({rule})", 1000, ">= 10x", *paired(
            lambda b: rate(lambda c: interpreter.tick(state, {}, counts=c), arrays, b),
            c_tick_rater(network, count_rows(network, records), 0, scratch, rule), budget, repeats)))
    shutil.rmtree(scratch)
    print(f"ticks per CPU second, median of {repeats} alternating runs of {budget / repeats:.2f} s each;"
          " ratio: median [lowest-highest] of the runs' own ratios")
    print(f"{'network':<22}{'behaviors':>10}{'interpreter':>13}{'C -O2':>12}{'ratio':>18}"
          f"{'C -O3':>12}{'ratio':>18}  target")
    for name, size, target, py, by_flags in rows:
        cells = ""
        for flag in OPT_LEVELS:
            c, (low, mid, high) = by_flags[flag]
            cells += f"{c:>12,.0f}{f'{mid:,.0f}x [{low:,.0f}-{high:,.0f}]':>18}"
        print(f"{name:<22}{size:>10,}{py:>13,.0f}{cells}  {target}")
    print()
    print(f"{'symbolic decision (b2/d8)':<34}{'nodes':>7}{'C ms':>10}{'Python ms':>12}{'ratio':>9}  target")
    symbolic = bndsl.load(ROOT.parent / "examples" / "khepera_symbolic.bn")
    for network in (dataclasses.replace(symbolic, plan=dataclasses.replace(symbolic.plan, transpositions=False)),
                    unreachable(symbolic)):
        c_time, c_nodes = c_plan_time(network, budget / repeats)
        py_time, py_nodes = py_plan_time(network, budget / repeats)
        assert c_nodes == py_nodes, (c_nodes, py_nodes)
        print(f"{network.name:<34}{c_nodes:>7}{c_time * 1e3:>10.4f}{py_time * 1e3:>12.3f}{py_time / c_time:>8,.0f}x  < 1 ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
