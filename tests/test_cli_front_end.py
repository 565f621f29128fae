"""`bnc check`, `bnc graph` and `bnc fmt` as a user and other tools see them.

These pin the contracts of `spec/design.md` section 4 (exit statuses 0/1/2, the diagnostic line
format, the JSON shapes) and the behaviour around them (Graphviz missing or present,
`fmt --check`).  The CLI runs in-process through `bndsl.cli.main` for speed; argparse's
usage errors surface there as `SystemExit(2)`, which is what the `bnc` script exits with.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
import sys
from pathlib import Path

import pytest
from example_files import VALID_EXAMPLES

from bndsl.cli.main import main
from bndsl.linkgraph import LINK_TYPES

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = ROOT / "examples" / "khepera.bn"
CORPUS = ROOT / "tests" / "diagnostics"
DIAGNOSTIC_LINE = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<sev>error|warning)\[(?P<code>BN\d{4})\]: \S.*$")

VALID = """\
network tiny
input distance : real
output speed : real = 0
sensor far = distance > 10
sensor near = distance < 2
goal close = distance / 100
behavior drive {
    pre far
    add close, near
    del far
    do { speed = 1 }
}
behavior stop {
    pre near
    add close
    do { speed = 0 }
}
"""

# the links of VALID, worked out by hand from the definitions in linkgraph.py
VALID_LINKS = {
    ("successor", "drive", "stop", "near"),       # drive adds near, a precondition of stop
    ("predecessor", "stop", "drive", "near"),     # stop needs near, which drive adds
    ("sensor", "far", "drive", "far"),
    ("sensor", "near", "stop", "near"),
    ("goal", "close", "drive", "close"),
    ("goal", "close", "stop", "close"),
}


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """``(exit status, stdout, stderr)`` of one in-process `bnc` call."""
    try:
        status = main(list(argv))
    except SystemExit as exc:  # argparse usage errors
        status = exc.code if isinstance(exc.code, int) else 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return status, captured.out, captured.err


@pytest.fixture
def valid_file(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.bn"
    path.write_text(VALID)
    return path


# --- exit statuses ---------------------------------------------------------------------


def test_check_valid_exits_0_with_summary_on_stdout(capsys, valid_file):
    status, out, err = run(capsys, "check", str(valid_file))
    assert (status, err) == (0, "")
    assert out.startswith(f"{valid_file}: network `tiny` is valid: 2 behaviors")


def test_check_every_example_exits_0(capsys):
    for path in VALID_EXAMPLES:
        status, _out, err = run(capsys, "check", str(path))
        assert status == 0, err


def test_check_invalid_exits_1_and_reports_every_error(capsys, tmp_path):
    path = tmp_path / "bad.bn"
    path.write_text(VALID.replace("pre far", "pre fra").replace("speed = 0", "sped = 0"))
    status, out, err = run(capsys, "check", str(path))
    assert status == 1 and out == ""
    headers = [m for line in err.splitlines() if (m := DIAGNOSTIC_LINE.match(line))]
    assert [(m["code"], m["line"], m["col"]) for m in headers] == [("BN0104", "8", "9"), ("BN0303", "16", "10")]
    assert "bad.bn: 2 errors, 0 warnings" in err


def test_warnings_go_to_stderr_and_exit_0(capsys):
    path = CORPUS / "068_all_warnings.bn"
    status, out, err = run(capsys, "check", str(path))
    assert status == 0
    assert "is valid" in out and "(5 warnings)" in out
    assert sum(bool(DIAGNOSTIC_LINE.match(line)) for line in err.splitlines()) == 5


def test_rendered_diagnostic_has_source_line_caret_note_and_hint(capsys, tmp_path):
    path = tmp_path / "dup.bn"
    path.write_text("network n\ninput distance : real\nsensor distance\n")
    status, _out, err = run(capsys, "check", "-q", str(path))
    assert status == 1
    assert err.splitlines() == [
        f"{path}:3:8: error[BN0103]: `distance` is already declared as an input",
        "    sensor distance",
        "           ^~~~~~~~",
        f"{path}:2:7: note: first declared here",
        "    input distance : real",
        "          ^~~~~~~~",
    ]

    path.write_text("network n\ninput distance : real\nsensor far = distnce > 1\n")
    _status, _out, err = run(capsys, "check", "-q", str(path))
    assert "    = help: did you mean `distance`?" in err.splitlines()


@pytest.mark.parametrize("argv", [
    [],                                  # no command
    ["check"],                           # no file
    ["fmt", "a.bn", "b.bn"],             # two files to print at once
    ["check", "--bogus", "a.bn"],        # unknown option
    ["check", "--format", "xml", "a.bn"],
    ["frobnicate", "a.bn"],              # unknown command
    ["graph", "--format", "pdf", "a.bn"],
    ["fmt", "--check", "--write", "a.bn"],
])
def test_usage_errors_exit_2_with_one_error_line(capsys, argv):
    status, out, err = run(capsys, *argv)
    assert status == 2 and out == ""
    assert [line for line in err.splitlines() if line.startswith("bnc: error:")], err


@pytest.mark.parametrize("argv", [["--help"], ["check", "--help"], ["graph", "--help"], ["fmt", "--help"],
                                  ["--version"]])
def test_help_exits_0(capsys, argv):
    status, out, err = run(capsys, *argv)
    assert (status, err) == (0, "")
    assert out.startswith("usage: bnc") or out.startswith("bnc (bndsl) ")


@pytest.mark.parametrize("command", ["check", "graph", "fmt"])
def test_missing_file_and_directory_exit_1_with_a_diagnostic(capsys, tmp_path, command):
    for path, reason in ((tmp_path / "nope.bn", "no such file"), (tmp_path, "it is a directory")):
        status, _out, err = run(capsys, command, str(path))
        assert status == 1
        first = err.splitlines()[0]
        assert DIAGNOSTIC_LINE.match(first) and "error[BN0004]" in first and reason in first


# --- check --format json -------------------------------------------------------------------

DIAGNOSTIC_KEYS = {"file", "line", "col", "end_line", "end_col", "severity", "code", "message"}


def test_check_json_valid(capsys, valid_file):
    status, out, err = run(capsys, "check", "--format", "json", str(valid_file))
    assert (status, err) == (0, "")
    assert json.loads(out) == {"file": str(valid_file), "valid": True, "errors": 0, "warnings": 0, "diagnostics": []}


def test_check_json_invalid_shape(capsys):
    path = CORPUS / "015_duplicate_sensor.bn"
    status, out, err = run(capsys, "check", "--format", "json", str(path))
    assert status == 1 and err == ""
    report = json.loads(out)
    assert set(report) == {"file", "valid", "errors", "warnings", "diagnostics"}
    assert (report["valid"], report["errors"], report["warnings"]) == (False, 1, 0)
    [diag] = report["diagnostics"]
    assert DIAGNOSTIC_KEYS <= set(diag) <= DIAGNOSTIC_KEYS | {"hint", "secondary"}
    assert (diag["file"], diag["severity"], diag["code"]) == (str(path), "error", "BN0103")
    assert (diag["line"], diag["col"], diag["end_line"], diag["end_col"]) == (7, 8, 7, 16)
    assert diag["secondary"] == {"line": 4, "col": 7, "message": "first declared here"}


def test_check_json_hint_and_warnings(capsys):
    status, out, _err = run(capsys, "check", "--format", "json", str(CORPUS / "018_unknown_name_in_expression.bn"))
    assert status == 1
    [diag] = json.loads(out)["diagnostics"]
    assert diag["hint"] == "did you mean `distance`?"

    status, out, _err = run(capsys, "check", "--format", "json", str(CORPUS / "068_all_warnings.bn"))
    report = json.loads(out)
    assert status == 0 and report["valid"] and report["warnings"] == 5
    assert {d["severity"] for d in report["diagnostics"]} == {"warning"}


@pytest.mark.parametrize("name, line, col, hint", [
    ("018_unknown_name_in_expression", 6, 14, "did you mean `distance`?"),
    ("019_unknown_name_in_lists", 11, 16, "did you mean `close`?"),
    ("019_unknown_name_in_lists", 10, 14, "did you mean `far`?"),
    ("050_unknown_param", 7, 5, "did you mean `gamma`?"),
    ("092_misspelt_sensor_keyword", 9, 1, "did you mean `sensor`?"),
    ("040_unknown_function", 6, 14, "the functions are min, max, sum, abs, any, all, ramp, threshold"),
    ("026_unknown_type", 4, 18, "the types are `real` and `bool`"),
    ("061_init_listed_twice", 9, 17, "write `charged * N` for a count"),
])
def test_hints(capsys, name, line, col, hint):
    """The help lines that make a message actionable ("did you mean", the valid choices)."""
    _status, out, _err = run(capsys, "check", "--format", "json", str(CORPUS / f"{name}.bn"))
    hints = {(d["line"], d["col"]): d.get("hint") for d in json.loads(out)["diagnostics"]}
    assert hints[(line, col)] == hint


def test_check_json_unreadable_file(capsys, tmp_path):
    status, out, _err = run(capsys, "check", "--format", "json", str(tmp_path / "nope.bn"))
    assert status == 1
    assert [d["code"] for d in json.loads(out)["diagnostics"]] == ["BN0004"]


# --- graph --------------------------------------------------------------------------------


def test_graph_json_shape_as_design_section_4(capsys, valid_file):
    status, out, err = run(capsys, "graph", str(valid_file), "--format", "json")
    assert (status, err) == (0, "")
    graph = json.loads(out)
    assert set(graph) == {"network", "params", "sensors", "goals", "behaviors", "links"}
    assert graph["network"] == "tiny"
    assert graph["params"]["theta"] == 45.0
    assert [s["name"] for s in graph["sensors"]] == ["far", "near"]
    assert [g["name"] for g in graph["goals"]] == ["close"]
    assert [(b["name"], b["pre"], sorted(b["add"]), b["del"]) for b in graph["behaviors"]] == [
        ("drive", ["far"], ["close", "near"], ["far"]),
        ("stop", ["near"], ["close"], []),
    ]
    for behavior in graph["behaviors"]:
        assert set(behavior) == {"name", "pre", "add", "del"}
    for link in graph["links"]:
        assert set(link) == {"type", "from", "to", "via"}
        assert link["type"] in LINK_TYPES
    assert {(li["type"], li["from"], li["to"], li["via"]) for li in graph["links"]} == VALID_LINKS
    assert len(graph["links"]) == len(VALID_LINKS)


def test_graph_json_conflictor_and_protected_goal(capsys, tmp_path):
    path = tmp_path / "conflict.bn"
    path.write_text(VALID.replace("del far", "del far, safe").replace("pre near", "pre near, far")
                    .replace("add close\n", "add close, safe\n") + "goal safe = distance / 10\n")
    status, out, _err = run(capsys, "graph", str(path), "--format", "json")
    assert status == 0
    links = {(li["type"], li["from"], li["to"], li["via"]) for li in json.loads(out)["links"]}
    assert ("conflictor", "stop", "drive", "far") in links        # stop needs far, drive deletes it
    assert ("protected_goal", "safe", "drive", "safe") in links    # drive deletes goal safe
    assert ("predecessor", "drive", "stop", "far") not in links   # nobody adds far


def test_graph_json_khepera_table_1(capsys):
    status, out, _err = run(capsys, "graph", str(KHEPERA), "--format", "json")
    assert status == 0
    graph = json.loads(out)
    assert [b["name"] for b in graph["behaviors"]] == [
        "recharge_battery", "follow_light", "avoid_obstacles", "go_straight"]
    links = {(li["type"], li["from"], li["to"], li["via"]) for li in graph["links"]}
    # Table 1: go_straight adds obstacle_close, the precondition of avoid_obstacles
    assert ("successor", "go_straight", "avoid_obstacles", "obstacle_close") in links
    assert ("predecessor", "avoid_obstacles", "go_straight", "obstacle_close") in links
    assert ("predecessor", "recharge_battery", "follow_light", "in_recharge_area") in links
    assert ("goal", "full_battery", "recharge_battery", "full_battery") in links


def test_graph_output_file(capsys, valid_file, tmp_path):
    target = tmp_path / "out.json"
    status, out, err = run(capsys, "graph", str(valid_file), "--format", "json", "-o", str(target))
    assert (status, out, err) == (0, "", "")
    assert json.loads(target.read_text())["network"] == "tiny"


def test_graph_unwritable_output_is_one_line(capsys, valid_file, tmp_path):
    for target, reason in ((tmp_path / "no" / "such" / "dir.json", "No such file or directory"),
                           (tmp_path, "Is a directory")):
        status, out, err = run(capsys, "graph", str(valid_file), "--format", "json", "-o", str(target))
        assert (status, out) == (1, "")
        assert err.splitlines() == [f"bnc: error: cannot write `{target}`: {reason}"]


def test_graph_of_invalid_program_exits_1(capsys):
    status, out, err = run(capsys, "graph", str(CORPUS / "018_unknown_name_in_expression.bn"))
    assert status == 1 and out == ""
    assert any("error[BN0104]" in line for line in err.splitlines() if DIAGNOSTIC_LINE.match(line))


def _dot_statements(text: str) -> list[str]:
    """Checks DOT's lexical shape (balanced braces and quotes) and returns the top-level
    lines; a full DOT grammar is Graphviz's business."""
    depth, in_string, escaped = 0, False, False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char == "{":
            depth += 1
        elif char == "}":
            depth -= 1
            assert depth >= 0, "unbalanced `}`"
    assert depth == 0 and not in_string
    return [line.strip() for line in text.splitlines() if line.strip()]


