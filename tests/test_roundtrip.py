"""`bnc fmt` keeps meaning: parse → format → parse gives the same AST (pycparser's c-to-c).

A hypothesis strategy writes random *valid* programs: inputs (scalars and arrays of both
types), outputs, constants, computed and state sensors with random typed expressions
(if/then/else, comparisons, and/or/not, min/max/sum/abs/any/all over arrays and argument
lists, indexing), goals with and without expressions, behaviors with pre/add/del/do in any
order, init, params and plan, declarations in shuffled order, laid out untidily (spaces,
line breaks, redundant parentheses, separators, comments).  For each program:

- the checker accepts it (`check_source` returns a network);
- ``parse(format(x)) == parse(x)`` (AST equality ignores spans);
- formatting is idempotent: ``format(format(x)) == format(x)``;
- every comment's text survives (possibly moved to a neighbouring line, or joined with
  the other comments of a one-line element);
- the link-graph JSON and DOT exporters take the network;
- no cascades: misspelling one use of a name gives exactly one error, at that use.

Every file of `examples/` and `spec/conformance/`, and every corpus program that parses,
gets the same round trip.
"""

from __future__ import annotations

import json
import re
import string
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import ast, check_source, rules
from bndsl.exporters import to_dot
from bndsl.formatter import format_program
from bndsl.linkgraph import graph_json
from bndsl.parser import parse
from bndsl.diagnostics import source_lines
from bndsl.settings import MAX_PLAN_NODES, PARAMS, PLAN, SettingSpec, plan_nodes

ROOT = Path(__file__).resolve().parent.parent
PROGRAM_FILES = sorted((ROOT / "examples").glob("*.bn")) + sorted((ROOT / "spec" / "conformance").rglob("*.bn"))

# Name stems include keywords and builtins as prefixes (`if0`, `max_1`): still names.
STEMS = ("a", "x", "ir", "light", "speed", "near", "if", "not_", "max_", "input", "goal_", "done")


@dataclass
class Scope:
    """What expressions may read, by type, while a program is being generated."""

    real: list[str] = field(default_factory=list)           # real inputs and constants
    boolean: list[str] = field(default_factory=list)        # bool inputs and sensors
    real_arrays: list[tuple[str, int]] = field(default_factory=list)
    bool_arrays: list[tuple[str, int]] = field(default_factory=list)
    constants: list[str] = field(default_factory=list)      # real constants (no inputs)


class Names:
    def __init__(self, draw):
        self.draw = draw
        self.count = 0

    def fresh(self) -> str:
        self.count += 1
        return f"{self.draw(st.sampled_from(STEMS))}{self.count}"


def number_text(draw) -> str:
    value = draw(st.one_of(
        st.integers(0, 1000),
        st.floats(min_value=0, max_value=1e20, allow_nan=False, allow_infinity=False),
    ))
    if isinstance(value, int):
        return str(value)
    return draw(st.sampled_from([repr(value), f"{value:.6e}", f"{value:.3f}"]))


def nonzero_number_text(draw) -> str:
    return str(draw(st.integers(1, 1000))) if draw(st.booleans()) else repr(draw(st.floats(0.5, 1e6)))


def paren(draw, text: str) -> str:
    """Compound sub-expressions always get parentheses (sometimes two pairs); the
    formatter's job is to drop the unneeded ones."""
    return f"(({text}))" if draw(st.integers(0, 5)) == 0 else f"({text})"


def index_text(draw, size: int) -> str:
    i = draw(st.integers(0, size - 1))
    if i > 0 and draw(st.booleans()):
        j = draw(st.integers(0, i))
        return f"{j} + {i - j}"                     # a constant expression, folded
    return str(i)


