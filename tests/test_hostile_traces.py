"""Hostile trace files for `bnc view`: truncated, binary, endless, deeply nested, NaN
tokens, and records whose fields have the wrong shape.  Each is one line naming the file
(and the line where there is one), exit status 1, never a traceback.

The traces are mutations of real ones: an ebn `bnc step` trace, and a planned ebn run in
the Khepera world (header with its scene, tree records, world states).
"""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def traces(tmp_path_factory) -> dict[str, list[str]]:
    folder = tmp_path_factory.mktemp("traces")
    step = folder / "step.jsonl"
    run = folder / "run.jsonl"
    with contextlib.redirect_stdout(io.StringIO()) as out:
        assert main(["step", str(EXAMPLES / "drive_and_scan.bn"), "--inputs",
                     str(ROOT / "spec" / "conformance" / "ebn_drive_scan" / "inputs.jsonl")]) == 0
    step.write_text(out.getvalue())
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", str(EXAMPLES / "khepera_ebn.bn"), "--world", "khepera", "--plan", "--depth", "2",
                     "--max-ticks", "3", "--trace", str(run)]) == 0
    return {"step": step.read_text().splitlines(), "run": run.read_text().splitlines()}


def _tick(lines: list[str]) -> int:
    return next(i for i, line in enumerate(lines) if json.loads(line).get("record") is None)


def _edit(lines: list[str], index: int, change) -> list[str]:
    record = json.loads(lines[index])
    change(record)
    return [*lines[:index], json.dumps(record), *lines[index + 1:]]


def _set(key, value):
    return lambda r: r.__setitem__(key, value)


def _tick_edit(change):
    return lambda lines: _edit(lines, _tick(lines), change)


def _header_edit(change):
    return lambda lines: _edit(lines, 0, change)