def test_graph_dot_is_valid_looking(capsys, valid_file):
    status, out, err = run(capsys, "graph", str(valid_file), "--format", "dot")
    assert (status, err) == (0, "")
    lines = _dot_statements(out)
    assert lines[0] == 'digraph "tiny" {' and lines[-1] == "}"
    nodes = set(re.findall(r'^\s*"([sbg]:\w+)" \[label=', out, re.MULTILINE))
    assert nodes == {"s:far", "s:near", "b:drive", "b:stop", "g:close"}
    edges = re.findall(r'^\s*"([sbg]:\w+)" -> "([sbg]:\w+)" \[(.*)\];$', out, re.MULTILINE)
    edges = [edge for edge in edges if "style=invis" not in edge[2]]     # row stacking, not links
    assert len(edges) == len(VALID_LINKS)
    for source, target, attributes in edges:
        assert source in nodes and target in nodes
        assert "style=" in attributes
    # Figure 5: successor links dashed, predecessor links solid
    styles = {(s, t): a for s, t, a in edges}
    assert "style=dashed" in styles[("b:drive", "b:stop")]
    assert "style=solid" in styles[("b:stop", "b:drive")]


@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_graph_render_without_graphviz_draws_with_matplotlib(capsys, monkeypatch, valid_file, tmp_path, fmt):
    import bndsl.exporters

    monkeypatch.setattr(bndsl.exporters.shutil, "which", lambda name, *a, **k: None)
    target = tmp_path / f"graph.{fmt}"
    status, out, err = run(capsys, "graph", str(valid_file), "--format", fmt, "-o", str(target))
    assert (status, out, err) == (0, "", "")
    assert target.read_bytes().startswith(b"\x89PNG" if fmt == "png" else b"<?xml")


