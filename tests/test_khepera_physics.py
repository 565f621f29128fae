"""The Khepera physics door: pymunk's public API and the direct Chipmunk calls give the same
readings and motions to the bit, and the door falls back to pymunk when the private module
cannot serve."""

from __future__ import annotations

import numpy as np
import pytest

import bndsl.runtime.worlds.khepera_chipmunk as door
from bndsl.runtime.worlds.khepera import KheperaWorld, Snapshot
from bndsl.runtime.worlds.khepera_host import parse_options
from bndsl.runtime.worlds.khepera_noise import NO_NOISE

needs_direct = pytest.mark.skipif(door.direct_unavailable is not None, reason=str(door.direct_unavailable))


@needs_direct
@pytest.mark.parametrize("layout", ["paper", "cluttered"])
def test_both_doors_read_and_move_the_same_on_thousands_of_poses(layout):
    direct = KheperaWorld(layout, physics="chipmunk")
    plain = KheperaWorld(layout, physics="pymunk")
    assert type(direct.physics) is door.DirectChipmunk and type(plain.physics) is door.PlainPymunk
    rng = np.random.default_rng(11)
    near = 0
    for tick in range(1500):
        x, y = rng.uniform(20.0, 980.0, 2).tolist()
        angle, vx, vy, w = rng.uniform(-3.2, 3.2), *rng.uniform(-3.0, 3.0, 2).tolist(), rng.uniform(-0.2, 0.2)
        snapshot = Snapshot(x, y, float(angle), vx, vy, float(w), 500.0, tick)
        command = dict(zip(("left", "right"), rng.uniform(-10.0, 10.0, 2).tolist()))
        for world in (direct, plain):
            world.restore(snapshot)
        readings = direct.observe()
        assert readings == plain.observe()
        near += any(readings["ir"])
        for _ in range(2):
            direct.act(command)
            plain.act(command)
        assert direct.capture() == plain.capture()
        assert direct.observe() == plain.observe()
    assert near > 150


@needs_direct
def test_a_noisy_run_is_the_same_through_either_door():
    worlds = [KheperaWorld("cluttered", seed=5, physics=kind) for kind in ("chipmunk", "pymunk")]
    rng = np.random.default_rng(3)
    for _ in range(600):
        command = dict(zip(("left", "right"), rng.uniform(-10.0, 10.0, 2).tolist()))
        assert worlds[0].observe() == worlds[1].observe()
        for world in worlds:
            world.act(command)
    assert worlds[0].save() == worlds[1].save()


def test_the_door_falls_back_to_pymunk_when_the_private_module_cannot_serve(monkeypatch):
    monkeypatch.setattr(door.pymunk, "version", "8.0.0")
    assert "8.0.0" in door.DirectChipmunk.connect()
    monkeypatch.setattr(door, "direct_unavailable", "pymunk._chipmunk cannot be imported (test)")
    world = KheperaWorld("paper", noise=NO_NOISE)
    assert type(world.physics) is door.PlainPymunk
    world.act({"left": 5.0, "right": 5.0})
    assert world.tick == 1
    with pytest.raises(RuntimeError, match="cannot be imported"):
        KheperaWorld("paper", physics="chipmunk")


def test_physics_is_a_world_option():
    assert parse_options({"physics": "pymunk"}) == {"physics": "pymunk"}
    with pytest.raises(ValueError, match="physics must be one of auto, chipmunk, pymunk"):
        parse_options({"physics": "bullet"})
