"""The Khepera world on its own: invariants, documented sensor curves, exact save/restore."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bndsl.runtime.worlds.khepera import (
    MOTOR_LIMIT,
    ROBOT_RADIUS,
    BatteryModel,
    KheperaWorld,
    Pose,
    noise_free,
    start_poses,
)
from bndsl.runtime.worlds.khepera_layouts import LAYOUTS, get_layout
from bndsl.runtime.worlds.khepera_noise import DEFAULT_NOISE, NO_NOISE, NoiseConfig, NoiseTable
from bndsl.runtime.worlds.khepera_sensors import (
    IR_MAX,
    IR_RANGE,
    SENSOR_FACING_DEG,
    SENSOR_MOUNT_DEG,
    ir_response,
    light_response,
)


def random_commands(seed: int, ticks: int) -> list[dict]:
    """Full-speed commands that change every 20 ticks: the harshest driver we can think of."""
    rng = np.random.default_rng(seed)
    commands = []
    for _ in range(0, ticks, 20):
        left, right = rng.uniform(-MOTOR_LIMIT, MOTOR_LIMIT, 2).tolist()
        if rng.uniform() < 0.5:
            left = right = MOTOR_LIMIT        # plenty of head-on crashes into walls
        commands.extend([{"left": left, "right": right, "charge": False}] * 20)
    return commands[:ticks]


def test_ir_curve_matches_documentation():
    assert ir_response(0.0) == IR_MAX
    assert ir_response(IR_RANGE) == 0.0
    assert 700.0 < ir_response(30.0) < 710.0          # "> 700 is within ~30 mm"
    values = [ir_response(d) for d in np.linspace(0.0, IR_RANGE, 50)]
    assert all(a >= b for a, b in zip(values, values[1:]))


@pytest.mark.parametrize("gap", [5.0, 20.0, 30.0, 45.0, 60.0])
def test_ir_reading_of_a_wall_ahead(gap):
    # Facing the right-hand wall of the empty arena; the front sensors 2 and 3 are mounted
    # at +-10 degrees on the rim and look straight ahead.
    mount_x = ROBOT_RADIUS * math.cos(math.radians(10.0))
    world = KheperaWorld("empty", noise=NO_NOISE, pose=Pose(1000.0 - mount_x - gap, 500.0, 0.0))
    ir = world.observe()["ir"]
    assert ir[2] == pytest.approx(ir_response(gap), abs=1e-6)
    assert ir[3] == pytest.approx(ir_response(gap), abs=1e-6)
    assert ir[6] == ir[7] == 0.0                       # nothing behind


def test_light_readings_match_the_model():
    world = KheperaWorld("empty", noise=NO_NOISE, pose=Pose(300.0, 400.0, 0.7))
    lx, ly = world.layout.light
    light = world.observe()["light"]
    for i, (mount, facing) in enumerate(zip(SENSOR_MOUNT_DEG, SENSOR_FACING_DEG)):
        m, f = math.radians(mount) + 0.7, math.radians(facing) + 0.7
        px, py = 300.0 + ROBOT_RADIUS * math.cos(m), 400.0 + ROBOT_RADIUS * math.sin(m)
        d = math.hypot(lx - px, ly - py)
        cosine = (math.cos(f) * (lx - px) + math.sin(f) * (ly - py)) / d
        assert light[i] == pytest.approx(light_response(d, cosine), abs=1e-9)


def test_light_reaches_across_the_arena_and_is_bright_only_near_the_lamp():
    assert light_response(0.0, 1.0) == 50.0
    assert light_response(1e9, 1.0) == pytest.approx(500.0)
    assert light_response(119.0, 1.0) < 450.0 < light_response(121.0, 1.0)
    # At 800 mm the side facing the lamp is measurably brighter than the side facing away.
    assert light_response(800.0, -1.0) - light_response(800.0, 1.0) > 8.0
    lamp = get_layout("paper").light
    world = KheperaWorld("paper", noise=NO_NOISE, pose=Pose(lamp[0] - 700.0, lamp[1] - 300.0, 0.0))
    observation = world.observe()
    assert observation["light_dist"] == pytest.approx(math.hypot(700.0, 300.0))
    assert min(observation["light"]) > 450.0


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_invariants_under_harsh_driving(layout):
    world = KheperaWorld(layout, seed=11, noise=DEFAULT_NOISE)
    size = world.layout.size
    previous = world.battery
    for command in random_commands(5, 2500):
        world.act(command)
        x, y = world.pose.x, world.pose.y
        assert ROBOT_RADIUS - 1.0 < x < size - ROBOT_RADIUS + 1.0
        assert ROBOT_RADIUS - 1.0 < y < size - ROBOT_RADIUS + 1.0
        assert world.clearance() > -1.0                          # penetration below 1 mm
        assert 0.0 <= world.battery < previous or world.battery == previous == 0.0
        previous = world.battery


def test_battery_charges_only_in_the_area_with_charge_on():
    model = BatteryModel()
    x0, y0, x1, y1 = get_layout("paper").area
    inside = KheperaWorld("paper", noise=NO_NOISE, pose=Pose((x0 + x1) / 2, (y0 + y1) / 2, 0.0))
    start = inside.battery
    inside.act({"left": 0.0, "right": 0.0, "charge": True})
    assert inside.battery == pytest.approx(start + model.charge_rate - model.idle_drain)
    for _ in range(1000):
        inside.act({"left": 0.0, "right": 0.0, "charge": True})
    assert inside.battery == model.capacity
    outside = KheperaWorld("paper", noise=NO_NOISE, pose=Pose(100.0, 500.0, 0.0))
    outside.act({"left": 0.0, "right": 0.0, "charge": True})
    assert outside.battery < start


def test_empty_battery_stops_the_motors():
    world = KheperaWorld("empty", noise=NO_NOISE, pose=Pose(500.0, 500.0, 0.0))
    world.restore(dataclasses.replace(world.capture(), battery=0.0))
    before = world.pose
    for _ in range(10):
        world.act({"left": 10.0, "right": 10.0})
    assert world.pose.x == pytest.approx(before.x) and world.battery == 0.0


def trajectory(world: KheperaWorld, commands: list[dict]) -> list:
    out = []
    for command in commands:
        observation = world.observe()
        out.append((world.capture(), observation["ir"], observation["light"], observation["in_area"]))
        world.act(command)
    return out


def test_restore_and_replay_is_exact():
    world = KheperaWorld("paper", seed=3, noise=DEFAULT_NOISE)
    commands = random_commands(9, 1200)
    for command in commands[:400]:
        world.act(command)
    snapshot = world.save()
    first = trajectory(world, commands[400:1200])
    for command in random_commands(10, 300):                     # wander off elsewhere
        world.act(command)
    world.restore(snapshot)
    assert trajectory(world, commands[400:1200]) == first
    other = KheperaWorld("paper", seed=3, noise=DEFAULT_NOISE)    # another world, same layout
    other.restore(snapshot)
    assert trajectory(other, commands[400:1200]) == first


def test_restore_in_contact_is_exact():
    # Drive into a corner and save while pressed against both walls.
    world = KheperaWorld("empty", seed=1, noise=NoiseConfig(motor=0.05), pose=Pose(100.0, 100.0, -2.4))
    for _ in range(200):
        world.act({"left": 8.0, "right": 7.0})
    assert world.clearance() < 0.5
    snapshot = world.save()
    commands = [{"left": 8.0, "right": 7.0}] * 50 + random_commands(4, 200)
    first = trajectory(world, commands)
    world.restore(snapshot)
    assert trajectory(world, commands) == first


def test_same_seed_same_run_and_noise_is_seeded():
    commands = random_commands(2, 500)
    a = trajectory(KheperaWorld("paper", seed=8), commands)
    b = trajectory(KheperaWorld("paper", seed=8), commands)
    c = trajectory(KheperaWorld("paper", seed=9), commands)
    assert a == b and a != c
    assert NoiseTable(4).row(5000) == NoiseTable(4).row(5000) != NoiseTable(5).row(5000)


def test_noise_free_twin_predicts_the_noise_free_world():
    world = KheperaWorld("paper", seed=2, noise=NO_NOISE)
    twin = noise_free(world)
    twin.restore(world.save())
    commands = random_commands(3, 300)
    assert trajectory(twin, commands) == trajectory(world, commands)


def test_start_poses_are_free_reproducible_and_outside_the_area():
    poses = start_poses("paper", 30, seed=4)
    assert poses == start_poses("paper", 30, seed=4) != start_poses("paper", 30, seed=5)
    for pose in poses:
        world = KheperaWorld("paper", noise=NO_NOISE, pose=pose)
        assert world.clearance() >= 40.0 - 1e-9
        assert not world.in_area()
        assert -math.pi <= pose.heading <= math.pi


@pytest.mark.parametrize("layout", ["paper", "cluttered"])
def test_skipping_rays_that_cannot_hit_changes_no_reading(layout):
    # Reference: cast all eight rays as documented, for random poses, many near obstacles.
    from bndsl.runtime.worlds.khepera import IR_INSET, SENSE_FILTER
    from bndsl.runtime.worlds.khepera_sensors import sensor_frames

    rng = np.random.default_rng(1)
    world = KheperaWorld(layout, noise=NO_NOISE)
    compared = 0
    for _ in range(1500):
        x, y = rng.uniform(ROBOT_RADIUS, world.layout.size - ROBOT_RADIUS, 2).tolist()
        heading = float(rng.uniform(-math.pi, math.pi))
        world.reset(pose=Pose(x, y, heading))
        if world.clearance() < 0.0:
            continue
        c, s = math.cos(heading), math.sin(heading)
        expected = []
        for mx, my, fx, fy in sensor_frames(ROBOT_RADIUS):
            px, py = x + c * mx - s * my, y + s * mx + c * my
            dx, dy = c * fx - s * fy, s * fx + c * fy
            hit = world.space.segment_query_first((px - dx * IR_INSET, py - dy * IR_INSET),
                                                  (px + dx * IR_RANGE, py + dy * IR_RANGE), 0.0, SENSE_FILTER)
            expected.append(0.0 if hit is None else ir_response(hit.alpha * (IR_RANGE + IR_INSET) - IR_INSET))
        assert world.observe()["ir"] == expected
        compared += any(expected)
    assert compared > 100



@pytest.mark.parametrize("layout", ["paper", "cluttered"])
def test_grid_point_query_finds_what_pymunk_point_query_finds(layout):
    # The physics door's `planes` replaces `space.point_query` (khepera_chipmunk): same hits, same
    # numbers, including outside the grid and when the robot is deep inside an obstacle.
    from bndsl.runtime.worlds.khepera import IR_INSET, IR_REACH, SENSE_FILTER

    rng = np.random.default_rng(2)
    world = KheperaWorld(layout, noise=NO_NOISE)
    inside = ROBOT_RADIUS - IR_INSET
    found = deep = 0
    for _ in range(4000):
        x, y = rng.uniform(-150.0, world.layout.size + 150.0, 2).tolist()
        expected = []
        for hit in world.space.point_query((x, y), IR_REACH, SENSE_FILTER):
            if hit.distance <= inside:
                expected = None
                break
            expected.append((hit.point.x, hit.point.y, -hit.gradient.x, -hit.gradient.y))
        planes = world.physics.planes(x, y, inside)
        if expected is None:
            assert planes is None
            deep += 1
        else:
            assert sorted(planes) == sorted(expected)
            found += bool(expected)
    assert found > 300 and deep > 300


from hypothesis import given, settings, strategies as st  # noqa: E402

speeds = st.floats(-MOTOR_LIMIT, MOTOR_LIMIT, allow_nan=False)
command_runs = st.lists(st.tuples(speeds, speeds, st.integers(1, 40)), min_size=1, max_size=8)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), split=st.integers(0, 120), runs=command_runs)
def test_any_save_point_replays_exactly_and_stays_out_of_walls(seed, split, runs):
    commands = [{"left": l, "right": r} for l, r, n in runs for _ in range(n)]
    world = KheperaWorld("cluttered", seed=seed)
    for command in (commands * 3)[:split]:
        world.act(command)
    snapshot = world.save()
    first = trajectory(world, commands)
    assert world.clearance() > -1.0
    world.restore(snapshot)
    assert trajectory(world, commands) == first
