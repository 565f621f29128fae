"""`bnc sweep` and the execution layer: same results on any executor, recovery, resume, bad input.

Every sweep here runs Maes's two-handed robot in the symbolic world: episodes take a few
milliseconds when the goals are reached and about 0.1 s when they are not (γ = 20 never
gets there; ``--max-ticks`` bounds it), which is how tests make a sweep last long enough
to kill a worker or interrupt it in the middle.  The Dask cluster is a real `LocalCluster`
on 127.0.0.1 with two worker processes, started once for the module and always closed.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import bndsl
from bndsl.cli.main import main
from bndsl.runtime import sweep_episode
from bndsl.runtime.execution import (MAX_TASK_DEATHS, DaskExecutor, ExecutionError, InlineExecutor, ProcessExecutor, Task,
                               open_executor, task_seed)
from bndsl.runtime.sweep import ResultStore, SweepDefinition, SweepError, apply_setting, parse_parameter
from bndsl.runtime.sweep_loop import run_sweep
from bndsl.runtime.sweep_report import bootstrap_interval, summarize

ROOT = Path(__file__).resolve().parents[1]
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")
SWEEP = ["--param", "gamma=40:80:20", "--param", "phi=10,20", "--trials", "2", "--seed", "3", "--max-ticks", "300"]
"""12 quick episodes (2 of the 6 settings never reach the goal and stop at 300 ticks)."""


def sweep(*args: str) -> int:
    return main(["sweep", ROBOT, "--world", "symbolic", *args])


def files(directory: Path) -> tuple[str, str]:
    return (directory / "results.csv").read_text(), (directory / "results.json").read_text()


def definition(trials: int = 2, max_ticks: int = 300, *parameters: str) -> SweepDefinition:
    network = bndsl.load(ROBOT)
    texts = parameters or ("gamma=20,70", "phi=10,20")
    return SweepDefinition(program=ROBOT, program_sha256="x", network=network, world="symbolic",
                           parameters=tuple(parse_parameter(t) for t in texts), trials=trials, seed=5,
                           max_ticks=max_ticks)


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", death_timeout=60) as local:
        yield local


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[str, str]:
    """SWEEP run in this process: what every other executor must reproduce byte for byte."""
    out = tmp_path_factory.mktemp("reference") / "out"
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0") == 0
    return files(out)


# --- parameters and seeds ------------------------------------------------------------------


def test_values_lists_and_inclusive_decimal_ranges():
    assert parse_parameter("gamma=10:50:10").values == (10.0, 20.0, 30.0, 40.0, 50.0)
    assert parse_parameter("theta_decay=0.1:0.3:0.1").values == (0.1, 0.2, 0.3)
    assert parse_parameter("depth=8:2:-3").values == (8, 5, 2)
    assert parse_parameter("plan.breadth=1:3").values == (1, 2, 3)
    assert parse_parameter("params.rule=mkc,maes89").values == ("mkc", "maes89")
    assert parse_parameter("reset_winner=true,false").values == (True, False)
    assert parse_parameter("score=paper,default").values == ("paper", "default")


@pytest.mark.parametrize("text, message", [
    ("foo=1,2", "unknown parameter `foo`"),
    ("gamma=50:10:10", "the range `50:10:10` is empty"),
    ("gamma=1:5:0", "step 0"),
    ("theta=0,10", "theta=0.0: out of range, theta must be a number > 0"),
    ("depth=2.5", "out of range, depth must be an integer >= 1 and <= 32"),
    ("depth=0:4", "depth=0: out of range"),
    ("rule=mkc,fast", "`fast` is not `mkc` or `maes89`"),
    ("rule=1:3", "a range needs a numeric setting"),
    ("gamma=", "no values"),
    ("gamma=1,,2", "an empty value"),
    ("gamma=2,2.0", "listed twice"),
    ("gamma=nan", "not a finite number"),
    ("gamma", "expects NAME=VALUES"),
    ("network.gamma=1", "no setting block `network`"),
])
def test_bad_values_name_the_problem(text, message):
    with pytest.raises(SweepError, match=None) as raised:
        parse_parameter(text)
    assert message in str(raised.value)


def test_apply_setting_replaces_params_and_creates_a_plan_block():
    network = bndsl.load(ROBOT)
    gamma, depth, score = parse_parameter("gamma=35"), parse_parameter("depth=3"), parse_parameter("score=paper")
    changed = apply_setting(network, [gamma, depth, score], [35.0, 3, "paper"])
    assert changed.params.gamma == 35.0 and changed.params.phi == network.params.phi
    assert (changed.plan.depth, changed.plan.score) == (3, "paper")
    assert apply_setting(network, [score], ["default"]).plan.score is None
    assert network.params.gamma == 70.0                     # the checked network is untouched


def test_task_seeds_are_fixed_numbers_and_unrelated_for_neighbours():
    assert task_seed(0, 0) == 1484405855                    # a SeedSequence hash: same everywhere
    seeds = {task_seed(0, trial) for trial in range(1000)} | {task_seed(1, trial) for trial in range(1000)}
    assert len(seeds) == 2000 and all(0 <= s < 2**31 for s in seeds)


def test_settings_are_the_product_first_parameter_slowest():
    work = definition(1, 300, "gamma=20,70", "phi=10,20,40", "rule=mkc,maes89")
    assert work.settings[:3] == [(20.0, 10.0, "mkc"), (20.0, 10.0, "maes89"), (20.0, 20.0, "mkc")]
    assert [work.setting(i) for i in range(len(work.settings))] == work.settings
    assert len(work.tasks()) == work.task_count == 12


def test_plan_settings_need_planning():
    with pytest.raises(SweepError, match="plan setting, but planning is off"):
        definition(1, 300, "depth=2,4")


# --- the execution layer -------------------------------------------------------------------


def _divide(shared: int, value: int) -> float:
    return shared / value


def test_every_executor_reports_failures_as_outcomes_and_keeps_going():
    tasks = [Task(f"divide-{i}", (i,)) for i in range(-3, 4)]
    for executor in (InlineExecutor(), ProcessExecutor(2)):
        with executor:
            outcomes = {o.task.key: o for o in executor.run(_divide, 6, tasks)}
        assert outcomes["divide-0"].error == "ZeroDivisionError: division by zero"
        values = {k: o.value for k, o in outcomes.items() if o.ok}
        assert values == {f"divide-{i}": 6 / i for i in (-3, -2, -1, 1, 2, 3)}


def _exit_on_zero(shared: int, value: int) -> int:
    if value == 0:
        os._exit(1)                                         # a task that kills its worker every time
    return shared + value


def test_a_task_that_always_kills_its_worker_fails_alone():
    executor = ProcessExecutor(2)
    with executor:
        tasks = [Task(str(i), (i,)) for i in range(-3, 4)]
        outcomes = {o.task.key: o for o in executor.run(_exit_on_zero, 10, tasks)}
    assert executor.restarts == 1 + MAX_TASK_DEATHS          # the first death, then two alone
    assert outcomes["0"].error == f"WorkerDied: its worker process died each of the {MAX_TASK_DEATHS} times it ran alone"
    assert {k: o.value for k, o in outcomes.items() if o.ok} == {str(i): 10 + i for i in (-3, -2, -1, 1, 2, 3)}


def test_local_pool_survives_a_killed_worker(tmp_path):
    work = definition(trials=3, max_ticks=1000)             # gamma=20: ~0.1 s per episode
    reference = ResultStore.prepare(tmp_path / "inline", work, resume=False)
    run_sweep(reference, InlineExecutor())
    store = ResultStore.prepare(tmp_path / "pool", work, resume=False)
    executor = ProcessExecutor(2)
    killed = []

    def kill_one(row):
        if not killed:
            killed.append(executor.worker_pids()[0])
            os.kill(killed[0], signal.SIGKILL)

    with executor:
        run_sweep(store, executor, on_row=kill_one)
    assert killed and executor.restarts >= 1
    assert files(tmp_path / "pool") == files(tmp_path / "inline")


# --- Dask ----------------------------------------------------------------------------------


def test_scheduler_results_equal_local_results(cluster, reference, tmp_path):
    assert sweep(*SWEEP, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address) == 0
    assert files(tmp_path / "dask") == reference
    assert sweep(*SWEEP, "--out", str(tmp_path / "pool"), "--workers", "2") == 0
    assert files(tmp_path / "pool") == reference
    document = json.loads(reference[1])
    assert document["complete"] and document["tasks"] == 12 and len(document["results"]) == 12
    assert (tmp_path / "dask" / "sweep.png").stat().st_size > 0


def wait_for_rows(csv_path: Path, lines: int, timeout: float) -> None:
    """Until the running sweep has written ``lines`` lines of ``csv_path`` (header
    included), or ``timeout`` seconds: the signal tests interrupt a sweep mid-way."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if csv_path.exists() and len(csv_path.read_text().splitlines()) >= lines:
            return
        time.sleep(0.02)


