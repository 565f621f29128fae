"""Writes `spec/diagnostics.md` from the catalogue below and the corpus next to this file.

The catalogue holds what a person must write (each code's title, meaning and fix); the
bad example of each code is a corpus program, shown without its `# expect:` header, and
the message is what `bnc check` prints for that program today, so the document shows
real output.  Run it after changing a message or adding a code:

    .venv/bin/python tests/diagnostics/render_spec.py > spec/diagnostics.md

`tests/test_diagnostics_corpus.py` checks that every code the front end emits has a
section in the document.
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path

from bndsl import check_file, check_source
from bndsl.diagnostics import render_all

CORPUS = Path(__file__).resolve().parent

# code: (severity, title, meaning, fix, corpus examples)
CATALOGUE: dict[str, tuple[str, str, str, str, tuple[str, ...]]] = {
    "BN0001": ("error", "unexpected token",
               "The parser met a token that cannot continue the declaration: two operators in "
               "a row, a keyword where a name must be, a real number as an array size, a "
               "chained comparison, a `;` after a declaration.  The message names the token and "
               "the help line what could have come instead.  The rest of the file is still "
               "parsed: each declaration that starts on a new line with a top-level keyword is "
               "parsed on its own, so one run reports every broken declaration.",
               "Correct the token at the caret; for `a < b < c` write `a < b and b < c`.",
               ("001_operator_without_operand", "004_chained_comparison")),
    "BN0002": ("error", "unexpected character",
               "A character that is not part of the language: `$`, `@`, a non-ASCII letter, a "
               "control character, or a NUL byte (usually a binary file).",
               "Remove the character.  Names are ASCII: `[A-Za-z_][A-Za-z0-9_]*` (write `theta`, "
               "not `θ`).",
               ("006_unexpected_character", "007_unicode_name")),
    "BN0003": ("error", "unexpected end of declaration / file",
               "The declaration (or the whole file) ends while something is still missing: an "
               "expression after `=`, a closing `}` or `)`.",
               "Complete the declaration; check that every `{` and `(` is closed.",
               ("009_unfinished_declaration",)),
    "BN0004": ("error", "cannot read the file",
               "The path does not exist, is a directory, or cannot be read (permissions).",
               "Pass the path of a readable `.bn` file.",
               ()),
    "BN0005": ("error", "not UTF-8",
               "The file is not valid UTF-8; the position is the first bad byte's.  `.bn` "
               "files are UTF-8 (only comments may hold non-ASCII characters).",
               "Re-save the file as UTF-8 (e.g. `iconv -f latin1 -t utf-8`).",
               ()),
    "BN0101": ("error", "missing network declaration",
               "Every file declares its network's name with `network NAME`; reported at the "
               "start of the file.",
               "Add `network my_robot` (usually the first line).",
               ("013_missing_network",)),
    "BN0102": ("error", "second network declaration",
               "A file holds exactly one network; the note points at the first declaration.",
               "Delete the second `network` line, or split the file in two.",
               ("014_two_networks",)),
    "BN0103": ("error", "name declared twice",
               "Inputs, outputs, constants, sensors, goals and behaviors share one namespace, "
               "so a name can be declared once.  (A `goal NAME` without an expression names an "
               "existing sensor and is the one allowed reuse.)  The note points at the first "
               "declaration.",
               "Rename one of the two.",
               ("015_duplicate_sensor", "086_duplicate_across_kinds")),
    "BN0104": ("error", "unknown name",
               "A name that nothing declares, in an expression, a `pre`/`add`/`del` list or "
               "`init`.  When a declared name is close, the help line suggests it.  Names of "
               "declarations that failed to parse are not reported again.",
               "Fix the spelling or declare the name.",
               ("018_unknown_name_in_expression", "019_unknown_name_in_lists")),
    "BN0201": ("error", "type mismatch",
               "An expression has the wrong type for its place: a sensor that is not bool, `+` "
               "on a bool, `not` on a real, `==` between a bool and a real, `if` branches of "
               "two types, an output default or the plan's `score` of the wrong type.",
               "Make the types agree: compare a real to get a bool (`x > 0`), use "
               "`if c then 1 else 0` to turn a bool into a real.",
               ("020_sensor_not_bool", "022_if_branches_differ", "024_compare_bool_with_real")),
    "BN0202": ("error", "unknown type",
               "The types are `real` and `bool`.",
               "Write `real` (for numbers, including integers) or `bool`.",
               ("026_unknown_type",)),
    "BN0203": ("error", "array misuse",
               "A whole array used as a value (`ir > 10`), or an index applied to something "
               "that is not an array input.",
               "Index the array (`ir[0]`) or reduce it (`max(ir)`, `min(ir)`, `sum(ir)`); "
               "index array inputs only.",
               ("027_array_as_value", "028_index_a_scalar")),
    "BN0204": ("error", "index out of range",
               "Indices are constant and checked: an array of N elements has indices 0 … N-1.",
               "Use an index in range, or enlarge the input's declared size.",
               ("029_index_out_of_range",)),
    "BN0205": ("error", "index is not a constant integer",
               "An index is a constant integer expression; a fraction or a boolean is not.",
               "Write an integer (constants and arithmetic on them are fine: `ir[n - 1]`).",
               ("030_index_not_integer", "031_index_bool")),
    "BN0206": ("error", "wrong use of a builtin function",
               "`min max sum` take one array or one or more reals, `any all` one array or one "
               "or more bools, `abs` exactly one real; a call needs at least one argument, and "
               "a function name is not a value.",
               "Pass either one array or several scalars of the right type; call functions "
               "with parentheses.",
               ("032_builtin_misuse",)),
    "BN0207": ("error", "division by zero in a constant",
               "The divisor folds to the constant 0.  (Division by a value that is only zero "
               "at run time is IEEE-754 division and not an error.)",
               "Fix the constant; guard with `if` if a zero divisor is intended.",
               ("033_constant_division_by_zero",)),
    "BN0208": ("error", "bad array size",
               "An array has 1 to 65536 elements.",
               "Declare a size in range, or a scalar input (no `[N]`).",
               ("034_empty_array",)),
    "BN0209": ("error", "not a constant",
               "Constants, output defaults, parameter and plan values are fixed when the "
               "program is checked, so they cannot read inputs or sensors.",
               "Use a number or a `const`; move input-dependent logic into a sensor or goal.",
               ("035_const_reads_input", "036_parameter_reads_input")),
    "BN0210": ("error", "sensors defined in a circle",
               "Computed sensors that read each other in a cycle have no evaluation order.  "
               "Reported once, at the first sensor of the circle.",
               "Break the cycle: compute one of them from the inputs only, or make it a state "
               "proposition (`sensor NAME`).",
               ("037_sensor_cycle",)),
    "BN0211": ("error", "not readable in an expression",
               "Expressions read inputs, constants and sensors.  Goals, behaviors and outputs "
               "are not values (an output is written by behaviors, never read).",
               "Read the sensor or input the goal is computed from, or introduce a sensor.",
               ("038_read_a_goal", "039_read_an_output")),
    "BN0212": ("error", "unknown function",
               "The functions are `min max sum abs any all`.",
               "Use one of them (the help line suggests a close one).",
               ("040_unknown_function",)),
    "BN0214": ("error", "number too large",
               "A literal beyond the range of an IEEE-754 double (about 1.8e308).",
               "Use a smaller number.",
               ("041_number_too_large",)),
    "BN0215": ("error", "constants defined in a circle",
               "Constants may be declared in any order, but a constant cannot (directly or "
               "through others) read itself: it would have no value.  Reported once, at the "
               "first constant of the circle.",
               "Give one of the constants a value that does not read the others.",
               ("090_const_cycle",)),
    "BN0216": ("error", "expression nested too deeply",
               "An expression more than 200 levels deep (for example a sum of hundreds of terms, "
               "which associates to the left).  The bound keeps every stage that walks "
               "expressions well inside Python's recursion limit.",
               "Name parts of it as sensors or constants, or reduce an array input with "
               "`sum`, `min`, `max`, `any` or `all`.",
               ("099_nested_too_deeply",)),
    "BN0301": ("error", "precondition is not a sensor",
               "`pre` lists sensors (propositions that are true or false each tick); goals, "
               "inputs and behaviors are not.",
               "Name a sensor, or declare one: `sensor obstacle_close = max(ir) > 700`.",
               ("042_precondition_not_sensor",)),
    "BN0302": ("error", "add/delete list names something else",
               "`add` and `del` list sensors and goals.",
               "Name a sensor or goal; to read an input, declare a sensor over it.",
               ("043_add_an_input", "083_add_a_behavior")),
    "BN0303": ("error", "assignment to something that is not an output",
               "A `do` block assigns outputs only: the name is unknown or declared as "
               "something else.",
               "Assign a declared output (`output left : real = 0`), or fix the spelling.",
               ("044_assign_not_output",)),
    "BN0304": ("error", "assigned value has the wrong type",
               "The value assigned to an output must have the output's type.",
               "Convert (`if far then 1 else 0`) or change the output's type.",
               ("045_assign_wrong_type",)),
    "BN0305": ("error", "clause given twice",
               "A behavior has at most one `pre`, `add`, `del` and `do` clause.",
               "Merge the two clauses: `add a, b`, one `do { … }` block.",
               ("046_two_add_clauses",)),
    "BN0306": ("error", "output assigned twice in one block",
               "Each output is assigned at most once per `do` block.",
               "Keep one assignment (combine the values with `if` if needed).",
               ("047_output_assigned_twice",)),
    "BN0307": ("error", "name listed twice in a clause",
               "A name appears at most once in one `pre`, `add` or `del` list.",
               "Delete the repetition.",
               ("048_listed_twice",)),
    "BN0308": ("error", "added and deleted by one behavior",
               "A behavior cannot both make a proposition true and make it false.",
               "Keep it in one of the two lists.",
               ("049_add_and_delete",)),
    "BN0401": ("error", "unknown setting",
               "`params` and `plan` accept fixed lists of settings (spec/language.md); the help "
               "line suggests a close name or lists them.",
               "Fix the spelling, or move the setting to the right block.",
               ("050_unknown_param", "051_unknown_plan_setting")),
    "BN0402": ("error", "setting out of range",
               "Gains `phi gamma delta` are >= 0, `theta` and `pi` > 0, `theta_decay` in "
               "(0, 1), `max_rounds` an integer >= 1, `breadth` 1..16 and `depth` 1..32 "
               "integers.",
               "Use a value in the stated range.",
               ("052_param_out_of_range",)),
    "BN0403": ("error", "setting of the wrong kind",
               "A word setting (`rule`: `mkc` or `maes89`; `execute`: `sequence` or "
               "`first`) got something else, a boolean setting (`reset_theta`, "
               "`reset_winner`, `transpositions`) a number, or a number setting a boolean.",
               "Use one of the listed words, `true`/`false`, or a number.",
               ("053_param_wrong_kind",)),
    "BN0404": ("error", "setting given twice",
               "A setting appears at most once in its block; the note points at the first.",
               "Delete one of the two.",
               ("054_param_set_twice",)),
    "BN0405": ("error", "block given twice",
               "A file has at most one `params`, one `plan` and one `init` block.",
               "Merge the blocks.",
               ("055_two_params_blocks",)),
    "BN0501": ("error", "init names a computed sensor or a non-sensor",
               "`init` sets the initial counts of state propositions (sensors declared without "
               "`=`); a computed sensor's truth comes from the inputs.",
               "Remove the entry, or make the sensor a state proposition.",
               ("057_init_computed_sensor",)),
    "BN0502": ("error", "init count below 1",
               "A count in `init` is at least 1; a proposition not listed starts at 0.",
               "Remove the entry or use a count >= 1.",
               ("058_init_count_zero",)),
    "BN0503": ("error", "goal without expression on a non-sensor",
               "`goal NAME` without `= EXPR` makes the sensor NAME a goal, so NAME must be a "
               "declared sensor.",
               "Declare `sensor NAME`, or give the goal an expression.",
               ("059_goal_on_non_sensor", "060_goal_on_input")),
    "BN0504": ("error", "init lists a proposition twice",
               "Each state proposition appears at most once in `init`; a count is written once, "
               "as `NAME * N`.",
               "In `init` write `NAME * N` once.",
               ("061_init_listed_twice",)),
    "BN0505": ("error", "init count under STRIPS state",
               "With `params { state = strips }` an add sets a proposition true and a delete "
               "sets it false, so a proposition has no count above 1 and `init` gives none.",
               "List the proposition without `* N`, or keep counting with `state = counts`.",
               ("150_strips_init_count",)),
    "BN1001": ("warning", "goal that no behavior adds",
               "Nothing can achieve the goal, so it spreads activation to no behavior.",
               "Add the goal to the `add` list of the behavior that achieves it (or delete it).",
               ("063_goal_nobody_adds",)),
    "BN1002": ("warning", "behavior that adds nothing",
               "Without an `add` list a behavior receives no activation from goals or "
               "successors; it only runs on sensor activation.",
               "List what the behavior makes true.",
               ("064_behavior_adds_nothing",)),
    "BN1003": ("warning", "sensor that nothing reads",
               "The sensor is no precondition, no goal and appears in no expression.",
               "Use it, or delete it.",
               ("065_sensor_nobody_reads",)),
    "BN1004": ("warning", "precondition that can never be true",
               "A state proposition that no behavior adds and `init` does not set, or a "
               "sensor whose expression is constant false: the behavior can never run.",
               "Add the proposition to some behavior's `add` list or to `init`; fix the "
               "sensor's expression.",
               ("066_precondition_never_true",)),
    "BN1005": ("warning", "input that nothing reads",
               "The host supplies the input every tick, but no expression reads it.",
               "Read it in a sensor, goal or `do` block, or delete it.",
               ("067_input_nobody_reads",)),
}

INTRO = """\
# Diagnostics

