"""The Khepera world behind the run loop and the planner: interface checks, the forward
model, and the reference program run end to end (network alone and with planning)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

import bndsl
from bndsl.cli import main as cli
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.runner import run
from bndsl.runtime.worlds import create_world
from bndsl.runtime.worlds.khepera import KheperaWorld, Pose, start_poses
from bndsl.runtime.worlds.khepera_host import KheperaHost, check_interface, parse_options
from bndsl.runtime.worlds.khepera_noise import NO_NOISE

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "khepera.bn"
NEAR_POSE = Pose(600.0, 820.0, 0.0)          # 275 mm from the lamp, facing it


@pytest.fixture(scope="module")
def network():
    return bndsl.load(EXAMPLE)


def test_interface_is_checked():
    wrong = bndsl.loads("network n\ninput sonar[8] : real\noutput left : real = 0\n"
                        "sensor s = sonar[0] > 1\nbehavior b { pre s do { left = 1 } }\n")
    with pytest.raises(ValueError, match="no input `sonar`"):
        check_interface(wrong)
    wrong_size = bndsl.loads("network n\ninput ir[4] : real\noutput left : real = 0\n"
                             "sensor s = ir[0] > 1\nbehavior b { pre s do { left = 1 } }\n")
    with pytest.raises(ValueError, match="must be `real\\[8\\]`"):
        check_interface(wrong_size)


@pytest.mark.parametrize("options, message", [
    ({"colour": "red"}, "unknown khepera world option"),
    ({"layout": "moon"}, "unknown layout"),
    ({"noise": "loud"}, "noise must be"),
    ({"battery": "-3"}, "battery must be within"),
    ({"pose": "1,2"}, "pose must be"),
    ({"plan_step": "0"}, "plan_step must be"),
])
def test_bad_options_are_one_line_errors(options, message):
    with pytest.raises(ValueError, match=message):
        parse_options(options)


def test_options_reach_the_world(network):
    host = create_world("khepera", network, {"layout": "empty", "noise": "off", "battery": "300",
                                             "pose": "100,200,90", "plan_step": "2"})
    host.reset(7)
    assert host.simulator.layout.name == "empty" and host.simulator.battery == 300.0
    assert host.simulator.pose.x == pytest.approx(100.0) and host.simulator.pose.heading == pytest.approx(math.pi / 2)
    assert host.forward_model().ticks_per_step == 2


def test_model_predictions_are_pure_and_match_the_noise_free_world(network):
    interpreter = Interpreter(network)
    host = KheperaHost(network, noise=NO_NOISE, pose=NEAR_POSE, plan_step=3)
    host.reset(0)
    model = host.forward_model()
    root = model.initial()
    follow = network.behavior_index("follow_light")

    def controller(inputs):
        return interpreter.outputs(follow, inputs)

    child = model.predict(root, follow, controller)
    assert model.predict(root, follow, controller) == child          # same parent, same child
    assert model.key(child) == child.snapshot != root.snapshot
    twin = KheperaWorld("paper", noise=NO_NOISE, pose=NEAR_POSE)
    for _ in range(3):
        twin.act(controller(twin.observe()))
    assert twin.observe() == child.inputs
    assert model.observe(child).counts == tuple(network.init)


def test_planning_does_not_disturb_the_real_world(network):
    interpreter = Interpreter(network)
    straight = network.behavior_index("go_straight")

    def drive(plan_in_between: bool) -> list:
        host = KheperaHost(network, pose=NEAR_POSE)
        host.reset(5)
        for _ in range(40):
            if plan_in_between:
                model = host.forward_model()
                model.predict(model.initial(), straight, lambda inputs: interpreter.outputs(straight, inputs))
            host.act(interpreter.outputs(straight, host.observe().inputs), straight)
        return [host.simulator.capture(), host.history]

    assert drive(True) == drive(False)


def test_network_alone_recharges_and_reports_the_papers_metric(network):
    host = KheperaHost(network, pose=NEAR_POSE)
    record = run(network, host, seed=1, max_ticks=3000, until=network.behavior_index("recharge_battery"))
    assert record.achieved and record.stop == "until"
    summary = host.summary()
    assert summary["selections_to_recharge"] == record.selections
    assert host.simulator.in_area()


def test_planning_recharges_too(network):
    host = KheperaHost(network, pose=NEAR_POSE)
    record = run(network, host, plan=network.plan, planning=True, seed=1, max_ticks=3000,
                 until=network.behavior_index("recharge_battery"))
    assert record.achieved and record.planning.decisions > 0


def test_same_seed_same_run(network):
    def once():
        host = KheperaHost(network)
        record = run(network, host, seed=12, max_ticks=400)
        return record.sequence, host.history, host.summary()
    assert once() == once()


def test_bnc_run_khepera_json(network, capsys):
    status = cli.main(["run", str(EXAMPLE), "--world", "khepera", "--json", "--until", "recharge_battery",
                       "--max-ticks", "3000", "-W", "pose=600,820,0"])
    assert status == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["achieved"] and summary["sequence"][-1] == "recharge_battery"
    assert summary["world_summary"]["selections_to_recharge"] == summary["selections"]


def test_following_the_light_reaches_the_area_from_within_800_mm(network):
    # Network alone from free poses within 800 mm of the lamp (but outside the area).
    lamp = KheperaWorld("paper", noise=NO_NOISE).layout.light
    poses = [p for p in start_poses("paper", 40, seed=21)
             if math.hypot(p.x - lamp[0], p.y - lamp[1]) < 800.0][:8]
    assert len(poses) == 8
    for pose in poses:
        host = KheperaHost(network, pose=pose)
        record = run(network, host, seed=3, max_ticks=4000, until=network.behavior_index("recharge_battery"))
        assert record.achieved, pose


def test_the_network_never_touches_an_obstacle(network):
    # Issue 5: 10,000 ticks from each of 20 random starts, the whole network (wandering,
    # avoiding, following the light, recharging and leaving again), not one contact.
    # The suite runs 2,000 ticks per start; KHEPERA_TOUCH_TICKS=10000 runs the full check
    # (about a minute on 2 cores; it passes, spec/khepera.md).
    ticks = int(os.environ.get("KHEPERA_TOUCH_TICKS", "2000"))
    interpreter = Interpreter(network)
    for seed in range(20):
        host = KheperaHost(network)
        closest = [math.inf]

        def on_tick(result, _host=host):
            closest[0] = min(closest[0], _host.simulator.clearance())

        record = run(network, host, interpreter=interpreter, seed=seed, max_ticks=ticks, on_tick=on_tick)
        assert record.ticks == ticks
        assert closest[0] > 0.0, (seed, closest[0])


def test_bnc_run_trace_is_byte_identical_for_the_same_seed(tmp_path, capsys):
    def trace(name: str, seed: int) -> bytes:
        path = tmp_path / name
        assert cli.main(["run", str(EXAMPLE), "--world", "khepera", "--seed", str(seed), "--max-ticks", "150",
                         "--trace", str(path), "--json"]) == 0
        return path.read_bytes()

    first = trace("a.jsonl", 4)
    assert first == trace("b.jsonl", 4) != trace("c.jsonl", 5)
    assert first.count(b"\n") == 151      # the header, then one line per tick
    capsys.readouterr()


def test_a_program_reading_only_some_inputs_gets_only_those(capsys):
    program = bndsl.loads("network n\ninput battery : real\noutput left : real = 0\n"
                          "sensor low = battery < 500\nbehavior b { pre low do { left = 1 } }\n"
                          "plan { breadth = 1 depth = 2 }\n")
    host = KheperaHost(program, pose=NEAR_POSE)
    host.reset(0)
    assert set(host.observe().inputs) == {"battery"}
    record = run(program, host, plan=program.plan, planning=True, seed=0, max_ticks=5)
    assert record.ticks == 5 and record.sequence == ["b"] * 5
    assert cli.main(["run", str(EXAMPLE.parent / "two_handed_robot.bn"), "--world", "khepera", "--max-ticks", "5"]) == 0
    assert "Traceback" not in capsys.readouterr().err


def test_first_trials_of_the_experiment_recharge_both_ways_and_planning_is_faster(network):
    # Trials 0, 2 and 4 of the README's experiment (seed 2026): same start, same noise.
    from bndsl.runtime.execution import task_seed

    interpreter = Interpreter(network)
    until = network.behavior_index("recharge_battery")
    for trial in (0, 2, 4):
        seed = task_seed(2026, trial)
        alone = run(network, KheperaHost(network), interpreter=interpreter, seed=seed, max_ticks=6000, until=until)
        planned = run(network, KheperaHost(network), interpreter=interpreter, plan=network.plan, planning=True,
                      seed=seed, max_ticks=6000, until=until)
        assert alone.achieved and planned.achieved
        assert planned.selections < alone.selections