def test_sigterm_cancels_the_sweeps_futures_on_the_cluster(cluster, tmp_path):
    """SIGTERM to a `bnc sweep` on Dask: exit 143, and the scheduler is left with no task."""
    from distributed import Client

    out = tmp_path / "out"
    slow = ["--param", "gamma=20,30", "--trials", "40", "--max-ticks", "600"]
    command = [sys.executable, "-m", "bndsl", "sweep", ROBOT, "--world", "symbolic", *slow, "--out", str(out),
               "--scheduler", cluster.scheduler_address, "--connect-timeout", "60"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_rows(out / "results.csv", 3, timeout=90)
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 143, stderr
    assert "--resume" in stderr and "Traceback" not in stderr
    with Client(cluster.scheduler_address, timeout=30) as client:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)):
            time.sleep(0.2)
        assert client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)) == 0


def test_sweep_completes_when_a_dask_worker_is_killed(cluster, tmp_path):
    work = definition(trials=4, max_ticks=1000)
    reference = ResultStore.prepare(tmp_path / "inline", work, resume=False)
    run_sweep(reference, InlineExecutor())
    store = ResultStore.prepare(tmp_path / "dask", work, resume=False)
    killed = []
    with DaskExecutor(cluster.scheduler_address, connect_timeout=60) as executor:
        def kill_one(row):
            if not killed:
                pids = executor.client.run(os.getpid)
                killed.append(pids[sorted(pids)[0]])
                os.kill(killed[0], signal.SIGKILL)

        run_sweep(store, executor, on_row=kill_one)
        executor.client.wait_for_workers(2, timeout=60)     # the nanny restarts it for the next test
    assert killed
    assert files(tmp_path / "dask") == files(tmp_path / "inline")


