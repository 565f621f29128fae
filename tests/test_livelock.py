"""Livelock detection: a run that alternates the same few behaviors in a small region ends
as `stuck`, with where and which behaviors, in `bnc run` and in the experiment's table."""

from __future__ import annotations

import json
import math

import bndsl
from bndsl.cli import main as cli
from bndsl.runtime.livelock import LivelockDetector
from bndsl.runtime.runner import run
from bndsl.runtime.worlds.khepera import Pose
from bndsl.runtime.worlds.khepera_host import KheperaHost

NAMES = ["a", "b", "c", "d"]

# Two behaviors with the same precondition: the winner's reset hands the next tick to the
# other one, and each turns the robot on the spot the other way.
DITHER = """network dither
input ir[8]   : real
input battery : real
output left  : real = 0
output right : real = 0
sensor clear = max(ir) < 700
goal   keep_turning = battery / 1000
behavior turn_left  { pre clear add keep_turning do { left = -3  right = 3 } }
behavior turn_right { pre clear add keep_turning do { left = 3  right = -3 } }
"""


def feed(detector, ticks, position, selected):
    for tick in range(ticks):
        found = detector.update(selected(tick), position(tick))
        if found is not None:
            return tick + 1, found
    return None, None


def test_alternating_in_a_small_region_is_stuck_after_the_window():
    detector = LivelockDetector(NAMES, window=400, radius=50.0, check_every=50)
    tick, found = feed(detector, 2000, lambda t: (100 + 30 * math.cos(t / 7), 200 + 30 * math.sin(t / 7)),
                       lambda t: t % 2)
    assert tick == 400
    assert found.behaviors == {"a": 200, "b": 200}
    assert found.radius <= 50.0 and math.dist(found.centre, (100, 200)) < 10.0
    assert "a 200, b 200" in found.describe()


def test_progress_many_behaviors_one_behavior_or_no_position_is_not_stuck():
    def stuck(position, selected):
        return feed(LivelockDetector(NAMES, window=400, radius=50.0, check_every=50), 2000, position, selected)[1]

    assert stuck(lambda t: (t * 0.3, 0.0), lambda t: t % 2) is None            # 120 mm a window: moving on
    assert stuck(lambda t: (0.0, 0.0), lambda t: t % 4) is None                # four behaviors in turn
    assert stuck(lambda t: (0.0, 0.0), lambda t: 0) is None                    # charging in place
    assert stuck(lambda t: None, lambda t: t % 2) is None                      # the world has no position


def test_a_dithering_khepera_run_stops_as_stuck_with_where_and_which():
    network = bndsl.loads(DITHER)
    record = run(network, KheperaHost(network, layout="empty", pose=Pose(500.0, 500.0, 0.0)),
                 seed=1, max_ticks=20_000)
    assert record.stop == "stuck" and record.ticks == 4000
    assert set(record.stuck.behaviors) == {"turn_left", "turn_right"}
    assert record.stuck.radius < 5.0


def test_bnc_run_reports_the_stuck_run(tmp_path, capsys):
    source = tmp_path / "dither.bn"
    source.write_text(DITHER)
    command = ["run", str(source), "--world", "khepera", "--layout", "empty", "-W", "pose=500,500,0",
               "--max-ticks", "20000"]
    assert cli.main(command + ["--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["stop"] == "stuck" and summary["ticks"] == 4000
    assert set(summary["stuck"]["behaviors"]) == {"turn_left", "turn_right"}
    assert cli.main(command) == 0
    assert "stuck since tick 0 within" in capsys.readouterr().out


def test_the_experiment_counts_stuck_trials_apart_from_censored_ones():
    from bndsl.runtime.experiment import ExperimentResult, compute_statistics
    from bndsl.runtime.experiment_report import format_table

    stuck = {"since_tick": 500, "tick": 4500, "centre": [115.0, 205.0], "radius_mm": 163.0,
             "behaviors": {"avoid_obstacles": 2600, "go_straight": 1400}}

    def trial(number, condition, selections, stop):
        return {"trial": number, "condition": condition, "selections": selections, "achieved": stop == "until",
                "stop": stop, "stuck": stuck if stop == "stuck" else None, "measures": {}}

    result = ExperimentResult({"seed": 1, "max_ticks": 20000})
    result.trials = [trial(0, "network", 4500, "stuck"), trial(0, "planning", 300, "until"),
                     trial(1, "network", 20000, "max_ticks"), trial(1, "planning", 4400, "stuck"),
                     trial(2, "network", 700, "until"), trial(2, "planning", 350, "until")]
    result.statistics = compute_statistics(result)
    conditions = result.statistics["conditions"]
    assert (conditions["network"]["stuck"], conditions["network"]["censored"], conditions["network"]["achieved"]) == (1, 1, 1)
    assert (conditions["planning"]["stuck"], conditions["planning"]["censored"], conditions["planning"]["achieved"]) == (1, 0, 2)
    table = format_table(result)
    assert "stuck (went round in circles" in table and "network alone 1, with planning 1" in table
    assert "trial 0 (network alone): stuck since tick 500 within 163 mm of (115, 205)" in table
    assert "censored (not achieved within 20000 ticks" in table and "network alone 1, with planning 0" in table
