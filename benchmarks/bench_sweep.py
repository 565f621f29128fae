"""Sweep throughput: episodes per second on 1 and 2 local worker processes, and the speed-up.

The workload is a real sweep (`bndsl.runtime.sweep_loop.run_sweep`, results written to a temporary
directory as `bnc sweep` does): the Khepera battery network, no planning, three values of
θ × N trials, each episode 1000 ticks of the pymunk world (~0.15 s).  Times are wall-clock
for the whole sweep, pool start-up included, best of two.  Also shown: the same sweep in
this process (the cost of one episode without any task overhead) and, with ``--dask``, on
a Dask `LocalCluster` of two worker processes on 127.0.0.1 (the scale-out path's overhead).
Then, with a timing wrapper around each episode, the workers' *occupancy* (time inside
episodes / workers x elapsed) and the episodes' CPU share (CPU time / wall time), which
separate what the executor does (keep every worker busy) from what the machine gives.
Target (issue 7): speed-up 2 workers / 1 worker >= 1.7 on the 2-core machine.  The machine
is shared, and Linux's autogroup scheduling divides the CPUs between *sessions*, so under
other sessions' load the speed-up says more about the load than about the executor; the
script prints the load average and says so.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import bndsl
from bndsl.runtime.execution import DaskExecutor, InlineExecutor, ProcessExecutor
from bndsl.runtime.sweep import ResultStore, SweepDefinition, parse_parameter, run_task
from bndsl.runtime.sweep_loop import run_sweep

ROOT = Path(__file__).resolve().parents[1]
PROGRAM = ROOT / "examples" / "khepera.bn"
TICKS = 1000


def workload(trials: int) -> SweepDefinition:
    return SweepDefinition(program=str(PROGRAM), program_sha256="bench", network=bndsl.load(str(PROGRAM)),
                           world="khepera", parameters=(parse_parameter("theta=30,45,60"),), trials=trials,
                           seed=1, max_ticks=TICKS)


def time_sweep(definition: SweepDefinition, make_executor) -> tuple[float, list]:
    """Wall time of one full sweep (executor start-up included) and its rows."""
    with tempfile.TemporaryDirectory() as tmp:
        store = ResultStore.prepare(Path(tmp) / "out", definition, resume=False)
        start = time.perf_counter()
        with make_executor() as executor:
            run_sweep(store, executor)
        return time.perf_counter() - start, store.ordered_rows()


def timed_task(definition: SweepDefinition, setting_index: int, trial: int, seed: int) -> tuple[float, float]:
    """`run_task` on a worker, returning (CPU seconds, wall seconds) of the episode."""
    cpu, wall = time.process_time(), time.perf_counter()
    run_task(definition, setting_index, trial, seed)
    return time.process_time() - cpu, time.perf_counter() - wall


def occupancy(definition: SweepDefinition, workers: int) -> tuple[float, float]:
    """(worker occupancy, CPU share) of a sweep on ``workers`` local processes.

    Occupancy is the time the workers spent inside episodes over workers x elapsed time:
    near 1 when the executor keeps every worker busy.  CPU share is the CPU time those
    episodes got over their wall time: near 1 on an idle machine, lower when other
    processes hold the cores.  Speed-up = workers x occupancy x (CPU share / 1-worker share).
    """
    with ProcessExecutor(workers, ("bndsl.runtime.sweep", "bndsl.runtime.worlds.khepera_host")) as executor:
        start = time.perf_counter()
        values = [o.value for o in executor.run(timed_task, definition, definition.tasks())]
        elapsed = time.perf_counter() - start
    cpu, wall = sum(v[0] for v in values), sum(v[1] for v in values)
    return wall / (workers * elapsed), cpu / wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="trials per setting (3 settings)")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--dask", action="store_true", help="also time a LocalCluster of 2 workers")
    parser.add_argument("--quick", action="store_true", help="6 trials, one repeat (a smoke run)")
    args = parser.parse_args()
    if args.quick:
        args.trials, args.repeats = 6, 1
    load_before = os.getloadavg()[0]
    definition = workload(args.trials)
    episodes = definition.task_count
    print(f"bnc sweep throughput: khepera.bn, theta=30,45,60 x {args.trials} trials = {episodes} episodes "
          f"of {TICKS} ticks, best of {args.repeats}")
    print(f"{'executor':<28} {'seconds':>8} {'episodes/s':>11}")
    preload = ("bndsl.runtime.sweep", "bndsl.runtime.worlds.khepera_host")
    configurations = [("in this process", InlineExecutor),
                      ("1 local worker", lambda: ProcessExecutor(1, preload)),
                      ("2 local workers", lambda: ProcessExecutor(2, preload))]
    best: dict[str, float] = {}
    reference = None
    for _ in range(args.repeats):           # interleaved, so a burst of other load hits every row alike
        for name, make in configurations:
            seconds, rows = time_sweep(definition, make)
            reference = reference or rows
            assert rows == reference, f"{name} gave other results"
            best[name] = min(best.get(name, float("inf")), seconds)
    if args.dask:
        from distributed import LocalCluster

        name = "Dask LocalCluster, 2 workers"
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address="127.0.0.1:0") as cluster:
            for _ in range(args.repeats):
                seconds, rows = time_sweep(definition, lambda: DaskExecutor(cluster.scheduler_address))
                assert rows == reference, "Dask gave other results"
                best[name] = min(best.get(name, float("inf")), seconds)
    rates = {name: episodes / seconds for name, seconds in best.items()}
    for name, seconds in best.items():
        print(f"{name:<28} {seconds:>8.2f} {rates[name]:>11.1f}")
    busy = {}
    for workers in (1, 2):
        busy[workers], share = occupancy(definition, workers)
        print(f"{workers} worker{'s' if workers > 1 else ''}: occupancy {busy[workers]:.2f}, "
              f"CPU share of the episodes {share:.2f}")
    print(f"speed-up if every episode had a core to itself (2 x occupancy ratio): {2 * busy[2] / busy[1]:.2f}")
    speedup = rates["2 local workers"] / rates["1 local worker"]
    print(f"speed-up 2 workers / 1 worker: {speedup:.2f}  (target >= 1.7: {'met' if speedup >= 1.7 else 'NOT met'})")
    print(f"load average before/after: {load_before:.1f}/{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    if _autogroup():
        print("note: the kernel shares the CPUs between sessions (sched_autogroup), so while other sessions keep\n"
              "the cores busy this benchmark's session gets the same share with 2 workers as with 1: the speed-up\n"
              "measures the machine's load then, and only approaches the executor's on an idle machine")
    print(f"task overhead, 1 worker vs in this process: {rates['in this process'] / rates['1 local worker']:.2f}x")


def _autogroup() -> bool:
    try:
        return Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
    except OSError:
        return False


if __name__ == "__main__":
    main()