CASES = {
    # name: (trace, mutation of its lines, expected message)
    "truncated tick line": ("step", lambda ls: [*ls[:2], ls[2][: len(ls[2]) // 2]], r"step\.jsonl:3: malformed JSON"),
    "NaN token": ("step", lambda ls: [ls[0], ls[1].replace('"theta": ', '"theta": NaN, "x": ', 1)],
                  r"step\.jsonl:2: `NaN` is not JSON"),
    "nested 100,000 deep": ("step", lambda ls: ["[" * 100_000 + "]" * 100_000], r"step\.jsonl:1: values nest too deep"),
    "5,000-digit tick": ("step", lambda ls: [ls[0], '{"tick": 1' + "0" * 5000 + "}"],
                         r"step\.jsonl:2: a number has more than \d+ digits"),
    "running is a number": ("step", _tick_edit(_set("running", 7)), r"step\.jsonl:2: .*`running` is not a list of names"),
    "thresholds are null": ("step", _tick_edit(_set("thresholds", None)), r"`thresholds` is not an object of numbers"),
    "theta is a word": ("step", _tick_edit(_set("theta", "high")), r"`theta` is not a number"),
    "activation of nulls": ("step", _tick_edit(lambda r: r.__setitem__("activation", dict.fromkeys(r["activation"]))),
                            r"`activation` is not an object of numbers"),
    "tick without selected": ("step", _tick_edit(lambda r: r.pop("selected")), r"no `selected`"),
    "header network is a string": ("step", _header_edit(_set("network", "drive")), r"step\.jsonl:1: .*`network` is not an object"),
    "header behaviors are a number": ("step", _header_edit(lambda r: r["network"].__setitem__("behaviors", 5)),
                                      r"the network's `behaviors` is not a list of objects"),
    "a link without ends": ("step", _header_edit(lambda r: r["network"]["links"].append({"kind": "odd"})),
                            r"a link of the network has no `type`, `from` or `to`"),
    "scene is a word": ("run", _header_edit(_set("scene", "khepera")), r"`scene` is not an object or null"),
    "scene obstacle without shape": ("run", _header_edit(lambda r: r["scene"]["obstacles"].append({"x": 1})),
                                     r"run\.jsonl: the trace's records do not fit together as bndsl writes them \(no `shape`\)"),
    "world state without heading": ("run", _tick_edit(lambda r: r["world"].pop("heading")),
                                    r"run\.jsonl:\d+: .*a Khepera world state without numbers"),
    "tree without a root": ("run", lambda ls: _edit(ls, 1, _set("root", None)),
                            r"run\.jsonl:2: .*a tree record whose nodes are not objects"),
    "tree children are a number": ("run", lambda ls: _edit(ls, 1, lambda r: r["root"].__setitem__("children", 5)),
                                   r"run\.jsonl:2: .*a tree record whose nodes are not objects"),
    "tree without decision": ("run", lambda ls: _edit(ls, 1, lambda r: r.pop("decision")),
                              r"run\.jsonl:2: .*a tree record without an integer `decision`"),
}
DRAWN_BY_THE_PAGE = {"scene obstacle without shape"}
"""Fields only the page's script reads (in the browser): the HTML is written, --frame refuses."""


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("output", ["page.html", "frame.png"])
def test_a_hostile_trace_is_one_line(name, output, traces, tmp_path, capsys):
    kind, mutate, message = CASES[name]
    lines = mutate(traces[kind])
    path = tmp_path / f"{kind}.jsonl"
    path.write_text("\n".join(lines) + "\n")
    first = json.loads(traces[kind][_tick(traces[kind])])["tick"]
    frame = ["--frame", str(first)] if output.endswith(".png") else []
    status = main(["view", str(path), *frame, "-o", str(tmp_path / output)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if output.endswith(".html") and name in DRAWN_BY_THE_PAGE:
        assert status == 0, err
        return
    assert status == 1, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("bnc: error: "), err
    assert re.search(message, err), err


def test_an_endless_line_ends_with_one_line(tmp_path, capsys):
    assert main(["view", "/dev/zero", "-o", str(tmp_path / "p.html")]) == 1
    assert "/dev/zero:1: the line is longer than" in capsys.readouterr().err


def test_a_byte_order_mark_is_read_past(traces, tmp_path, capsys):
    path = tmp_path / "bom.jsonl"
    path.write_text("\ufeff" + "\n".join(traces["step"]) + "\n", encoding="utf-8")
    assert main(["view", str(path), "-o", str(tmp_path / "p.html")]) == 0
    assert "12 ticks" in capsys.readouterr().out


ACCEPTED = {
    # records of the right shape that name what is not there: the page draws them without a script error
    "running names an unknown behavior": ("step", _tick_edit(lambda r: r["running"].append("nobody"))),
    "thresholds of an unknown resource": ("step", _tick_edit(lambda r: r["thresholds"].__setitem__("nothing", 0.5))),
    "selected is an unknown behavior": ("step", _tick_edit(_set("selected", "nobody"))),
    "scene obstacle without shape": CASES["scene obstacle without shape"][:2],
}


def test_the_page_draws_accepted_oddities_without_a_script_error(traces, tmp_path):
    import os
    import shutil

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    if not os.access(chromium, os.X_OK):
        pytest.skip("needs Chromium: apt-get install -y chromium")
    sync_api = pytest.importorskip("playwright.sync_api", reason="needs Playwright")
    errors = {}
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=["--headless", "--no-sandbox", "--disable-gpu"])
        for name, (kind, mutate) in ACCEPTED.items():
            path, page_file = tmp_path / f"{kind}.jsonl", tmp_path / "page.html"
            path.write_text("\n".join(mutate(traces[kind])) + "\n")
            assert main(["view", str(path), "-o", str(page_file)]) == 0
            context = browser.new_context(offline=True)
            page = context.new_page()
            found = []
            page.on("pageerror", lambda exc, found=found: found.append(str(exc)))
            page.goto(page_file.as_uri())
            page.wait_for_selector("body[data-ready='1']", timeout=60_000)
            for key in ("End", "Home", "ArrowRight", "n"):
                page.keyboard.press(key)
            if found:
                errors[name] = found
            context.close()
        browser.close()
    assert not errors
