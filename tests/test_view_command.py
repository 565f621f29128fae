"""`bnc graph` pictures without Graphviz, and `bnc view` without a browser: the page
file, the server, and static frames."""

from __future__ import annotations

import json
import re
import urllib.request
from pathlib import Path

import pytest

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = str(ROOT / "examples" / "khepera.bn")
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")
GOLDEN = ROOT / "spec" / "conformance" / "khepera" / "expected.jsonl"


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.fixture(scope="module")
def khepera_trace(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("trace") / "k.jsonl"
    assert main(["run", KHEPERA, "--world", "khepera", "--plan", "--seed", "2", "--max-ticks", "40",
                 "--trace", str(path), "--json"]) == 0
    return path


def test_graph_pictures_without_graphviz_have_a_legend_and_readable_size(tmp_path, capsys):
    png, svg = tmp_path / "robot.png", tmp_path / "robot.svg"
    assert main(["graph", ROBOT, "--format", "png", "-o", str(png), "--renderer", "matplotlib"]) == 0
    width, height = png_size(png)
    assert width <= 2300 and height <= 1600          # wrapped layers, not 6,840 px in one line
    assert main(["graph", ROBOT, "--format", "svg", "-o", str(svg), "--renderer", "matplotlib"]) == 0
    text = svg.read_text()
    for words in ("successor (dashed)", "predecessor (solid)", "conflictor (red", "pick_up_sander"):
        assert words in text
    again = tmp_path / "again.svg"
    assert main(["graph", ROBOT, "--format", "svg", "-o", str(again), "--renderer", "matplotlib"]) == 0
    assert again.read_bytes() == svg.read_bytes()


def test_wide_layers_wrap_into_rows_in_every_drawing(capsys):
    from bndsl.frontend import check_file
    from bndsl.graph_layout import ROW_WIDTH, layered_layout
    from bndsl.linkgraph import graph_json

    network, _, _ = check_file(ROBOT)
    layout = layered_layout(graph_json(network))
    assert layout.width <= ROW_WIDTH
    rows = {p.row for p in layout.places if p.kind == "sensor"}
    assert len(rows) == 2                       # eleven sensors in two rows
    assert main(["graph", ROBOT, "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert dot.count("{ rank=same;") == len({p.row for p in layout.places})
    assert "cluster_legend" in dot and "conflictor: target deletes its precondition" in dot


def test_view_writes_one_self_contained_page(khepera_trace, tmp_path, capsys):
    page = tmp_path / "page.html"
    assert main(["view", str(khepera_trace), "-o", str(page)]) == 0
    assert "wrote" in capsys.readouterr().out
    html = page.read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)   # nothing fetched
    assert "http://" not in html.replace("http://www.w3.org/2000/svg", "")
    data = json.loads(re.search(r'<script type="application/json" id="bn-data">(.*?)</script>', html, re.S).group(1))
    trace = data["traces"][0]
    assert trace["records"][0]["record"] == "header" and len(trace["layout"]["nodes"]) == 11


def test_view_of_an_old_trace_and_errors(tmp_path, capsys):
    page = tmp_path / "old.html"
    assert main(["view", str(GOLDEN), "-o", str(page)]) == 0
    assert "(no header)" in page.read_text()
    capsys.readouterr()
    assert main(["view", str(tmp_path / "missing.jsonl"), "-o", str(page)]) == 1
    assert "cannot read" in capsys.readouterr().err
    assert main(["view", str(GOLDEN), "--frame", "1"]) == 2
    assert main(["view", str(GOLDEN), "--frame", "999", "-o", str(tmp_path / "f.png")]) == 2
    assert "no such tick" in capsys.readouterr().err


def test_frames_draw_graph_and_world_at_a_tick(khepera_trace, tmp_path, capsys):
    png, svg = tmp_path / "f.png", tmp_path / "f.svg"
    assert main(["view", str(khepera_trace), "--frame", "20", "-o", str(png)]) == 0
    width, height = png_size(png)
    assert width > 800 and height > 400
    assert main(["view", str(khepera_trace), "--frame", "20", "-o", str(svg)]) == 0
    text = svg.read_text()
    record = [json.loads(l) for l in khepera_trace.read_text().splitlines() if '"record"' not in l[:12]][19]
    assert f"tick 20, selected {record['selected']}" in text
    assert f"x {record['world']['x']:.1f}" in text and "light_dist &lt; 800 mm" in text


def test_view_serves_the_page_on_localhost(khepera_trace, monkeypatch, capsys):
    from bndsl.runtime.viewer import live

    served = {}

    def wait(self):                       # fetch the page instead of waiting for Ctrl-C
        served["url"] = self.url
        served["html"] = urllib.request.urlopen(self.url, timeout=10).read().decode()
        self.close()

    monkeypatch.setattr(live.PageServer, "wait", wait)
    assert main(["view", str(khepera_trace)]) == 0
    out = capsys.readouterr().out
    assert served["url"].startswith("http://127.0.0.1:") and served["url"] in out
    assert 'id="bn-data"' in served["html"]


def test_a_symbolic_frame_lists_the_propositions(tmp_path, capsys):
    trace, svg = tmp_path / "robot.jsonl", tmp_path / "robot.svg"
    assert main(["run", ROBOT, "--world", "symbolic", "--trace", str(trace)]) == 0
    assert main(["view", str(trace), "--frame", "2", "-o", str(svg)]) == 0
    text = svg.read_text()
    assert "state propositions" in text and "hand_is_empty" in text and "tick 2, selected" in text


def test_a_minigrid_trace_carries_the_grid_and_its_frame_draws_it(tmp_path, capsys):
    """The header's grid is the layout the seed reset (walls, the key and the locked door
    where they start), each tick's state the agent and the objects after its skill."""
    import jsonschema

    trace, svg = tmp_path / "unlock.jsonl", tmp_path / "unlock.svg"
    program = str(ROOT / "examples" / "minigrid" / "unlock.bn")
    assert main(["run", program, "--world", "gym:MiniGrid-Unlock-v0", "--seed", "1", "--trace", str(trace)]) == 0
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    validator = jsonschema.Draft202012Validator(json.loads((ROOT / "spec" / "trace.schema.json").read_text()))
    for record in records:
        validator.validate(record)
    grid = records[0]["scene"]["grid"]
    walls = {(c["x"], c["y"]) for c in grid["cells"] if c["type"] == "wall"}
    assert {(x, 0) for x in range(grid["width"])} <= walls and len(walls) > 2 * grid["width"]
    assert sorted(o["type"] for o in grid["objects"]) == ["door", "key"] and len(grid["agent"]) == 3
    ticks = records[1:]
    assert ticks[-1]["world"]["objects"][0]["state"] == "open" and ticks[-1]["world"]["carrying"] == "purple key"
    assert main(["view", str(trace), "--frame", "3", "-o", str(svg)]) == 0
    x, y, _ = ticks[2]["world"]["agent"]
    assert f"agent x {x}, y {y}, facing" in svg.read_text()


def test_an_ebn_frame_title_names_the_running_set(tmp_path, capsys):
    from test_ebn_concurrency import DRIVE_AND_CHARGE

    from bndsl.runtime.trace_read import load
    from bndsl.runtime.viewer.frame import frame_title

    source, trace = tmp_path / "dc.bn", tmp_path / "dc.jsonl"
    source.write_text(DRIVE_AND_CHARGE)
    assert main(["run", str(source), "--world", "symbolic", "--max-ticks", "2", "--trace", str(trace)]) == 0
    loaded = load(str(trace))[0]
    title = frame_title(loaded.header["network"], loaded.ticks()[0])
    assert title.startswith("drive_and_charge: tick 1, running drive + charge, θ = ")
    assert title.endswith(f" {loaded.ticks()[0]['rounds']} round" + ("s" if loaded.ticks()[0]["rounds"] != 1 else ""))
    assert main(["view", str(trace), "--frame", "1", "-o", str(tmp_path / "f.svg")]) == 0
    robot = load(str(GOLDEN))[0]
    assert ", selected " in frame_title(robot.header["network"], robot.ticks()[0])