@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_graph_render_asking_for_graphviz_without_it_is_one_clear_line(capsys, monkeypatch, valid_file, tmp_path, fmt):
    import bndsl.exporters

    monkeypatch.setattr(bndsl.exporters.shutil, "which", lambda name, *a, **k: None)
    target = tmp_path / f"graph.{fmt}"
    status, out, err = run(capsys, "graph", str(valid_file), "--format", fmt, "-o", str(target),
                           "--renderer", "graphviz")
    assert status == 1 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bnc: error: ") and "Graphviz" in lines[0] and "`dot`" in lines[0]
    assert not target.exists()


def test_graph_render_needs_output_file(capsys, valid_file):
    status, _out, err = run(capsys, "graph", str(valid_file), "--format", "svg")
    assert status == 2 and "-o" in err


FAKE_DOT = """\
#!{python}
# A stand-in for Graphviz's `dot`: records its arguments and stdin in the output file.
import sys
args = sys.argv[1:]
if {fail!r}:
    sys.stderr.write("syntax error in line 1\\n")
    sys.exit(1)
with open(args[args.index("-o") + 1], "w") as out:
    out.write(" ".join(args) + "\\n" + sys.stdin.read())
"""


def _install_fake_dot(monkeypatch, directory: Path, fail: bool = False) -> None:
    directory.mkdir()
    script = directory / "dot"
    script.write_text(FAKE_DOT.format(python=sys.executable, fail=fail))
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", str(directory) + os.pathsep + os.environ.get("PATH", ""))


