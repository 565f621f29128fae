"""The world protocol of `spec/worlds.md`: its example runs as written, a world module from
outside the package runs under run, plan, experiment and sweep (with and without --plan),
and a world that does not fit, cannot be copied or raises is one line."""

from __future__ import annotations

import json
import re
import textwrap
from pathlib import Path

import pytest

from bndsl.cli import main as cli

SPEC = Path(__file__).resolve().parent.parent / "spec" / "worlds.md"


def spec_blocks() -> tuple[str, str]:
    """The example's Python module and program, exactly as the spec shows them."""
    text = SPEC.read_text(encoding="utf-8")
    python = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    program = re.search(r"```bn\n(.*?)```", text, re.S).group(1)
    return python, program


@pytest.fixture
def corridor(tmp_path, monkeypatch):
    """A directory holding the spec's corridor.py and corridor.bn, made the current one."""
    python, program = spec_blocks()
    (tmp_path / "corridor.py").write_text(python, encoding="utf-8")
    (tmp_path / "corridor.bn").write_text(program, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def bnc(capsys, *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_spec_example_runs_as_written(corridor, capsys):
    for plan in ((), ("--plan",)):
        status, out, err = bnc(capsys, "run", "corridor.bn", "--world", "corridor:Corridor", "-W", "length=8",
                               "--seed", "3", "--json", *plan)
        assert status == 0, err
        summary = json.loads(out.strip().splitlines()[-1])
        assert summary["achieved"] and summary["stop"] == "goals" and summary["plan"] == bool(plan)
        assert summary["moves"] >= 1 and summary["world"] == "corridor:Corridor"
        assert set(summary["sequence"]) <= {"suck_here", "go_left", "go_right"}


def test_outside_world_under_plan_experiment_and_sweep(corridor, capsys):
    status, out, err = bnc(capsys, "plan", "corridor.bn", "--world", "corridor:Corridor", "--seed", "3",
                           "--format", "json")
    assert status == 0, err
    assert json.loads(out)["sequence"]
    for plan in ((), ("--plan",)):
        out_dir = corridor / f"sweep{len(plan)}"
        status, out, err = bnc(capsys, "sweep", "corridor.bn", "--world", "corridor:Corridor", "--param", "phi=10,20",
                               "--trials", "2", "--workers", "0", "--out", str(out_dir), *plan)
        assert status == 0, err
        rows = json.loads((out_dir / "results.json").read_text())
        assert rows
    status, out, err = bnc(capsys, "experiment", "corridor.bn", "--world", "corridor:Corridor", "--trials", "3",
                           "--workers", "0", "--max-ticks", "60", "--out", str(corridor / "experiment"))
    assert status == 0, err
    assert "mean moves" in out and "Wilcoxon" in out
    document = json.loads((corridor / "experiment" / "results.json").read_text())
    assert document["config"]["world"] == "corridor:Corridor" and len(document["trials"]) == 6
    assert document["statistics"]["conditions"]["planning"]["achieved"] == 3
    for name in ("selections.png", "sequences.png", "activations.png"):
        assert (corridor / "experiment" / name).stat().st_size > 0


def test_missing_input_is_located_and_lists_the_world_inputs(corridor, capsys):
    program = (corridor / "corridor.bn").read_text().replace("input dirt_here  : bool", "input dirt_near  : bool")
    program = program.replace("dirt_here\n", "dirt_near\n")
    (corridor / "near.bn").write_text(program)
    status, _, err = bnc(capsys, "run", "near.bn", "--world", "corridor:Corridor")
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "near.bn:3:1: input `dirt_near` is not supplied by world `corridor:Corridor`" in err
    assert "(its inputs: dirt_here: bool, dirt_left: bool, dirt_right: bool, dirt: real)" in err
    program = (corridor / "corridor.bn").read_text().replace("input dirt       : real", "input dirt[2]    : real")
    program = program.replace("goal clean = dirt > 0", "goal clean = max(dirt) > 0")
    (corridor / "array.bn").write_text(program)
    status, _, err = bnc(capsys, "run", "array.bn", "--world", "corridor:Corridor")
    assert status == 1 and "input `dirt` is `real[2]` but world `corridor:Corridor` supplies `real`" in err


def test_bad_names_and_options_are_one_line(corridor, capsys):
    for argv, message in [
        (("--world", "corridor:Nothing"), "has no class or function `Nothing`"),
        (("--world", "no_such_module:World"), "cannot import `no_such_module`"),
        (("--world", "nowhere"), "unknown world `nowhere`"),
        (("--world", "corridor:Corridor", "-W", "width=3"), "has no option `width` (options: length)"),
        (("--world", "corridor:Corridor", "-W", "length=1"), "length must be at least 2"),
    ]:
        status, _, err = bnc(capsys, "run", "corridor.bn", *argv)
        assert status == 1 and message in err and len(err.strip().splitlines()) == 1, err


def test_world_that_raises_is_one_line_unless_debug_and_keeps_its_trace(corridor, capsys):
    (corridor / "broken.py").write_text(textwrap.dedent("""
        from corridor import Corridor


        class Broken(Corridor):
            def act(self, outputs):
                if self.moves >= 1:
                    raise RuntimeError("motor on fire")
                super().act(outputs)
    """))
    trace = corridor / "trace.jsonl"
    status, _, err = bnc(capsys, "run", "corridor.bn", "--world", "broken:Broken", "--seed", "3",
                         "--trace", str(trace))
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "world `broken:Broken` failed in act() at tick" in err and "motor on fire" in err
    assert trace.read_text().count("\n") >= 2           # the ticks before the failure are kept
    status, _, err = bnc(capsys, "run", "corridor.bn", "--world", "broken:Broken", "--seed", "3", "--debug")
    assert status == 1 and "Traceback" in err and err.strip().splitlines()[-1].startswith("bnc: error: world")


def test_world_that_cannot_be_copied_stops_planning_before_the_first_tick(corridor, capsys):
    (corridor / "locked.py").write_text(textwrap.dedent("""
        import threading

        from corridor import Corridor


        class Locked(Corridor):
            def __init__(self, length="6"):
                super().__init__(length)
                self.lock = threading.Lock()
    """))
    status, out, err = bnc(capsys, "run", "corridor.bn", "--world", "locked:Locked")
    assert status == 0, err
    status, out, err = bnc(capsys, "run", "corridor.bn", "--world", "locked:Locked", "--plan")
    assert status == 1 and len(err.strip().splitlines()) == 1
    assert "world `locked:Locked` cannot be copied for planning" in err and "give it save() and restore()" in err


def test_experiment_counts_censored_trials_apart(corridor, capsys):
    status, out, err = bnc(capsys, "experiment", "corridor.bn", "--world", "corridor:Corridor", "--trials", "4",
                           "--workers", "0", "--max-ticks", "3", "--out", str(corridor / "short"))
    assert status == 0, err
    document = json.loads((corridor / "short" / "results.json").read_text())
    network = document["statistics"]["conditions"]["network"]
    censored = [t for t in document["trials"] if t["condition"] == "network" and not t["achieved"]]
    assert network["censored"] == len(censored) > 0 and network["achieved"] == 4 - len(censored)
    assert network["measures"]["moves"]["n"] == network["achieved"]     # measures over achieved trials only
    assert "censored (not achieved within 3 ticks" in out


def test_entry_point_names_a_world(corridor, capsys, monkeypatch):
    import importlib.metadata

    registered = [importlib.metadata.EntryPoint("corridor", "corridor:Corridor", "bndsl.worlds")]
    real = importlib.metadata.entry_points
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda **kw: registered if kw.get("group") == "bndsl.worlds" else real(**kw))
    status, out, err = bnc(capsys, "run", "corridor.bn", "--world", "corridor", "--seed", "3", "--json")
    assert status == 0, err
    assert json.loads(out.strip().splitlines()[-1])["achieved"]


def test_a_failing_hook_after_the_run_is_one_line(corridor, capsys):
    (corridor / "grumpy.py").write_text(textwrap.dedent("""
        from corridor import Corridor


        class Grumpy(Corridor):
            def summary(self):
                raise KeyError("no summary today")
    """))
    status, _, err = bnc(capsys, "run", "corridor.bn", "--world", "grumpy:Grumpy", "--seed", "3")
    assert status == 1 and len(err.strip().splitlines()) == 1 and "failed in summary()" in err