def real_expr(draw, scope: Scope, depth: int, constant: bool = False) -> str:
    """A real-typed expression; ``constant`` limits it to literals and constants."""
    leaves = ["number"]
    if constant:
        leaves += ["const"] * bool(scope.constants)
    else:
        leaves += ["name"] * bool(scope.real) + ["element"] * bool(scope.real_arrays)
    compound = ["unary", "binary", "divide"]
    if not constant:
        compound += ["if", "reduce_array", "reduce_args", "abs"]
        compound += ["reduce_array"] * bool(scope.real_arrays)
    kind = draw(st.sampled_from(leaves + (compound if depth > 0 else [])))
    sub = lambda: real_expr(draw, scope, depth - 1, constant)  # noqa: E731
    if kind == "number":
        return number_text(draw)
    if kind == "const":
        return draw(st.sampled_from(scope.constants))
    if kind == "name":
        return draw(st.sampled_from(scope.real))
    if kind == "element":
        name, size = draw(st.sampled_from(scope.real_arrays))
        return f"{name}[{index_text(draw, size)}]"
    if kind == "unary":
        return "-" + paren(draw, sub())
    if kind == "binary":
        return f"{paren(draw, sub())} {draw(st.sampled_from('+-*'))} {paren(draw, sub())}"
    if kind == "divide":
        # a divisor that cannot fold to 0: a non-zero literal, or an input
        inputs = [n for n in scope.real if n not in scope.constants]
        divisor = nonzero_number_text(draw) if constant or not inputs else draw(st.sampled_from(
            [nonzero_number_text(draw), draw(st.sampled_from(inputs))]))
        return f"{paren(draw, sub())} / {divisor}"
    if kind == "if":
        return f"if {bool_expr(draw, scope, depth - 1)} then {sub()} else {sub()}"
    if kind == "reduce_array" and scope.real_arrays:
        name, _size = draw(st.sampled_from(scope.real_arrays))
        return f"{draw(st.sampled_from(['min', 'max', 'sum']))}({name})"
    if kind == "abs":
        return f"abs({sub()})"
    function = draw(st.sampled_from(["min", "max", "sum"]))
    return f"{function}({', '.join(sub() for _ in range(draw(st.integers(1, 3))))})"


def bool_expr(draw, scope: Scope, depth: int) -> str:
    leaves = ["literal"] + ["name"] * bool(scope.boolean) + ["element"] * bool(scope.bool_arrays)
    compound = ["compare", "compare", "equal_bools", "logic", "not", "if", "any_args"]
    compound += ["any_array"] * bool(scope.bool_arrays)
    kind = draw(st.sampled_from(leaves + (compound if depth > 0 else ["compare"])))
    sub = lambda: bool_expr(draw, scope, depth - 1)  # noqa: E731
    if kind == "literal":
        return draw(st.sampled_from(["true", "false"]))
    if kind == "name":
        return draw(st.sampled_from(scope.boolean))
    if kind == "element":
        name, size = draw(st.sampled_from(scope.bool_arrays))
        return f"{name}[{index_text(draw, size)}]"
    if kind == "compare":
        depth = max(depth - 1, 0)
        op = draw(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]))
        return f"{paren(draw, real_expr(draw, scope, depth))} {op} {paren(draw, real_expr(draw, scope, depth))}"
    if kind == "equal_bools":
        return f"{paren(draw, sub())} {draw(st.sampled_from(['==', '!=']))} {paren(draw, sub())}"
    if kind == "logic":
        return f"{paren(draw, sub())} {draw(st.sampled_from(['and', 'or']))} {paren(draw, sub())}"
    if kind == "not":
        return "not " + paren(draw, sub())
    if kind == "if":
        return f"if {sub()} then {sub()} else {sub()}"
    if kind == "any_array":
        name, _size = draw(st.sampled_from(scope.bool_arrays))
        return f"{draw(st.sampled_from(['any', 'all']))}({name})"
    function = draw(st.sampled_from(["any", "all"]))
    return f"{function}({', '.join(sub() for _ in range(draw(st.integers(1, 3))))})"


def subset(draw, items: list[str], max_size: int = 3) -> list[str]:
    if not items:
        return []
    return draw(st.lists(st.sampled_from(items), unique=True, max_size=max_size))


