"""Random Khepera layouts (``random:SEED``) and the grid reachability test of start poses."""

from __future__ import annotations

import itertools

import pytest

from bndsl.runtime.worlds.khepera import ROBOT_RADIUS, reachability, start_poses
from bndsl.runtime.worlds.khepera_host import parse_options
from bndsl.runtime.worlds.khepera_layouts import (
    CORNER_AREA,
    CORNER_LIGHT,
    MIN_GAP,
    Box,
    Disc,
    Layout,
    gap,
    get_layout,
)
from bndsl.runtime.worlds.khepera_reach import ReachabilityGrid


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_random_layout_is_seeded_dense_and_keeps_its_passages(seed):
    layout = get_layout(f"random:{seed}", 0.15)
    assert layout == get_layout(f"random:{seed}", 0.15) != get_layout(f"random:{seed + 10}", 0.15)
    assert layout.name == f"random:{seed}" and layout.light == CORNER_LIGHT and layout.area == CORNER_AREA
    covered = sum((o.x1 - o.x0) * (o.y1 - o.y0) if isinstance(o, Box) else 3.14159 * o.radius ** 2
                  for o in layout.obstacles)
    assert 0.14 <= covered / 1e6 <= 0.20
    for a, b in itertools.combinations(layout.obstacles, 2):
        assert gap(a, b) >= MIN_GAP - 1e-9
    area = Box(*CORNER_AREA)
    for item in layout.obstacles:
        assert gap(item, area) >= MIN_GAP - 1e-9
        x0, y0, x1, y1 = ((item.x0, item.y0, item.x1, item.y1) if isinstance(item, Box) else
                          (item.x - item.radius, item.y - item.radius, item.x + item.radius, item.y + item.radius))
        for side in (x0, y0, 1000.0 - x1, 1000.0 - y1):          # against a wall, or a passage away
            assert abs(side) < 1e-9 or side >= MIN_GAP - 1e-9
    assert len(get_layout(f"random:{seed}", 0.05).obstacles) < len(layout.obstacles)


def test_gap_between_boxes_and_discs():
    assert gap(Box(0, 0, 10, 10), Box(13, 14, 20, 20)) == pytest.approx(5.0)
    assert gap(Disc(0, 0, 1), Disc(10, 0, 2)) == pytest.approx(7.0)
    assert gap(Box(0, 0, 10, 10), Disc(13, 14, 1)) == pytest.approx(4.0)
    assert gap(Box(0, 0, 10, 10), Disc(5, 5, 1)) == 0.0


def test_random_layout_options():
    assert parse_options({"layout": "random:7", "density": "0.15"}) == {"layout": "random:7", "density": 0.15}
    for options, message in [({"layout": "random:x"}, "random:SEED"), ({"layout": "random:-1"}, "random:SEED"),
                              ({"layout": "random:1", "density": "0.9"}, "density must be within"),
                              ({"layout": "random:1", "density": "lots"}, "density must be a number"),
                              ({"layout": "paper", "density": "0.1"}, "random layouts only")]:
        with pytest.raises(ValueError, match=message):
            parse_options(options)


def test_a_pocket_walled_off_from_the_area_gets_no_start_pose():
    # A closed ring of boxes around (250, 250): the disc fits inside it but cannot leave.
    ring = (Box(100, 100, 400, 120), Box(100, 380, 400, 400), Box(100, 120, 120, 380), Box(380, 120, 400, 380))
    layout = Layout("ring", "a walled pocket", ring, CORNER_LIGHT, CORNER_AREA)
    grid = ReachabilityGrid(layout, ROBOT_RADIUS)
    assert not grid.reachable(250.0, 250.0) and grid.free[50, 50]
    assert grid.reachable(600.0, 300.0) and grid.reachable(900.0, 900.0)
    assert not grid.reachable(250.0, 110.0) and not grid.reachable(-5.0, 500.0)
    poses = start_poses(layout, 60, 3)
    assert len(poses) == 60 and not any(120 < p.x < 380 and 120 < p.y < 380 for p in poses)
    # A gap of 60 mm in the ring lets the 55 mm disc out; the grid sees it.
    opened = Layout("open ring", "", (Box(100, 100, 400, 120), Box(100, 380, 400, 400), Box(100, 120, 120, 380),
                                      Box(380, 120, 400, 220), Box(380, 280, 400, 380)), CORNER_LIGHT, CORNER_AREA)
    assert ReachabilityGrid(opened, ROBOT_RADIUS).reachable(250.0, 250.0)


@pytest.mark.parametrize("name", ["paper", "cluttered", "random:4"])
def test_every_free_cell_of_the_shipped_and_random_layouts_reaches_the_area(name):
    assert reachability(get_layout(name, 0.15)).reachable_fraction() == 1.0


def test_run_and_plan_take_a_random_layout_and_its_density(capsys):
    import json
    from pathlib import Path

    from bndsl.cli import main as cli

    example = str(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")
    assert cli.main(["run", example, "--world", "khepera", "--layout", "random:3", "-W", "density=0.15",
                     "--max-ticks", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["world_summary"]["layout"] == "random:3"
    assert cli.main(["plan", example, "--world", "khepera", "--layout", "random:3", "--depth", "2"]) == 0
    assert "chosen:" in capsys.readouterr().out
    assert cli.main(["run", example, "--world", "khepera", "--layout", "random:q"]) == 1
    assert "random:SEED" in capsys.readouterr().err


def test_experiment_on_several_layouts_writes_each_and_a_summary(tmp_path, capsys):
    import csv
    import json
    from pathlib import Path

    from bndsl.cli import main as cli

    example = str(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")
    assert cli.main(["experiment", example, "--world", "khepera", "--layouts", "empty,random:2", "-W", "density=0.15",
                     "--trials", "1", "--max-ticks", "40", "--workers", "0", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "== 2 layouts" in out and "random:2" in out
    rows = list(csv.DictReader((tmp_path / "layouts.csv").open()))
    assert [r["layout"] for r in rows] == ["empty", "random:2"] and rows[1]["density"] == "0.15"
    assert json.loads((tmp_path / "random-2" / "results.json").read_text())["config"]["world_options"] == \
        {"layout": "random:2", "density": "0.15"}
    assert (tmp_path / "layouts.png").stat().st_size > 0
    assert cli.main(["experiment", example, "--world", "khepera", "--layouts", "paper", "--layout", "paper",
                     "--trials", "1", "--out", str(tmp_path)]) == 2


def test_the_local_scenario_starts_near_the_light(tmp_path, capsys):
    import json
    import math
    from pathlib import Path

    from bndsl.cli import main as cli

    example = str(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")
    assert cli.main(["experiment", example, "--world", "khepera", "--scenario", "local", "--trials", "3",
                     "--max-ticks", "20", "--workers", "0", "--no-plots", "--out", str(tmp_path)]) == 0
    document = json.loads((tmp_path / "results.json").read_text())
    assert document["config"]["world_options"] == {"starts": "local"}
    for trial in document["trials"]:
        assert 250.0 <= math.dist(trial["world_summary"]["start"], (875.0, 875.0)) < 750.0
    capsys.readouterr()
    with pytest.raises(ValueError, match="either a start pose"):
        parse_options({"starts": "local", "pose": "1,2,3"})
