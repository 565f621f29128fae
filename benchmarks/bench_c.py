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
from runtime import c_backend  # noqa: E402
from runtime.interpreter import Interpreter  # noqa: E402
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




def driver(network: ir.Network, rule: str | None = None) -> Path:
    generated = codegen.generate(network, rule=rule)
    text = DRIVER.replace("@PU@", generated.context.PREFIX).replace("@P@", generated.context.prefix)
    return c_backend.build(generated, "exe", extra_files={"bench.c": text})


def c_tick_rate(network: ir.Network, rows: np.ndarray, n_inputs: int, budget: float, rule=None) -> float:
    binary = driver(network, rule)
    with tempfile.NamedTemporaryFile(suffix=".bin", delete=False) as handle:
        handle.write(np.ascontiguousarray(rows, dtype=np.float64).tobytes())
    out = subprocess.run([str(binary), "ticks", handle.name, str(len(rows)), str(n_inputs),
                          str(rows.shape[1] - n_inputs), str(budget)], capture_output=True, text=True, check=True)
    Path(handle.name).unlink()
    done, elapsed, _ = out.stdout.split()
    return int(done) / float(elapsed)


def c_plan_time(network: ir.Network, budget: float) -> tuple[float, int]:
    out = subprocess.run([str(driver(network)), "plan", str(budget)], capture_output=True, text=True, check=True)
    done, elapsed, _, nodes = out.stdout.split()
    return float(elapsed) / int(done), int(nodes)


def py_plan_time(network: ir.Network, budget: float) -> tuple[float, int]:
    from runtime.planner import Planner
    from runtime.worlds.symbolic import SymbolicModel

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
    budget = 0.3 if args.quick else 1.5
    if not c_backend.available():
        print("bench_c: no C compiler, skipped")
        return 0
    rows = []
    khepera = bndsl.load(ROOT.parent / "examples" / "khepera.bn")
    records = khepera_inputs(2000)
    interpreter = Interpreter(khepera)
    state = interpreter.initial_state()
    py = rate(lambda r: interpreter.tick(state, r), records, budget)
    rows.append(("khepera", 4, c_tick_rate(khepera, khepera_rows(records), 19, budget), py, ">= 100x"))
    for rule in ("mkc", "maes89"):
        network = random_network(1000, rule=rule)
        records = random_counts(network, 1000)   # more patterns than the interpreter's cache holds
        interpreter = Interpreter(network)
        state = interpreter.initial_state()
        py = rate(lambda c: interpreter.tick(state, {}, counts=c), count_arrays(network, records), budget)
        c = c_tick_rate(network, count_rows(network, records), 0, budget)
        rows.append((f"random-1000 ({rule})", 1000, c, py, ">= 10x"))
    print(f"{'network':<24}{'behaviors':>10}{'C ticks/s':>14}{'interpreter':>14}{'ratio':>9}  target")
    for name, size, c, py, target in rows:
        print(f"{name:<24}{size:>10,}{c:>14,.0f}{py:>14,.0f}{c / py:>8,.0f}x  {target}")
    print()
    print(f"{'symbolic decision (b2/d8)':<34}{'nodes':>7}{'C ms':>10}{'Python ms':>12}{'ratio':>9}  target")
    symbolic = bndsl.load(ROOT.parent / "examples" / "khepera_symbolic.bn")
    for network in (dataclasses.replace(symbolic, plan=dataclasses.replace(symbolic.plan, transpositions=False)),
                    unreachable(symbolic)):
        c_time, c_nodes = c_plan_time(network, budget)
        py_time, py_nodes = py_plan_time(network, budget)
        assert c_nodes == py_nodes, (c_nodes, py_nodes)
        print(f"{network.name:<34}{c_nodes:>7}{c_time * 1e3:>10.4f}{py_time * 1e3:>12.3f}{py_time / c_time:>8,.0f}x  < 1 ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