def settings_block(draw, keyword: str, entries: list[str]) -> str:
    separator = draw(st.sampled_from(["\n    ", "; ", ", ", "  "]))
    if separator.startswith("\n"):   # comments only where a line break follows
        entries = [e + comment(draw) for e in entries[:-1]] + entries[-1:]
    return f"{keyword} {{ {separator.join(entries)} }}"


def setting_value(draw, spec: SettingSpec, scope: Scope) -> str:
    """A valid value for ``spec``, read from the settings catalogue (so a changed range
    changes the generator, not this test)."""
    if spec.kind == "bool":
        return draw(st.sampled_from(["true", "false", "not false"]))
    if spec.kind == "word":
        return draw(st.sampled_from([w for w in spec.words if spec.name != "rule" or not rules.is_ebn(w)]))
    if spec.kind == "score":
        return draw(st.sampled_from([*spec.words, real_expr(draw, scope, 2)]))
    if spec.kind == "integer":
        low = int(spec.low if spec.low is not None else 0)
        high = int(spec.high if spec.high is not None else low + 500)
        return str(draw(st.integers(low, high)))
    candidates = [("0", 0.0), ("0.5", 0.5), ("1", 1.0), ("20", 20.0), ("45 / 2", 22.5), ("1 + 1", 2.0),
                  ("0.01", 0.01), ("0.99", 0.99), ("1e3", 1000.0)]
    drawn = draw(st.floats(0, 1000))
    candidates.append((repr(drawn), drawn))
    accepted = [text for text, value in candidates if spec.accepts(value)]
    return draw(st.sampled_from(accepted))


def settings_choice(draw, keyword: str, catalogue: dict[str, SettingSpec], scope: Scope) -> str:
    # the threshold-loop rules' settings only: ebn networks need resources for their writers
    names = sorted(n for n in catalogue if n not in rules.RULES["ebn"].own_settings)
    chosen = draw(st.lists(st.sampled_from(names), unique=True, max_size=5))
    values = {name: setting_value(draw, catalogue[name], scope) for name in chosen}
    if keyword == "plan":        # the tree's size bounds breadth and depth together
        breadth = int(values.get("breadth", catalogue["breadth"].default))
        depth = int(values.get("depth", catalogue["depth"].default))
        while plan_nodes(breadth, depth) > MAX_PLAN_NODES:
            depth -= 1
        if "depth" in values or depth != catalogue["depth"].default:
            values["depth"] = str(depth)
    return settings_block(draw, keyword, [f"{name} = {value}" for name, value in values.items()])


COMMENT_TEXT = st.text(alphabet=string.ascii_letters + string.digits + string.punctuation + " \t", max_size=20)


def comment(draw) -> str:
    """A trailing comment, or nothing (most lines have none)."""
    return "  # " + draw(COMMENT_TEXT) if draw(st.integers(0, 4)) == 0 else ""


def behavior_decl(draw, name: str, sensors: list[str], goals: list[str], outputs: dict[str, str],
                  scope: Scope) -> str:
    pre = subset(draw, sensors)
    add = subset(draw, sensors + goals)
    delete = subset(draw, [n for n in sensors + goals if n not in add])
    targets = subset(draw, sorted(outputs), max_size=4)
    assignments = [
        f"{t} = " + (real_expr(draw, scope, 2) if outputs[t] == "real" else bool_expr(draw, scope, 2))
        for t in targets
    ]
    multiline = draw(st.booleans())
    clauses = []
    for keyword, names in (("pre", pre), ("add", add), ("del", delete)):
        if names:
            clauses.append(f"{keyword} {', '.join(names)}")
    if assignments or draw(st.booleans()):
        separator = draw(st.sampled_from(["  ", "; ", "\n        "]))
        if separator.startswith("\n") and multiline:   # a comment needs a line break after it
            assignments = [a + comment(draw) for a in assignments[:-1]] + assignments[-1:]
        clauses.append("do { " + separator.join(assignments) + " }")
    clauses = list(draw(st.permutations(clauses)))
    if not multiline:
        return f"behavior {name} {{ " + " ".join(clauses) + " }"
    lines = [f"behavior {name} {{" + comment(draw)]
    for clause in clauses:
        if draw(st.integers(0, 5)) == 0:
            lines.append("    # " + draw(COMMENT_TEXT))
        lines.append("    " + clause + comment(draw))
    return "\n".join(lines + ["}"])