Every problem `bnc check` finds is a diagnostic with a stable code, printed gcc-style:

```
FILE:LINE:COL: error[BN0104]: unknown name `distnce`
    sensor far = distnce > 10
                 ^~~~~~~
    = help: did you mean `distance`?
```

then, where useful, a `note:` line pointing at a related place ("first declared here") and
a `= help:` line.  Lines and columns are 1-based; a column counts characters (a tab is
one).  `bnc check --format json` prints one JSON object instead, for editors and CI:
`file`, `valid`, `errors` and `warnings` (counts) and `diagnostics`, a list of objects with
`file`, `line`, `col`, `end_line`, `end_col` (exclusive), `severity`, `code`, `message`, and
`hint` and `secondary` (`line`, `col`, `message`) when present.  Exit status: 0 when
there is no error (warnings allowed), 1 when there is at least one error, 2 for usage
errors.

All errors of a file are reported in one run, without cascades: a syntax error drops only
the declaration it is in (a new declaration starts at every line that begins with a
top-level keyword, or with a misspelt one such as `Sensor` or `behaviour` followed by a
name), and names that a broken declaration declares are not reported as unknown.
Warnings (`BN1xxx`) are reported only for a program without errors.

Codes: `BN00xx` reading and parsing, `BN01xx` declarations and names, `BN02xx` types and
expressions, `BN03xx` behaviors, `BN04xx` `params` and `plan`, `BN05xx` `init` and goals,
`BN10xx` warnings.  Each section below gives the meaning, a bad example (a program of the
test corpus `tests/diagnostics/`, where every code has at least one), the message it gives
and the fix.  This file is generated by `tests/diagnostics/render_spec.py`.

