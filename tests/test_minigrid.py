"""`--world gym:ENV_ID` on the MiniGrid tasks of `examples/minigrid/`: every task is solved
with and without planning on a few seeds, the optimum is a true shortest solution, and the
adapter's errors, plots and traces."""

from __future__ import annotations

import copy
import json
from collections import deque
from pathlib import Path

import pytest

pytest.importorskip("minigrid")

from bndsl.cli import main as cli  # noqa: E402

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "minigrid"
TASKS = [
    ("doorkey", "MiniGrid-DoorKey-5x5-v0"),
    ("doorkey", "MiniGrid-DoorKey-8x8-v0"),
    ("doorkey", "MiniGrid-DoorKey-16x16-v0"),
    ("unlock", "MiniGrid-Unlock-v0"),
    ("unlockpickup", "MiniGrid-UnlockPickup-v0"),
    ("keycorridor", "MiniGrid-KeyCorridorS3R3-v0"),
]
SUMMARY_KEYS = {"ticks", "selections", "sequence", "goals", "achieved", "stop", "reward", "env_steps", "world",
                "plan", "optimum", "world_summary"}


def bnc(capsys, *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.parametrize("program, env_id", TASKS)
@pytest.mark.parametrize("plan", [(), ("--plan",)], ids=["network", "planning"])
def test_task_is_solved_as_the_readme_runs_it(capsys, program, env_id, plan):
    for seed in ("1", "2"):
        status, out, err = bnc(capsys, "run", str(EXAMPLES / f"{program}.bn"), "--world", f"gym:{env_id}",
                               "--seed", seed, "--json", *plan)
        assert status == 0, err
        summary = json.loads(out.strip().splitlines()[-1])
        assert SUMMARY_KEYS <= set(summary)
        assert summary["achieved"] and summary["stop"] == "goals", summary
        assert 0 < summary["reward"] <= 1 and summary["env_steps"] >= 1
        assert summary["optimum"] is None or summary["optimum"] <= summary["env_steps"]
        assert summary["world_summary"]["terminated"]


def brute_force_optimum(env_id: str, seed: int) -> int:
    """Breadth-first search over deep copies of the real environment (all six actions)."""
    import gymnasium

    env = gymnasium.make(env_id)
    env.reset(seed=seed)
    start = env.unwrapped
    seen = {(start.hash(), None)}
    queue = deque([(start, 0)])
    while queue:
        game, depth = queue.popleft()
        for action in range(6):
            child = copy.deepcopy(game)
            _, _, terminated, _, _ = child.step(action)
            if terminated:
                return depth + 1
            carried = None if child.carrying is None else child.carrying.type
            key = (child.hash(), carried)
            if key not in seen:
                seen.add(key)
                queue.append((child, depth + 1))
    raise AssertionError("no solution")


@pytest.mark.parametrize("env_id, seed", [("MiniGrid-DoorKey-5x5-v0", 1), ("MiniGrid-DoorKey-5x5-v0", 4)])
def test_optimum_is_the_shortest_solution(env_id, seed):
    import gymnasium

    from bndsl.runtime.worlds.minigrid import DoorKey

    env = gymnasium.make(env_id)
    env.reset(seed=seed)
    host = DoorKey()
    host.reset(env)
    assert host.optimum(env) == brute_force_optimum(env_id, seed)


def test_unknown_environment_and_missing_host_are_one_line(capsys, tmp_path):
    status, _, err = bnc(capsys, "run", str(EXAMPLES / "doorkey.bn"), "--world", "gym:MiniGrid-NoSuchTask-v0")
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "not installed or registered" in err and "pip install 'bndsl[gym]'" in err
    program = tmp_path / "hostless.bn"
    program.write_text((EXAMPLES / "unlock.bn").read_text().replace("# host:", "# (no host)"))
    status, _, err = bnc(capsys, "run", str(program), "--world", "gym:MiniGrid-Unlock-v0")
    assert status == 1 and "needs a host" in err and "# host: module:Class" in err


def test_plot_has_frames_and_trace_has_step_rewards(capsys, tmp_path):
    plot, trace = tmp_path / "run.png", tmp_path / "trace.jsonl"
    status, _, err = bnc(capsys, "run", str(EXAMPLES / "unlock.bn"), "--world", "gym:MiniGrid-Unlock-v0",
                         "--seed", "1", "--plot", str(plot), "--trace", str(trace))
    assert status == 0, err
    assert plot.stat().st_size > 20_000
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    assert lines[0]["record"] == "header"
    lines = [line for line in lines if "record" not in line]        # the tick lines
    assert [line["world"]["env_steps"] for line in lines] == sorted(line["world"]["env_steps"] for line in lines)
    assert lines[-1]["world"]["reward"] > 0 and all(line["world"]["reward"] == 0 for line in lines[:-1])
    assert lines[-1]["world"]["return"] == lines[-1]["world"]["reward"]


def test_experiment_reports_env_steps_against_the_optimum(capsys, tmp_path):
    status, out, err = bnc(capsys, "experiment", str(EXAMPLES / "unlock.bn"), "--world", "gym:MiniGrid-Unlock-v0",
                           "--trials", "2", "--workers", "0", "--out", str(tmp_path))
    assert status == 0, err
    assert "mean env_steps" in out and "optimum" in out
    document = json.loads((tmp_path / "results.json").read_text())
    assert document["statistics"]["conditions"]["planning"]["success_rate"] == 1.0
    assert (tmp_path / "frames.png").stat().st_size > 0


def test_a_task_outside_the_behaviors_fails_cleanly(capsys):
    # A ball blocks the door: no behavior moves it, so nothing becomes executable after the
    # key is in hand; the run ends at the tick limit, and the optimum still counts the moves.
    status, out, err = bnc(capsys, "run", str(EXAMPLES / "keycorridor.bn"), "--world", "gym:MiniGrid-BlockedUnlockPickup-v0",
                           "--seed", "1", "--max-ticks", "5", "--json")
    assert status == 0, err
    summary = json.loads(out.strip().splitlines()[-1])
    assert not summary["achieved"] and summary["stop"] == "max_ticks" and summary["optimum"] > summary["env_steps"]