@st.composite
def valid_programs(draw) -> str:
    names = Names(draw)
    scope = Scope()
    items: list[str] = []

    for _ in range(draw(st.integers(0, 4))):
        name, base = names.fresh(), draw(st.sampled_from(["real", "bool"]))
        if draw(st.booleans()):
            size = draw(st.integers(1, 6))
            (scope.real_arrays if base == "real" else scope.bool_arrays).append((name, size))
            items.append(f"input {name}[{size}] : {base}")
        else:
            (scope.real if base == "real" else scope.boolean).append(name)
            items.append(f"input {name} : {base}")

    for _ in range(draw(st.integers(0, 3))):
        name = names.fresh()
        # reads earlier constants only (no circle), but is placed anywhere: order is free
        items.append(f"const {name} = {real_expr(draw, scope, 2, constant=True)}")
        scope.constants.append(name)
    scope.real += scope.constants

    outputs: dict[str, str] = {}
    for _ in range(draw(st.integers(0, 3))):
        name, base = names.fresh(), draw(st.sampled_from(["real", "bool"]))
        outputs[name] = base
        default = real_expr(draw, scope, 1, constant=True) if base == "real" else draw(
            st.sampled_from(["true", "false", "not true"]))
        items.append(f"output {name} : {base} = {default}")

    sensors, state_sensors = [], []
    for _ in range(draw(st.integers(1, 5))):
        name = names.fresh()
        if draw(st.integers(0, 2)) == 0:
            state_sensors.append(name)
            items.append(f"sensor {name}")
        else:
            # reads earlier sensors only, so there is no cycle
            items.append(f"sensor {name} = {bool_expr(draw, scope, 3)}")
        sensors.append(name)
        scope.boolean.append(name)

    goals = []
    for sensor in subset(draw, sensors, max_size=2):
        goals.append(sensor)
        items.append(f"goal {sensor}")
    for _ in range(draw(st.integers(0, 3))):
        name = names.fresh()
        goals.append(name)
        value = real_expr(draw, scope, 2) if draw(st.booleans()) else bool_expr(draw, scope, 2)
        items.append(f"goal {name} = {value}")

    for _ in range(draw(st.integers(1, 4))):
        items.append(behavior_decl(draw, names.fresh(), sensors, [g for g in goals if g not in sensors],
                                   outputs, scope))

    if state_sensors and draw(st.booleans()):
        entries = [s + (f" * {n}" if (n := draw(st.integers(1, 3))) > 1 or draw(st.booleans()) else "")
                   for s in subset(draw, state_sensors)]
        items.append(settings_block(draw, "init", entries))
    if draw(st.booleans()):
        params = settings_choice(draw, "params", PARAMS, scope)
        if "state = strips" in params:       # true or false only: no counts in `init` (BN0505)
            items = [re.sub(r" \* [2-9]", "", item) if item.startswith("init") else item for item in items]
        items.append(params)
    if draw(st.booleans()):
        items.append(settings_choice(draw, "plan", PLAN, scope))

    items = list(draw(st.permutations(items)))
    text = []
    for item in [f"network {names.fresh()}"] + items:
        if draw(st.integers(0, 4)) == 0:
            text.append("# " + draw(COMMENT_TEXT))
        text.append(item + comment(draw))
        if draw(st.booleans()):
            text.append("")
    return "\n".join(text) + "\n"


def comments(source: str) -> list[str]:
    """Every comment's text, in order (the lexer's view: `source_lines`)."""
    return [line[line.index("#"):].rstrip() for line in source_lines(source) if "#" in line]


def comment_fragments(source: str) -> list[str]:
    """The text of all comments, cut at every `#`: the formatter may join the comments of
    an element written over several lines into one trailing comment (`# one  # two`)."""
    return sorted(f.strip() for c in comments(source) for f in c.split("#") if f.strip())


