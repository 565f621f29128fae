"""`bnc run` and `bnc plan`: the JSON contract, the views, one-line errors."""

from __future__ import annotations

import json

import pytest

from bndsl.cli.main import main
from planner_networks import EXAMPLES

CHAIN = str(EXAMPLES / "chain.bn")
ROBOT = str(EXAMPLES / "two_handed_robot.bn")
KHEPERA = str(EXAMPLES / "khepera.bn")
CONTRACT = ("ticks", "selections", "sequence", "goals", "achieved", "stop")


def bnc(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def last_json(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


def test_run_json_summary_is_the_last_line_with_the_contract_keys(capsys):
    status, out, _ = bnc(capsys, "run", ROBOT, "--world", "symbolic", "--json")
    assert status == 0
    summary = last_json(out)
    assert list(summary)[:6] == list(CONTRACT)
    assert summary["selections"] == 7 and summary["achieved"] and summary["stop"] == "goals"
    assert summary["goals"] == {"board_sanded": 0.0, "self_painted": 0.0}
    assert summary["optimum"] == 6 and summary["plan"] is False and "planning" not in summary


def test_run_with_plan_reports_planning_and_the_optimum(capsys):
    status, out, _ = bnc(capsys, "run", ROBOT, "--world", "symbolic", "--plan", "--json")
    summary = last_json(out)
    assert status == 0 and summary["plan"] is True
    assert summary["selections"] == summary["optimum"] == 6
    assert summary["planning"]["decisions"] == 1 and summary["planning"]["nodes"] > 0
    status, out, _ = bnc(capsys, "run", ROBOT, "--world", "symbolic", "--plan", "--json",
                         "--score", "paper", "--depth", "6", "--max-ticks", "40")
    assert last_json(out)["stop"] == "max_ticks"


def test_run_text_lists_the_selections(capsys):
    status, out, _ = bnc(capsys, "run", CHAIN, "--world", "symbolic")
    assert status == 0 and out.splitlines() == ["chain: achieved (goals) after 3 ticks, 3 selections; "
                                                "shortest possible: 3"]
    status, out, _ = bnc(capsys, "run", CHAIN, "--world", "symbolic", "--verbose")
    assert status == 0
    assert out.splitlines()[:3] == ["   1  first", "   2  second", "   3  third"]
    assert "achieved (goals) after 3 ticks, 3 selections; shortest possible: 3" in out


def test_run_until_and_trace_are_byte_identical(capsys, tmp_path):
    traces = []
    for i in range(2):
        path = tmp_path / f"t{i}.jsonl"
        status, out, _ = bnc(capsys, "run", ROBOT, "--world", "symbolic", "--plan", "--until", "pick_up_sprayer",
                             "--trace", str(path), "--json")
        assert status == 0 and last_json(out)["stop"] == "until"
        traces.append(path.read_bytes())
    assert traces[0] == traces[1]
    lines = [json.loads(line) for line in traces[0].decode().splitlines()]
    assert lines[0]["record"] == "header"
    ticks = [line for line in lines if "record" not in line]
    assert list(ticks[0])[:7] == ["tick", "theta", "rounds", "activation", "executable", "selected", "outputs"]
    assert ticks[-1]["selected"] == "pick_up_sprayer"


@pytest.mark.parametrize("argv, status, message", [
    (["run", ROBOT, "--world", "symbolic", "--until", "fly"], 2, "no behavior `fly`"),
    (["run", KHEPERA, "--world", "symbolic"], 1, "khepera.bn:13:1: input `ir` is not supplied by world `symbolic`"),
    (["run", ROBOT, "--world", "symbolic", "-W", "layout"], 2, "KEY=VALUE"),
    (["plan", ROBOT, "--state", "wings*2"], 2, "no sensor `wings`"),
    (["plan", ROBOT, "--state", "{oops"], 2, "malformed JSON"),
    (["plan", KHEPERA], 2, "--inputs"),
    (["plan", KHEPERA, "--inputs", '{"battery": 1}'], 1, "missing input"),
])
def test_errors_are_one_line(capsys, argv, status, message):
    code, out, err = bnc(capsys, *argv)
    assert code == status
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_plan_text_marks_the_chosen_path(capsys):
    status, out, _ = bnc(capsys, "plan", CHAIN)
    assert status == 0
    lines = out.splitlines()
    assert lines[0].startswith("chain: breadth 2, depth 4, score default; 4 nodes")
    assert lines[1].startswith("* root")
    assert "* third" in out and "[goals]" in out
    assert lines[-1] == "chosen: first -> second -> third"


def test_plan_header_names_what_ends_the_search(capsys, tmp_path):
    from test_search import instance

    instance(tmp_path, 3, 4, 2000)          # writes d.pddl and p.pddl
    assert bnc(capsys, "import", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "-o", str(tmp_path / "p.bn"))[0] == 0
    status, out, _ = bnc(capsys, "plan", str(tmp_path / "p.bn"))
    assert status == 0
    header = out.splitlines()[0]
    assert header.startswith("p: best first, budget 50000 expansions, breadth 16; ") and "depth" not in header
    status, out, _ = bnc(capsys, "plan", str(tmp_path / "p.bn"), "--format", "json")
    assert status == 0 and json.loads(out)["budget"] == 50000
    status, out, _ = bnc(capsys, "plan", ROBOT, "--format", "json")
    assert status == 0 and "budget" not in json.loads(out)     # the fixed-depth tree has none


def test_plan_json_and_dot_show_the_same_tree(capsys):
    status, out, _ = bnc(capsys, "plan", ROBOT, "--format", "json", "--depth", "3")
    tree = json.loads(out)
    assert status == 0 and tree["depth"] == 3 and len(tree["sequence"]) == 3

    def walk(node):
        yield node
        for child in node.get("children", []):
            yield from walk(child)

    nodes = list(walk(tree["tree"]))
    assert len(nodes) == tree["nodes"]
    assert [n["behavior"] for n in nodes if n["chosen"]][1:] == tree["sequence"]
    assert all(len(n.get("children", [])) <= 2 for n in nodes)
    status, out, _ = bnc(capsys, "plan", ROBOT, "--format", "dot", "--depth", "3")
    assert status == 0 and out.startswith("digraph") and out.count("->") == len(nodes) - 1
    assert out.count("penwidth=3") == 3


def test_plan_from_a_given_state(capsys):
    state = "hand_is_empty, operational, sander_in_hand, board_somewhere, sprayer_somewhere"
    status, out, _ = bnc(capsys, "plan", ROBOT, "--state", state, "--format", "json")
    assert status == 0
    assert json.loads(out)["sequence"][:2] == ["pick_up_board", "sand_board_in_hand"]
    status, out, _ = bnc(capsys, "plan", ROBOT, "--state", '{"board_sanded": true, "self_painted": 1}')
    assert status == 0 and out.splitlines()[-1] == "chosen: (nothing executable)"


def test_plan_with_fixed_inputs_on_a_network_with_computed_sensors(capsys):
    inputs = {"ir": [800.0] + [0.0] * 7, "light": [480.0] * 8, "battery": 300.0, "light_dist": 900.0,
              "in_area": False}
    status, out, _ = bnc(capsys, "plan", KHEPERA, "--inputs", json.dumps(inputs), "--format", "json",
                         "--depth", "2")
    tree = json.loads(out)
    assert status == 0 and tree["score"] == "default"
    assert tree["sequence"][0] in ("avoid_obstacles", "go_straight")


@pytest.mark.parametrize("name", ["chain", "two_handed_robot", "blocks_world", "khepera_symbolic"])
def test_examples_check_without_diagnostics(name):
    from bndsl import check_file

    network, diagnostics, _ = check_file(EXAMPLES / f"{name}.bn")
    assert network is not None and diagnostics == []
    assert network.plan is not None and network.goals


def test_c_backend_runs_and_plans_like_python(capsys):
    from bndsl.runtime import c_backend

    if not c_backend.available():
        pytest.skip(c_backend.unavailable_reason())
    summaries = []
    for backend in ("py", "c"):
        status, out, _ = bnc(capsys, "run", ROBOT, "--world", "symbolic", "--plan", "--json", "--backend", backend)
        assert status == 0
        summary = last_json(out)
        summary["planning"] = {k: v for k, v in summary["planning"].items() if not k.startswith("ms")}
        summaries.append(summary)
    assert summaries[0] == summaries[1]
