"""The viewer's costs: scrubbing a 20,000-tick Khepera trace in headless Chromium (ms of
script per cursor move, and ms between painted frames while the cursor moves every frame),
and what tracing costs a run (no trace, `--trace`, `--trace --terms`, as ratios of
the same run's time measured here, one after the other).

    python benchmarks/bench_viewer.py [--quick]
"""

from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from bndsl.cli.main import main as bnc

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = str(ROOT / "examples" / "khepera.bn")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-frame-rate-limit", "--disable-gpu-vsync"]     # frames as fast as they draw, to time them


def quiet(argv: list[str]) -> float:
    started = time.perf_counter()
    with open(os.devnull, "w") as sink:
        saved, sys.stdout = sys.stdout, sink
        try:
            assert bnc(argv) == 0
        finally:
            sys.stdout = saved
    return time.perf_counter() - started


def main(argv: list[str]) -> int:
    ticks = 4000 if "--quick" in argv else 20000
    work = Path(tempfile.mkdtemp(prefix="bench-viewer-"))
    run = [KHEPERA, "--world", "khepera", "-W", "battery=999", "--seed", "1", "--max-ticks", str(min(ticks, 4000))]
    quiet(["run", *run[:-1], "50"])                    # imports and caches, not timed
    plain = quiet(["run", *run])
    traced = quiet(["run", *run, "--trace", str(work / "t.jsonl")])
    termed = quiet(["run", *run, "--trace", str(work / "terms.jsonl"), "--terms"])
    print(f"{min(ticks, 4000)} Khepera ticks: no trace {plain:.2f} s; --trace x{traced / plain:.2f}; "
          f"--trace --terms x{termed / plain:.2f}")
    chromium = shutil.which("chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        chromium = None
    if chromium is None:
        print("scrubbing: skipped (needs Chromium and Playwright: apt-get install -y chromium)")
        return 0
    sys.path.insert(0, str(ROOT / "tests"))
    from long_trace import write_long_trace     # the test's trace: a long wander, past the livelock stop

    write_long_trace(work / "t.jsonl", ticks)
    quiet(["view", str(work / "t.jsonl"), "-o", str(work / "page.html")])
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=FLAGS)
        page = browser.new_context(offline=True, viewport={"width": 1400, "height": 1000}).new_page()
        started = time.perf_counter()
        page.goto((work / "page.html").as_uri())
        page.wait_for_selector("body[data-ready='1']", timeout=120_000)
        load = time.perf_counter() - started
        page.evaluate("bnView.scrubTimes(100)")
        print(f"page of {ticks} ticks: {(work / 'page.html').stat().st_size / 1e6:.1f} MB, loaded in {load:.2f} s")
        for name, call in (("sweep", "bnView.scrubTimes(1000)"), ("jumps", "bnView.scrubTimes(1000, 7919)")):
            result = page.evaluate(call)
            times = sorted(result["times"])
            parts = ", ".join(f"{k} {v:.2f}" for k, v in result["parts"].items())
            print(f"scrub {name}, script: mean {statistics.mean(times):.2f} ms, median {times[len(times) // 2]:.2f}, "
                  f"p95 {times[int(0.95 * len(times))]:.2f}, max {times[-1]:.2f} per cursor move (mean by panel: {parts})")
        for name, call in (("sweep", "bnView.frameTimes(600)"), ("jumps", "bnView.frameTimes(600, 7919)")):
            times = sorted(page.evaluate(call))
            print(f"scrub {name}, whole frames (script, style, layout, software paint): mean "
                  f"{statistics.mean(times):.2f} ms, median {times[len(times) // 2]:.2f}, "
                  f"p95 {times[int(0.95 * len(times))]:.2f}, max {times[-1]:.2f} between frames")
        browser.close()
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