def assert_round_trip(source: str, name: str = "<generated>") -> None:
    program, diagnostics = parse(source, name)
    assert not diagnostics, [d.message for d in diagnostics]
    formatted = format_program(program, source)
    again, diagnostics = parse(formatted, name)
    assert not diagnostics, f"formatted text does not parse: {[d.message for d in diagnostics]}\n{formatted}"
    assert again == program, f"parse(format(x)) != parse(x)\n--- source\n{source}\n--- formatted\n{formatted}"
    assert format_program(again, formatted) == formatted, "formatting is not idempotent"
    assert comment_fragments(formatted) == comment_fragments(source), "a comment was lost or changed"


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(source=valid_programs())
def test_generated_programs_check_and_round_trip(source):
    network, diagnostics = check_source(source, "generated.bn")
    errors = [f"{d.code} {d.span.line}:{d.span.col} {d.message}" for d in diagnostics if d.is_error]
    assert network is not None, f"checker rejected a valid program: {errors}\n{source}"
    assert_round_trip(source)
    # the exporters take every valid network
    graph = json.loads(json.dumps(graph_json(network)))
    assert [b["name"] for b in graph["behaviors"]] == [b.name for b in network.behaviors]
    assert to_dot(network).startswith(f'digraph "{network.name}" {{')