def test_losing_the_scheduler_ends_the_sweep_and_keeps_what_finished(tmp_path):
    from distributed import LocalCluster

    store = ResultStore.prepare(tmp_path / "out", definition(trials=4, max_ticks=1000), resume=False)
    closing: list[threading.Thread] = []
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as doomed:
        def close_cluster(row):
            if not closing:
                closing.append(threading.Thread(target=doomed.close))
                closing[0].start()

        with pytest.raises(ExecutionError, match="lost the connection to the Dask scheduler at tcp://127.0.0.1:"):
            with DaskExecutor(doomed.scheduler_address, connect_timeout=2) as executor:
                run_sweep(store, executor, on_row=close_cluster)
        closing[0].join(timeout=60)
    kept = json.loads((tmp_path / "out" / "results.json").read_text())
    assert kept["finished"] >= 1 and not kept["complete"] and kept["failed"] == 0


def test_workers_that_cannot_import_the_tasks_are_refused_up_front(cluster):
    with pytest.raises(ExecutionError, match=r"cannot run bndsl tasks \(ModuleNotFoundError: No module named "
                                             r"'runtime_missing'\); install this bndsl on every worker"):
        DaskExecutor(cluster.scheduler_address, connect_timeout=60, requires=("bndsl.runtime.sweep", "runtime_missing"))


