"""Faults around a sweep: signals, a dead parent, a second writer, a tampered result file,
a closed stdout; and censored episodes in the summary."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")
QUICK = ["--param", "gamma=40:80:20", "--param", "phi=10,20", "--trials", "2", "--seed", "3", "--max-ticks", "300"]
SLOW = ["--param", "gamma=20,30", "--trials", "40", "--max-ticks", "600"]
"""Episodes that never reach the goal (about 0.1 s each): a sweep that lasts."""


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            children.setdefault(int(fields[1]), []).append(int(entry.name))
    found, stack = set(), [pid]
    while stack:
        for child in children.get(stack.pop(), []):
            found.add(child)
            stack.append(child)
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def start_slow_sweep(out: Path) -> subprocess.Popen:
    command = [sys.executable, "-m", "bndsl", "sweep", ROBOT, "--world", "symbolic", *SLOW, "--out", str(out),
               "--workers", "2"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        csv_path = out / "results.csv"
        if csv_path.exists() and len(csv_path.read_text().splitlines()) >= 3:
            return process
        time.sleep(0.05)
    process.kill()
    pytest.fail("the sweep wrote no rows")


def wait_gone(pids: set[int], seconds: float = 15.0) -> set[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(alive(p) for p in pids):
        time.sleep(0.1)
    return {p for p in pids if alive(p)}


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process tree from /proc")
def test_a_second_writer_stops_and_sigterm_ends_sweep_and_workers(tmp_path, capsys):
    out = tmp_path / "out"
    process = start_slow_sweep(out)
    try:
        workers = descendants(process.pid)
        assert len(workers) >= 2
        status = main(["sweep", ROBOT, "--world", "symbolic", *SLOW, "--out", str(out), "--workers", "0", "--resume"])
        err = capsys.readouterr().err
        assert status == 2 and f"another bnc sweep (pid {process.pid}) is writing there" in err
        assert len(err.strip().splitlines()) == 1
        process.send_signal(signal.SIGTERM)
        _, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert "interrupted with" in stderr and "--resume" in stderr and "Traceback" not in stderr
    assert wait_gone(workers) == set()
    assert json.loads((out / "results.json").read_text())["finished"] >= 2


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process tree from /proc")
def test_workers_end_when_the_sweep_is_killed(tmp_path):
    process = start_slow_sweep(tmp_path / "out")
    try:
        workers = descendants(process.pid)
        assert len(workers) >= 2
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        process.kill()
        process.communicate()
    assert wait_gone(workers) == set()


def _sweep(out: Path, *extra: str) -> int:
    return main(["sweep", ROBOT, "--world", "symbolic", *QUICK, "--out", str(out), "--workers", "0", *extra])


def test_resume_validates_every_row_and_reruns_what_does_not_match(tmp_path, capsys):
    whole, tampered = tmp_path / "whole", tmp_path / "tampered"
    assert _sweep(whole) == 0 and _sweep(tampered) == 0
    capsys.readouterr()
    lines = (tampered / "results.csv").read_text().splitlines(keepends=True)
    header, first, second = lines[0], lines[1], lines[2]
    cells = first.rstrip("\n").split(",")
    edited_seed = ",".join(cells[:3] + [str(int(cells[3]) + 1)] + cells[4:]) + "\n"
    foreign = ",".join(["99.0"] + cells[1:]) + "\n"
    trial_7 = ",".join(cells[:2] + ["7"] + cells[3:]) + "\n"
    trial_x = ",".join(cells[:2] + ["x"] + cells[3:]) + "\n"
    trial_minus = ",".join(cells[:2] + ["-1"] + cells[3:]) + "\n"
    body = [edited_seed, second, *lines[3:], foreign, trial_7, trial_x, trial_minus, second]
    (tampered / "results.csv").write_text(header + "".join(body))
    assert _sweep(tampered, "--resume") == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert "6 rows of" in err and "do not match this sweep and will run again" in err
    assert "is not the seed of trial 0" in err
    assert "12 of 12 episodes" in out and "; 1 ran" in out
    assert (tampered / "results.csv").read_text() == (whole / "results.csv").read_text()
    assert (tampered / "results.json").read_text() == (whole / "results.json").read_text()


def test_censored_episodes_are_counted_apart_and_left_out_of_means(tmp_path, capsys):
    out = tmp_path / "out"
    assert _sweep(out) == 0
    table = capsys.readouterr().out
    document = json.loads((out / "results.json").read_text())
    assert document["censored"] == 4
    for entry in document["summary"]:
        rows = [r for r in document["results"] if r["setting"] == entry["setting"]]
        achieved = [r["selections"] for r in rows if r["achieved"]]
        assert entry["censored"] == sum(r["censored"] for r in rows) == len(rows) - len(achieved)
        assert entry["mean"] == (sum(achieved) / len(achieved) if achieved else None)
    assert "censored" in table.splitlines()[2] and "censored: episodes that never reached the goal" in table


def test_the_plot_is_written_when_stdout_closes(tmp_path):
    out = tmp_path / "out"
    command = (f"{sys.executable} -m bndsl sweep {ROBOT} --world symbolic {' '.join(QUICK)} --out {out} "
               f"--workers 0 | head -c 1")
    result = subprocess.run(["sh", "-c", command], capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert "Traceback" not in result.stderr and "Exception ignored" not in result.stderr, result.stderr
    assert (out / "sweep.png").stat().st_size > 0