@pytest.mark.parametrize("path", PROGRAM_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_program_files_round_trip(path):
    assert_round_trip(path.read_text(encoding="utf-8"), str(path))


@pytest.mark.parametrize("path", PROGRAM_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_program_files_are_canonically_formatted(path):
    """The programs we ship are the ones users copy: `bnc fmt --check` passes on each."""
    source = path.read_text(encoding="utf-8")
    program, diagnostics = parse(source, str(path))
    assert not diagnostics
    assert format_program(program, source) == source, f"run `bnc fmt --write {path.relative_to(ROOT)}`"


def _corpus_without_syntax_errors() -> list[tuple[Path, str]]:
    files = []
    for path in sorted((ROOT / "tests" / "diagnostics").glob("*.bn")):
        if path.is_file():
            text = path.read_bytes().decode("utf-8", errors="replace")
            if not parse(text)[1]:
                files.append((path, text))
    return files


def test_diagnostics_corpus_round_trips():
    """The corpus programs that parse (their errors are the checker's) are odd, real
    inputs for the formatter: every one must round-trip as well."""
    files = _corpus_without_syntax_errors()
    assert len(files) > 40
    for path, text in files:
        assert_round_trip(text, str(path))


def test_program_files_exist():
    assert any(p.parent.name == "examples" for p in PROGRAM_FILES)


@pytest.mark.parametrize("source", [
    "network n\ninput x : real\nsensor s = -(-x) > 1 - (2 - 3)\n",
    "network n\ninput x : real\nsensor s = (not (x > 1)) == (not (x < 2))\n",
    "network n\ninput x : real\nsensor s = (if x > 1 then 2 else 3) + 1 > (if true then x else 0)\n",
    "network n\ninput x : real\nsensor s = if if x > 1 then true else false then x > 2 else not x > 3\n",
    "network n\ninput x : bool\nsensor s = (x or x) and not (x and x or x)\n",
    "network n\ninput x : real\nconst c = 1e-7 * 2.5E+3 + .5\nsensor s = x / (x * c) > 12345678901234567890\n",
    "network n\ninput v[3] : real\nsensor s = sum(v) - v[1 + 1] / -v[0] >= abs(-(v[2]))\n",
])
def test_tricky_expressions_round_trip(source):
    assert check_source(source + "behavior b { pre s }\n")[0] is not None
    assert_round_trip(source)


def test_comments_survive_formatting():
    source = ("# head\nnetwork n  # name\ninput x : real # x\nsensor s = x > 1  # s\n"
              "    # inside\nbehavior b { pre s }  # b\n# tail\n")
    formatted = format_program(parse(source)[0], source)
    assert sorted(comments(formatted)) == sorted(comments(source))


@pytest.mark.parametrize("separator", ["\r", "\x0b", "\x0c", "\x1c", "\x85", "\u2028", "\u2029"],
                         ids=lambda c: f"U+{ord(c):04X}")
def test_comments_with_odd_line_breaks_survive(separator):
    source = f"network n  # a{separator}b\ninput x : real  # c\nsensor s = x > 1  # e\nbehavior b {{ pre s }}\n"
    formatted = format_program(parse(source)[0], source)
    assert comments(formatted) == comments(source)


@pytest.mark.parametrize("terms", [250, 1000])
def test_long_flat_chains_are_rejected_with_one_clear_error_each(terms):
    """A sum of many terms nests as deep as it is long (the operators associate to the
    left, and regrouping would change the floating-point result), so past the bound every
    such expression gets one BN0216 with a hint, and nothing cascades from it.
    (The bound is a design decision, spec/language.md "Static checks".)"""
    inputs = "\n".join(f"input x{i} : real" for i in range(terms))
    total = " + ".join(f"x{i}" for i in range(terms))
    either = " or ".join(f"x{i} > 0" for i in range(terms))
    source = f"network flat\n{inputs}\nsensor s = {total} > 1\nsensor t = {either}\ngoal g = x0\nbehavior b {{ pre s, t add g }}\n"
    network, diagnostics = check_source(source)
    errors = [d for d in diagnostics if d.is_error]
    assert network is None
    assert [(d.code, d.span.line) for d in errors] == [("BN0216", terms + 2), ("BN0216", terms + 3)]
    assert all(d.hint for d in errors)


def name_uses(program: ast.Program) -> list[ast.Name]:
    """Every name a program *uses* (in expressions, lists, `do` targets, `init`)."""
    found: list[ast.Name] = []

    def visit(node) -> None:
        if isinstance(node, ast.Name):
            found.append(node)
        elif isinstance(node, ast.Index):
            found.append(node.base)
            visit(node.index)
        elif isinstance(node, ast.Call):
            for argument in node.args:
                visit(argument)
        elif isinstance(node, ast.Unary):
            visit(node.operand)
        elif isinstance(node, ast.Binary):
            visit(node.left)
            visit(node.right)
        elif isinstance(node, ast.IfElse):
            for part in (node.cond, node.then, node.otherwise):
                visit(part)

    for item in program.items:
        if isinstance(item, (ast.SensorDecl, ast.GoalDecl)) and item.expr is not None:
            visit(item.expr)
        elif isinstance(item, ast.ConstDecl):
            visit(item.value)
        elif isinstance(item, ast.OutputDecl):
            visit(item.default)
        elif isinstance(item, (ast.ParamsBlock, ast.PlanBlock)):
            for setting in item.settings:
                if not isinstance(setting.value, ast.Name):   # a word (`mkc`, `paper`) is no use
                    visit(setting.value)
        elif isinstance(item, ast.InitBlock):
            found.extend(entry.name for entry in item.entries)
        elif isinstance(item, ast.BehaviorDecl):
            for clause in item.clauses:
                found.extend(clause.names)
                for assignment in clause.assignments:
                    found.append(assignment.target)
                    visit(assignment.value)
    return found


@settings(max_examples=100, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(source=valid_programs(), data=st.data())
def test_one_unknown_name_gives_one_error(source, data):
    """No cascades: misspell one use of a name in a valid program and exactly one error
    is reported, at that use (however the name is used, and whatever depends on it)."""
    uses = name_uses(parse(source)[0])
    if not uses:
        return
    name = data.draw(st.sampled_from(uses))
    lines = source.split("\n")
    line = lines[name.span.line - 1]
    start = re.compile(rf"\b{name.id}\b").search(line, name.span.col - 1).start()
    lines[name.span.line - 1] = line[:start] + "zz_unknown" + line[start + len(name.id):]
    _network, diagnostics = check_source("\n".join(lines))
    errors = [(d.code, d.span.line, d.span.col) for d in diagnostics if d.is_error]
    assert len(errors) == 1 and errors[0][1:] == (name.span.line, name.span.col), errors
