"""`bnc view` in a real headless Chromium (Debian's `chromium`, driven by Playwright).

The pages are opened from disk with every network request blocked, stepped with the
keyboard, and read back against the trace; the live mode is fed by a running
`bnc run --view`.  Without the browser the module is skipped with one line saying how to
install it.  Playwright is used only as a driver: it never downloads a browser of its own.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bndsl.cli.main import main
from long_trace import write_long_trace
from test_plan_ebn_views import FETCH_AND_WATCH   # tick 1 runs approach + look, tick 2 grab

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = str(ROOT / "examples" / "khepera.bn")
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")
GOLDEN = ROOT / "spec" / "conformance" / "khepera" / "expected.jsonl"
DOORKEY = str(ROOT / "examples" / "minigrid" / "doorkey.bn")
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-frame-rate-limit", "--disable-gpu-vsync"]     # frames as fast as they draw, to time them
SCREENSHOT = os.environ.get("BNDSL_VIEWER_SCREENSHOT")
"""When set, the Khepera screenshot is also saved there (README's docs/figures/viewer.png)."""

if not os.access(CHROMIUM, os.X_OK):
    pytest.skip("viewer browser tests need Chromium: apt-get install -y chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api", reason="viewer browser tests need Playwright: pip install playwright")


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield chromium
        chromium.close()


@pytest.fixture
def open_page(browser):
    """Opens a URL in a fresh context that is offline, with every non-file request
    refused and counted; checks afterwards that none was made and no script failed."""
    contexts, requests, errors = [], [], []

    def opener(url: str, offline: bool = True):
        context = browser.new_context(offline=offline, viewport={"width": 1400, "height": 1000})
        contexts.append(context)
        if offline:
            def refuse(route):
                requests.append(route.request.url)
                route.abort()
            context.route(lambda url: not url.startswith("file:"), refuse)
        page = context.new_page()
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(url)
        page.wait_for_selector("body[data-ready='1']", timeout=60_000)
        return page

    yield opener
    for context in contexts:
        context.close()
    assert requests == [] and errors == []


def write_page(trace: Path, tmp_path: Path, name: str = "page.html") -> str:
    page = tmp_path / name
    assert main(["view", str(trace), "-o", str(page)]) == 0
    return page.as_uri()


def ticks_of(path: Path) -> list[dict]:
    return [r for r in map(json.loads, path.read_text().splitlines()) if "record" not in r]


def text(page, selector: str) -> str:
    return page.inner_text(selector).strip()


def poll(page, expression: str, done, seconds: float = 60.0):
    """The value of ``expression`` once ``done`` holds for it (the page's policy forbids
    the string evaluation `wait_for_function` polls with)."""
    deadline = time.monotonic() + seconds
    while True:
        value = page.evaluate(expression)
        if done(value) or time.monotonic() > deadline:
            assert done(value), f"{expression} = {value!r} after {seconds:g} s"
            return value
        time.sleep(0.05)


def not_blank(png: bytes) -> None:
    """A screenshot with real content: many colours and no dominant single one."""
    import io

    import numpy as np
    from matplotlib import image

    pixels = image.imread(io.BytesIO(png), format="png")[..., :3].reshape(-1, 3)
    quantized = (pixels * 15).round().astype(int)
    colours, counts = np.unique(quantized, axis=0, return_counts=True)
    assert len(colours) > 40 and counts.max() / counts.sum() < 0.9


@pytest.fixture(scope="module")
def planned_khepera(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("khepera") / "planned.jsonl"
    assert main(["run", KHEPERA, "--world", "khepera", "--plan", "--seed", "2", "--max-ticks", "160",
                 "--trace", str(path), "--terms", "--json"]) == 0
    return path


def test_khepera_planned_trace_steps_with_the_keyboard(planned_khepera, open_page, tmp_path, capsys):
    capsys.readouterr()
    ticks = ticks_of(planned_khepera)
    page = open_page(write_page(planned_khepera, tmp_path))

    def shows(index: int) -> None:
        record = ticks[index]
        assert text(page, "#insp-tick") == str(record["tick"])
        assert text(page, "#insp-selected") == (record["selected"] or "(none)")
        assert text(page, "#insp-theta") == f"{record['theta']:.4f}"
        assert text(page, "#insp-x") == f"{record['world']['x']:.3f}"
        assert text(page, "#insp-y") == f"{record['world']['y']:.3f}"

    shows(0)
    for _ in range(5):
        page.keyboard.press("ArrowRight")
    shows(5)
    page.keyboard.press("PageDown")
    shows(105)
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("Shift+ArrowLeft")
    shows(4)
    page.keyboard.press("End")
    shows(len(ticks) - 1)
    # the inspector shows the selected behavior's terms, the tree panel its decision
    assert "Δ1 state" in text(page, "#insp-terms") or "Δ3" in text(page, "#insp-terms")
    assert text(page, "#tree-caption").startswith(f"decision {ticks[-1]['decision']} at tick")
    assert page.locator("#tree-body svg .tnode.chosen").count() >= 1
    # the next selection change and the search land where the trace says
    page.keyboard.press("Home")
    changes = [i for i in range(1, len(ticks)) if ticks[i]["selected"] != ticks[0]["selected"]]
    if changes:
        page.keyboard.press("n")
        shows(changes[0])
    page.keyboard.press("Home")
    wanted = next((r for r in ticks[1:] if r["selected"] == "avoid_obstacles"), None)
    page.fill("#search", "avoid_obstacles")
    page.press("#search", "Enter")
    if wanted is not None:
        assert text(page, "#insp-tick") == str(wanted["tick"])
    shot = page.screenshot(full_page=True)
    not_blank(shot)
    if SCREENSHOT:
        page.evaluate(f"bnView.setCursor({len(ticks) * 3 // 4})")
        Path(SCREENSHOT).write_bytes(page.screenshot(full_page=True))


def test_scrubbing_a_20000_tick_khepera_trace(open_page, tmp_path, capsys):
    """Reports the per-frame cost of scrubbing (timing claims are reported, not asserted):
    the script's work per cursor move, and the time between painted frames while the
    cursor moves every frame (script, style, layout and paint; software raster here)."""
    path = tmp_path / "long.jsonl"
    write_long_trace(path, 20000)
    ticks = ticks_of(path)
    assert len(ticks) == 20000
    page = open_page(write_page(path, tmp_path))
    page.evaluate("bnView.scrubTimes(100)")                          # warm up the script's compiler
    sweep = page.evaluate("bnView.scrubTimes(400)")["times"]        # dragging the scrubber end to end
    jumps = page.evaluate("bnView.scrubTimes(400, 7919)")["times"]   # far jumps
    frames = page.evaluate("bnView.frameTimes(150)")                 # whole frames, end to end
    far_frames = page.evaluate("bnView.frameTimes(150, 7919)")
    page.evaluate("bnView.setCursor(12345)")
    assert text(page, "#insp-tick") == str(ticks[12345]["tick"])
    assert text(page, "#insp-x") == f"{ticks[12345]['world']['x']:.3f}"
    not_blank(page.screenshot())
    with capsys.disabled():
        for name, times in (("script, sweep", sweep), ("script, jumps", jumps), ("whole frames, sweep", frames),
                            ("whole frames, jumps", far_frames)):
            ordered = sorted(times)
            print(f"\nviewer scrubbing 20,000 Khepera ticks ({name}): {statistics.mean(times):.2f} ms mean, "
                  f"{ordered[len(ordered) // 2]:.2f} median, {ordered[int(0.95 * len(ordered))]:.2f} p95, "
                  f"{ordered[-1]:.2f} max per frame")


def test_symbolic_planned_trace_shows_counts_and_trees(open_page, tmp_path, capsys):
    path = tmp_path / "robot.jsonl"
    assert main(["run", ROBOT, "--world", "symbolic", "--plan", "--trace", str(path)]) == 0
    capsys.readouterr()
    ticks = ticks_of(path)
    page = open_page(write_page(path, tmp_path))
    for index in range(len(ticks)):
        record = ticks[index]
        assert text(page, "#insp-selected") == record["selected"]
        true = {el.get_attribute("data-name") for el in page.locator("#props span.true").all()}
        assert true == {name for name, count in record["world"]["counts"].items() if count > 0}
        page.keyboard.press("ArrowRight")
    assert page.locator("#graph-svg .node.behavior").count() == 10
    not_blank(page.screenshot())


def test_a_minigrid_experiment_shows_the_grid_and_the_plan_trees(open_page, tmp_path, capsys):
    """An experiment's planned first trial: the grid (agent, what it carries, the door) and
    the tree of each tick's decision, read back against the trace."""
    out = tmp_path / "out"
    assert main(["experiment", DOORKEY, "--world", "gym:MiniGrid-DoorKey-5x5-v0", "--trials", "1",
                 "--workers", "0", "--out", str(out), "--no-plots"]) == 0
    capsys.readouterr()
    records = [json.loads(line) for line in (out / "traces" / "trial-0-planning.jsonl").read_text().splitlines()]
    ticks = [r for r in records if "record" not in r]
    trees = {r["decision"]: r for r in records if r.get("record") == "tree"}
    assert trees and ticks[-1]["world"]["reward"] > 0
    page = open_page(write_page(out, tmp_path))
    page.select_option("#trace-select", index=1)          # the traces in name order: network, planning
    cell = int(page.get_attribute("#grid-canvas", "data-cell"))

    def pixel(x: float, y: float) -> list[int]:
        return page.evaluate(f"Array.from(document.getElementById('grid-canvas').getContext('2d')"
                             f".getImageData({int(x * cell)}, {int(y * cell)}, 1, 1).data.slice(0, 3))")

    for record in ticks:
        x, y, _ = record["world"]["agent"]
        assert text(page, "#insp-selected") == record["selected"]
        assert text(page, "#grid-agent").startswith(f"x {x}, y {y}, facing")
        assert text(page, "#grid-carrying") == (record["world"]["carrying"] or "nothing")
        red, green, blue = pixel(x + 0.5, y + 0.5)                  # the agent, drawn in its cell
        assert red > 180 and green < 90 and blue < 90
        door = next(o for o in record["world"]["objects"] if o["type"] == "door")
        if [door["x"], door["y"]] != [x, y]:
            assert (min(pixel(door["x"] + 0.5, door["y"] + 0.5)) > 240) == (door["state"] == "open")
        tree = trees[record["decision"]]
        assert text(page, "#tree-caption").startswith(f"decision {tree['decision']} at tick {tree['tick']}:")
        assert page.locator("#tree-body svg .tnode.chosen").count() == len(tree["sequence"]) + 1
        page.keyboard.press("ArrowRight")
    not_blank(page.screenshot())


def test_an_old_header_less_trace_loads(open_page, tmp_path):
    ticks = ticks_of(GOLDEN)
    page = open_page(write_page(GOLDEN, tmp_path))
    assert "no header" in text(page, "#meta")
    page.keyboard.press("ArrowRight")
    assert text(page, "#insp-selected") == (ticks[1]["selected"] or "(none)")
    assert text(page, "#insp-theta") == f"{ticks[1]['theta']:.4f}"


def test_live_mode_receives_ticks_from_a_running_bnc_run(browser, open_page, tmp_path):
    trace, plain = tmp_path / "live.jsonl", tmp_path / "plain.jsonl"
    command = [sys.executable, "-m", "bndsl", "run", KHEPERA, "--world", "khepera", "--plan",
               "--seed", "5", "--max-ticks", "120"]
    process = subprocess.Popen(command + ["--view", "--trace", str(trace)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        line = process.stderr.readline()
        assert line.startswith("viewer: http://127.0.0.1:"), line
        url = line.split()[1]
        page = open_page(url, offline=False)
        poll(page, "bnView.ticks()", lambda ticks: ticks > 0)
        page.close()                                   # closing the page does not stop the run
        line = process.stderr.readline()
        assert "the run is over" in line, line
        assert process.poll() is None                  # still serving the finished run
        page = open_page(url, offline=False)
        poll(page, "document.getElementById('live-status').textContent", lambda status: "finished" in status)
        assert page.evaluate("bnView.ticks()") == len(ticks_of(trace)) == 120
        assert text(page, "#insp-tick") == "120"
        process.send_signal(signal.SIGINT)             # Ctrl-C stops the server cleanly
        assert process.wait(timeout=20) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert subprocess.run(command + ["--trace", str(plain)], capture_output=True).returncode == 0
    assert trace.read_bytes() == plain.read_bytes()      # the same trace as without --view


def test_live_mode_follows_a_run_as_it_goes_and_ctrl_c_stops_both(open_page, tmp_path):
    """The page gets ticks while the run is still going (not only a finished run's), and
    Ctrl-C in the middle stops the run and the server, leaving a whole trace up to there."""
    trace = tmp_path / "live.jsonl"
    process = subprocess.Popen([sys.executable, "-m", "bndsl", "run", KHEPERA, "--world", "khepera", "--plan",
                                "-W", "battery=999", "--seed", "3", "--max-ticks", "100000", "--view",
                                "--trace", str(trace)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stderr.readline()
        assert line.startswith("viewer: http://127.0.0.1:"), line
        page = open_page(line.split()[1], offline=False)
        seen = poll(page, "bnView.ticks()", lambda ticks: ticks > 0)
        poll(page, "bnView.ticks()", lambda ticks: ticks > seen + 20)        # more ticks, as they come
        status = text(page, "#live-status")
        assert process.poll() is None and "finished" not in status, status
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=20) == 130
        assert "interrupted" in process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    lines = trace.read_text().splitlines()
    records = [json.loads(line) for line in lines]               # every line whole
    assert records[0]["record"] == "header" and len([r for r in records if "record" not in r]) > seen




def test_an_ebn_trace_shows_the_running_set_and_dorers_links(open_page, tmp_path, capsys):
    source, path = tmp_path / "fw.bn", tmp_path / "fw.jsonl"
    source.write_text(FETCH_AND_WATCH)
    assert main(["run", str(source), "--world", "symbolic", "--trace", str(path)]) == 0
    capsys.readouterr()
    assert [t["running"] for t in ticks_of(path)] == [["approach", "look"], ["grab"]]
    page = open_page(write_page(path, tmp_path))

    def active() -> set[str]:
        return set(page.evaluate("Array.from(document.querySelectorAll('#graph-svg path.link.active'))"
                                 ".map((p) => p.querySelector('title').textContent)"))

    def ringed(kind: str) -> set[str]:
        return {el.get_attribute("data-name") for el in page.locator(f"#graph-svg .node.behavior.{kind}").all()}

    page.evaluate("bnView.setCursor(0)")
    assert text(page, "#insp-running") == "approach + look" and "running approach + look" in text(page, "#tick-label")
    assert "wheels" in text(page, "#insp-thresholds")
    assert ringed("selected") == {"approach"} and ringed("running") == {"look"}
    links = active()
    # successor from the holder of `near` (grab) to what makes it true, while near is false
    assert "successor: grab → approach (via near)" in links
    assert "sensor: near → approach (via not near)" in links                 # τ(not near) = 1
    assert "successor: approach → retreat (via not near)" not in links       # already true
    assert "conflictor: grab → retreat (via near)" not in links              # near is false
    assert "goal: holding → grab (via holding)" in links
    page.keyboard.press("ArrowRight")
    assert text(page, "#insp-running") == "grab" and "running" not in text(page, "#tick-label")
    assert ringed("running") == set()
    links = active()
    assert "conflictor: grab → retreat (via near)" in links
    assert "successor: approach → retreat (via not near)" in links
    assert "successor: grab → approach (via near)" not in links
    assert "sensor: near → approach (via not near)" not in links
    assert "predecessor" not in page.inner_text("#graph-legend")
    assert "successor: the target makes its precondition true" in page.inner_text("#graph-legend")
    page.fill("#search", "look")              # look ran only beside approach, in tick 1
    page.press("#search", "Enter")
    assert text(page, "#insp-tick") == "1"


def test_an_ebn_plan_tree_names_each_step_by_its_running_set(open_page, tmp_path, capsys):
    source, path = tmp_path / "fw.bn", tmp_path / "fw.jsonl"
    source.write_text(FETCH_AND_WATCH)
    assert main(["run", str(source), "--world", "symbolic", "--plan", "--trace", str(path)]) == 0
    capsys.readouterr()
    page = open_page(write_page(path, tmp_path))
    page.evaluate("bnView.setCursor(0)")
    assert "plan approach + look → grab." in text(page, "#tree-caption")
    concurrent = page.locator("#tree-body svg .tnode.concurrent")
    assert concurrent.count() == 1 and "chosen" in concurrent.get_attribute("class")
    assert concurrent.locator("text").first.text_content() == "approach + look"
    assert "runs approach + look" in concurrent.locator("title").text_content()
    labels = [t.text_content() for t in page.locator("#tree-body svg .tnode text:first-of-type").all()]
    assert "look" in labels and "grab" in labels