"""


def strip_header(text: str) -> str:
    lines = text.splitlines()
    while lines and lines[0].startswith("#"):
        lines.pop(0)
    return "\n".join(lines) + "\n"


def describe(path: Path) -> str:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#") or line.startswith(("# expect:", "# xfail:")):
            break
        lines.append(line[1:].strip())
    text = " ".join(lines)
    return re.sub(r"^BN\d{4}( \([^)]*\))?: ", "", text)


def example(name: str) -> str:
    path = CORPUS / f"{name}.bn"
    program = strip_header(path.read_text(encoding="utf-8"))
    _network, diagnostics = check_source(program, "example.bn")
    message = render_all(diagnostics, "example.bn", program)
    return (f"{describe(path)} (`tests/diagnostics/{path.name}`)\n\n"
            f"```\n{program}```\n\n```\n$ bnc check example.bn\n{message}\n```\n")


def unreadable_examples() -> dict[str, str]:
    """BN0004 and BN0005 need a path, not a program text."""
    with tempfile.TemporaryDirectory() as directory:
        root = Path(directory)
        missing = check_file(root / "missing.bn")[1]
        (root / "robot.bn").mkdir()
        folder = check_file(root / "robot.bn")[1]
        (root / "latin1.bn").write_bytes("network robot\n# caf\u00e9\n".encode("latin-1"))
        latin = check_file(root / "latin1.bn")[1]

    def show(diagnostics, shown: str) -> str:
        return render_all(diagnostics, shown, None).replace(str(root) + "/", "")

    return {
        "BN0004": ("```\n$ bnc check missing.bn\n" + show(missing, "missing.bn") + "\n"
                   "$ bnc check robot.bn        # a directory\n" + show(folder, "robot.bn") + "\n```\n"),
        "BN0005": ("A file saved as Latin-1, whose comment holds `é` as the single byte 0xe9:\n\n"
                   "```\n$ bnc check latin1.bn\n" + show(latin, "latin1.bn") + "\n```\n"),
    }


def render() -> str:
    out = [INTRO, "| code | severity | meaning |\n|---|---|---|\n"]
    for code, (severity, title, *_rest) in CATALOGUE.items():
        out.append(f"| [{code}](#{code.lower()}) | {severity} | {title} |\n")
    special = unreadable_examples()
    for code, (severity, title, meaning, fix, examples) in CATALOGUE.items():
        out.append(f"\n## {code}\n\n**{severity}: {title}.** {meaning}\n\n")
        if code in special:
            out.append(special[code] + "\n")
        for name in examples:
            out.append(example(name) + "\n")
        out.append(f"**Fix:** {fix}\n")
    return "".join(out)


if __name__ == "__main__":
    sys.stdout.write(render())