def _closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_unreachable_scheduler_is_a_usage_error(tmp_path, capsys):
    out = tmp_path / "out"
    address = f"tcp://127.0.0.1:{_closed_port()}"
    assert sweep(*SWEEP, "--out", str(out), "--scheduler", address, "--connect-timeout", "1") == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"bnc: error: cannot reach the Dask scheduler at {address}") and "\n" not in error
    assert not out.exists()
    with pytest.raises(ExecutionError, match="expected tcp://HOST:PORT"):
        open_executor(scheduler="127.0.0.1:8786")


# --- bad input on the command line ---------------------------------------------------------


@pytest.mark.parametrize("param, message", [
    ("phi_gain=1,2", "unknown parameter `phi_gain`"),
    ("gamma=80:20:20", "the range `80:20:20` is empty"),
    ("delta=-5,50", "delta=-5.0: out of range, delta must be a number >= 0"),
    ("breadth=2,4", "breadth is a plan setting, but planning is off"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, param, message):
    out = tmp_path / "out"
    assert sweep("--param", "phi=10,20", "--param", param, "--out", str(out), "--workers", "0") == 2
    error = capsys.readouterr().err.strip()
    assert message in error and error.startswith("bnc: error:") and "\n" not in error
    assert not out.exists()


def test_an_existing_sweep_needs_resume_and_the_same_definition(reference, tmp_path, capsys):
    out = tmp_path / "out"
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0") == 0
    before = files(out)
    capsys.readouterr()
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0") == 2
    assert "already holds a sweep (add --resume" in capsys.readouterr().err
    assert sweep(*SWEEP, "--trials", "3", "--out", str(out), "--workers", "0", "--resume") == 2
    assert "holds a different sweep (trials differs: 2 there, 3 here)" in capsys.readouterr().err
    swapped = ["--param", "phi=10,20", "--param", "gamma=40:80:20", *SWEEP[4:]]
    assert sweep(*swapped, "--out", str(out), "--workers", "0", "--resume") == 2
    assert "holds a sweep over gamma, phi (in that order), not phi, gamma" in capsys.readouterr().err
    assert files(out) == before == reference
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0", "--resume") == 0   # nothing missing
    assert "12 of 12 episodes, 4 censored (goal not reached); 0 ran" in capsys.readouterr().out


# --- interruption, resume, failures --------------------------------------------------------


def test_interrupt_then_resume_gives_the_uninterrupted_results(tmp_path):
    work = definition(trials=3)
    full = ResultStore.prepare(tmp_path / "full", work, resume=False)
    run_sweep(full, InlineExecutor())
    store = ResultStore.prepare(tmp_path / "cut", work, resume=False)

    def interrupt(row):
        if len(store.rows) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(store, ProcessExecutor(2), on_row=interrupt)
    partial = json.loads((tmp_path / "cut" / "results.json").read_text())
    assert partial["finished"] == 5 and not partial["complete"]
    with open(tmp_path / "cut" / "results.csv", "a") as torn:
        torn.write("20.0,10.0,1,")                           # a row cut short by a kill
    resumed = ResultStore.prepare(tmp_path / "cut", work, resume=True)
    assert len(resumed.missing()) == 12 - 5
    assert len(run_sweep(resumed, ProcessExecutor(2))) == 7
    assert files(tmp_path / "cut") == files(tmp_path / "full")


def test_ctrl_c_on_the_command_line_then_resume(reference, tmp_path):
    """A real SIGINT to a running `bnc sweep`: exit 130, finished rows kept, --resume finishes."""
    out = tmp_path / "out"
    # Enough episodes that the signal, sent once three rows are on disk, lands before the last
    # one even when other processes hold both cores.
    slow = ["--param", "gamma=20,30", "--trials", "60", "--max-ticks", "600"]
    command = [sys.executable, "-m", "bndsl", "sweep", ROBOT, "--world", "symbolic", *slow, "--out", str(out),
               "--workers", "1"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for_rows(out / "results.csv", 3, timeout=60)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 130, stderr
    assert "run the same command with --resume" in stderr and "Traceback" not in stderr
    kept = json.loads((out / "results.json").read_text())
    assert 2 <= kept["finished"] < 120
    assert main(["sweep", ROBOT, "--world", "symbolic", *slow, "--out", str(out), "--workers", "2", "--resume"]) == 0
    main(["sweep", ROBOT, "--world", "symbolic", *slow, "--out", str(tmp_path / "whole"), "--workers", "0"])
    assert files(out) == files(tmp_path / "whole")


def test_a_failed_task_is_reported_with_setting_and_seed_and_retried_on_resume(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    bad_seed = task_seed(3, 1)
    real_episode = sweep_episode.run_episode

    def flaky(network, world, seed, **options):
        if seed == bad_seed and network.params.gamma == 60.0:
            raise RuntimeError("the world fell over")
        return real_episode(network, world, seed, **options)

    monkeypatch.setattr(sweep_episode, "run_episode", flaky)
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0") == 1
    error = capsys.readouterr().err
    assert f"bnc: task failed: gamma=60.0 phi=10.0 trial 1 seed {bad_seed}: RuntimeError: the world fell over" in error
    document = json.loads((out / "results.json").read_text())
    assert document["failed"] == 2 and document["finished"] == 10 and not document["complete"]
    monkeypatch.setattr(sweep_episode, "run_episode", real_episode)
    assert sweep(*SWEEP, "--out", str(out), "--workers", "0", "--resume") == 0
    assert json.loads((out / "results.json").read_text())["complete"]


# --- the summary ---------------------------------------------------------------------------


def test_bootstrap_interval_is_deterministic_and_brackets_the_mean():
    values = [3.0, 5.0, 4.0, 9.0, 6.0]
    low, high = bootstrap_interval(values, np.random.default_rng([1, 2]))
    assert (low, high) == bootstrap_interval(values, np.random.default_rng([1, 2]))
    assert low < np.mean(values) < high and min(values) <= low and high <= max(values)
    assert bootstrap_interval([7.0], np.random.default_rng(0)) == (7.0, 7.0)


def test_summary_ranks_achieving_settings_first_then_fewer_selections(tmp_path):
    work = definition(trials=1)
    store = ResultStore.prepare(tmp_path / "out", work, resume=False)
    run_sweep(store, InlineExecutor())
    ranked = summarize(store)
    assert [e["rank"] for e in ranked] == [1, 2, 3, 4]
    best = ranked[0]
    assert best["setting"]["gamma"] == 70.0 and best["achieved"] == best["episodes"] == 1
    assert all(e["setting"]["gamma"] == 20.0 and e["achieved"] == 0 for e in ranked[2:])
    assert ranked[0]["mean"] <= ranked[1]["mean"]
    assert json.loads((tmp_path / "out" / "results.json").read_text())["summary"] == ranked


def test_one_parameter_gives_a_line_plot_and_a_table(tmp_path, capsys):
    out = tmp_path / "out"
    assert sweep("--param", "gamma=50,70,90", "--out", str(out), "--workers", "0") == 0
    printed = capsys.readouterr().out
    assert "all 3 settings, ranked by episodes achieved, then mean selections" in printed
    assert (out / "sweep.png").read_bytes()[:4] == b"\x89PNG"