def test_graph_render_calls_dot(capsys, monkeypatch, valid_file, tmp_path):
    _install_fake_dot(monkeypatch, tmp_path / "bin")
    target = tmp_path / "graph.svg"
    status, out, err = run(capsys, "graph", str(valid_file), "--format", "svg", "-o", str(target))
    assert (status, out, err) == (0, "", "")
    arguments, dot_source = target.read_text().split("\n", 1)
    assert arguments.split() == ["-Tsvg", "-o", str(target)]
    assert dot_source.startswith('digraph "tiny" {')


def test_graph_render_dot_failure_is_one_line(capsys, monkeypatch, valid_file, tmp_path):
    _install_fake_dot(monkeypatch, tmp_path / "bin", fail=True)
    status, _out, err = run(capsys, "graph", str(valid_file), "--format", "svg", "-o", str(tmp_path / "g.svg"))
    assert status == 1
    assert err.splitlines() == ["bnc: error: `dot` failed: syntax error in line 1"]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz `dot` is not installed")
def test_graph_render_with_real_graphviz(capsys, valid_file, tmp_path):
    target = tmp_path / "graph.svg"
    status, _out, err = run(capsys, "graph", str(valid_file), "--format", "svg", "-o", str(target))
    assert status == 0, err
    assert "<svg" in target.read_text()


# --- fmt ----------------------------------------------------------------------------------


def test_fmt_check_on_canonical_and_non_canonical(capsys, tmp_path, valid_file):
    status, formatted, _err = run(capsys, "fmt", str(valid_file))
    assert status == 0
    canonical = tmp_path / "canonical.bn"
    canonical.write_text(formatted)
    assert run(capsys, "fmt", "--check", str(canonical)) == (0, "", "")
    assert run(capsys, "fmt", str(canonical)) == (0, formatted, "")   # idempotent

    messy = tmp_path / "messy.bn"
    messy.write_text(formatted.replace("network ", "network   ", 1))
    status, out, err = run(capsys, "fmt", "--check", str(messy))
    assert (status, out) == (1, "")
    assert err.splitlines() == [f"{messy}: would be reformatted"]
    assert messy.read_text() != formatted        # --check never writes


def test_fmt_write_rewrites_in_place(capsys, tmp_path):
    path = tmp_path / "messy.bn"
    path.write_text(VALID.replace("    pre far\n", "  pre   far  # why\n"))
    assert run(capsys, "fmt", "--write", str(path)) == (0, "", "")
    assert run(capsys, "fmt", "--check", str(path))[0] == 0
    assert "    pre far  # why\n" in path.read_text()


def test_fmt_keeps_comments(capsys, tmp_path):
    path = tmp_path / "commented.bn"
    path.write_text("# header\nnetwork n   # the name\n\n# about inputs\ninput x : real\n")
    status, out, _err = run(capsys, "fmt", str(path))
    assert status == 0
    assert out == "# header\nnetwork n  # the name\n\n# about inputs\ninput x : real\n"


def test_fmt_refuses_syntax_errors(capsys):
    path = CORPUS / "001_operator_without_operand.bn"
    status, out, err = run(capsys, "fmt", "--check", str(path))
    assert status == 1 and out == ""
    assert any("error[BN0001]" in line for line in err.splitlines())
    assert "not formatted: it has syntax errors" in err


def test_examples_are_canonically_formatted_or_fixable(capsys, tmp_path):
    """`fmt` output of every example passes `fmt --check` (formatting reaches a fixpoint)."""
    for example in sorted((ROOT / "examples").glob("*.bn")):
        status, out, err = run(capsys, "fmt", str(example))
        assert status == 0, err
        copy = tmp_path / example.name
        copy.write_text(out)
        assert run(capsys, "fmt", "--check", str(copy))[0] == 0, example.name


# Characters that str.splitlines() treats as line breaks but the .bn lexer does not (it
# counts "\n" only); all are legal inside a comment.
EXOTIC_BREAKS = ["\r", "\x0b", "\x0c", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


@pytest.mark.parametrize("separator", EXOTIC_BREAKS, ids=lambda c: f"U+{ord(c):04X}")
def test_rendered_source_line_after_odd_line_break_in_comment(capsys, tmp_path, separator):
    path = tmp_path / "odd.bn"
    path.write_text(f"network x\n# a{separator}comment\ninput d : real\nsensor far = d > $\n", newline="")
    status, _out, err = run(capsys, "check", "-q", str(path))
    lines = err.splitlines()
    assert status == 1 and lines[0].startswith(f"{path}:4:18: error[BN0002]")
    assert lines[1] == "    sensor far = d > $"
