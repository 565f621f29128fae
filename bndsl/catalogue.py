"""The catalogue of diagnostic codes: for each, its severity, title, meaning and fix.

One entry per code the front end or a later stage emits.  `spec/diagnostics.md` is
generated from it (with an example program of the test corpus for each code), and a test
checks that the document, this catalogue and the codes in the sources agree, so a new
code cannot ship undocumented.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CodeInfo:
    severity: str          # "error" | "warning"
    title: str
    meaning: str
    fix: str


CATALOGUE: dict[str, CodeInfo] = {
    "BN0001": CodeInfo(
        "error", 'unexpected token',
        'The parser met a token that cannot continue the declaration: two operators in a row, a'
        ' keyword where a name must be, a real number as an array size, a chained comparison, a'
        ' `;` after a declaration.  The message names the token and the help line what could '
        'have come instead.  The rest of the file is still parsed: each declaration that starts'
        ' on a new line with a top-level keyword is parsed on its own, so one run reports every'
        ' broken declaration.',
        'Correct the token at the caret; for `a < b < c` write `a < b and b < c`.'),
    "BN0002": CodeInfo(
        "error", 'unexpected character',
        'A character that is not part of the language: `$`, `@`, a non-ASCII letter, a control '
        'character, or a NUL byte (usually a binary file).',
        'Remove the character.  Names are ASCII: `[A-Za-z_][A-Za-z0-9_]*` (write `theta`, not '
        '`θ`).'),
    "BN0003": CodeInfo(
        "error", 'unexpected end of declaration / file',
        'The declaration (or the whole file) ends while something is still missing: an '
        'expression after `=`, a closing `}` or `)`.',
        'Complete the declaration; check that every `{` and `(` is closed.'),
    "BN0004": CodeInfo(
        "error", 'cannot read the file',
        'The path does not exist, is a directory, or cannot be read (permissions).',
        'Pass the path of a readable `.bn` file.'),
    "BN0005": CodeInfo(
        "error", 'not UTF-8',
        "The file is not valid UTF-8; the position is the first bad byte's.  `.bn` files are "
        'UTF-8 (only comments may hold non-ASCII characters).',
        'Re-save the file as UTF-8 (e.g. `iconv -f latin1 -t utf-8`).'),
    "BN0101": CodeInfo(
        "error", 'missing network declaration',
        "Every file declares its network's name with `network NAME`; reported at the start of "
        'the file.',
        'Add `network my_robot` (usually the first line).'),
    "BN0102": CodeInfo(
        "error", 'second network declaration',
        'A file holds exactly one network; the note points at the first declaration.',
        'Delete the second `network` line, or split the file in two.'),
    "BN0103": CodeInfo(
        "error", 'name declared twice',
        'Inputs, outputs, constants, sensors, goals and behaviors share one namespace, so a '
        'name can be declared once.  (A `goal NAME` without an expression names an existing '
        'sensor and is the one allowed reuse.)  The note points at the first declaration.',
        'Rename one of the two.'),
    "BN0104": CodeInfo(
        "error", 'unknown name',
        'A name that nothing declares, in an expression, a `pre`/`add`/`del` list or `init`.  '
        'When a declared name is close, the help line suggests it.  Names of declarations that '
        'failed to parse are not reported again.',
        'Fix the spelling or declare the name.'),
    "BN0105": CodeInfo(
        "error", 'name too long',
        "A declared name has at most 64 characters.  The network's name becomes the names of "
        'the generated C files and the prefix of every C identifier, and the other names become'
        ' C identifiers and string literals; the bound keeps them within what file systems (255'
        ' bytes per file name) and C compilers accept.',
        'Use a shorter name.'),
    "BN0106": CodeInfo(
        "error", 'network without behaviors',
        'A network selects one of its behaviors each tick; without any there is nothing to '
        'select, to plan or to compile (every engine and the C code size their tables by the '
        'behaviors).  A property of the whole network, reported at its name once the rest of '
        'the program checks.',
        'Declare at least one `behavior NAME { … }`.'),
    "BN0201": CodeInfo(
        "error", 'type mismatch',
        'An expression has the wrong type for its place: a sensor that is not bool, `+` on a '
        'bool, `not` on a real, `==` between a bool and a real, `if` branches of two types, an '
        "output default or the plan's `score` of the wrong type.",
        'Make the types agree: compare a real to get a bool (`x > 0`), use `if c then 1 else 0`'
        ' to turn a bool into a real.'),
    "BN0202": CodeInfo(
        "error", 'unknown type',
        'The types are `real` and `bool`.',
        'Write `real` (for numbers, including integers) or `bool`.'),
    "BN0203": CodeInfo(
        "error", 'array misuse',
        'A whole array used as a value (`ir > 10`), or an index applied to something that is '
        'not an array input.',
        'Index the array (`ir[0]`) or reduce it (`max(ir)`, `min(ir)`, `sum(ir)`); index array '
        'inputs only.'),
    "BN0204": CodeInfo(
        "error", 'index out of range',
        'Indices are constant and checked: an array of N elements has indices 0 … N-1.',
        "Use an index in range, or enlarge the input's declared size."),
    "BN0205": CodeInfo(
        "error", 'index is not a constant integer',
        'An index is a constant integer expression; a fraction or a boolean is not.',
        'Write an integer (constants and arithmetic on them are fine: `ir[n - 1]`).'),
    "BN0206": CodeInfo(
        "error", 'wrong use of a builtin function',
        '`min max sum` take one array or one or more reals, `any all` one array or one or more '
        'bools, `abs` exactly one real; a call needs at least one argument, and a function name'
        ' is not a value.',
        'Pass either one array or several scalars of the right type; call functions with '
        'parentheses.'),
    "BN0207": CodeInfo(
        "error", 'division by zero in a constant',
        'The divisor folds to the constant 0.  (Division by a value that is only zero at run '
        'time is IEEE-754 division and not an error.)',
        'Fix the constant; guard with `if` if a zero divisor is intended.'),
    "BN0208": CodeInfo(
        "error", 'bad array size',
        'An array has 1 to 65536 elements.',
        'Declare a size in range, or a scalar input (no `[N]`).'),
    "BN0209": CodeInfo(
        "error", 'not a constant',
        'Constants, output defaults, parameter and plan values are fixed when the program is '
        'checked, so they cannot read inputs or sensors.',
        'Use a number or a `const`; move input-dependent logic into a sensor or goal.'),
    "BN0210": CodeInfo(
        "error", 'sensors defined in a circle',
        'Computed sensors that read each other in a cycle have no evaluation order.  Reported '
        'once, at the first sensor of the circle.',
        'Break the cycle: compute one of them from the inputs only, or make it a state '
        'proposition (`sensor NAME`).'),
    "BN0211": CodeInfo(
        "error", 'not readable in an expression',
        'Expressions read inputs, constants and sensors.  Goals, behaviors and outputs are not '
        'values (an output is written by behaviors, never read).',
        'Read the sensor or input the goal is computed from, or introduce a sensor.'),
    "BN0212": CodeInfo(
        "error", 'unknown function',
        'The functions are `min max sum abs any all` and the activator helpers `ramp threshold`.',
        'Use one of them (the help line suggests a close one).'),
    "BN0214": CodeInfo(
        "error", 'number too large',
        'A literal beyond the range of an IEEE-754 double (about 1.8e308), or a constant '
        'expression whose value overflows it (`1e308 * 10` is infinite, `1e308*10 - 1e308*10` '
        'not a number).  Constants are folded when the program is checked and are always '
        'finite, so no engine ever meets an infinity or a NaN the program wrote (run-time '
        'arithmetic is IEEE-754, spec/semantics.md).',
        'Use a smaller number.'),
    "BN0215": CodeInfo(
        "error", 'constants defined in a circle',
        'Constants may be declared in any order, but a constant cannot (directly or through '
        'others) read itself: it would have no value.  Reported once, at the first constant of '
        'the circle.',
        'Give one of the constants a value that does not read the others.'),
    "BN0216": CodeInfo(
        "error", 'expression nested too deeply',
        'An expression more than 200 levels deep (for example a sum of hundreds of terms, which'
        ' associates to the left).  The bound keeps every stage that walks expressions well '
        "inside Python's recursion limit.",
        'Name parts of it as sensors or constants, or reduce an array input with `sum`, `min`, '
        '`max`, `any` or `all`.'),
    "BN0301": CodeInfo(
        "error", 'precondition is not a sensor',
        '`pre` lists sensors (propositions that are true or false each tick); goals, inputs and'
        ' behaviors are not.',
        'Name a sensor, or declare one: `sensor obstacle_close = max(ir) > 700`.'),
    "BN0302": CodeInfo(
        "error", 'add/delete list names something else',
        '`add` and `del` list sensors and goals.',
        'Name a sensor or goal; to read an input, declare a sensor over it.'),
    "BN0303": CodeInfo(
        "error", 'assignment to something that is not an output',
        'A `do` block assigns outputs only: the name is unknown or declared as something else.',
        'Assign a declared output (`output left : real = 0`), or fix the spelling.'),
    "BN0304": CodeInfo(
        "error", 'assigned value has the wrong type',
        "The value assigned to an output must have the output's type.",
        "Convert (`if far then 1 else 0`) or change the output's type."),
    "BN0305": CodeInfo(
        "error", 'clause given twice',
        'A behavior has at most one `pre`, `add`, `del` and `do` clause.',
        'Merge the two clauses: `add a, b`, one `do { … }` block.'),
    "BN0306": CodeInfo(
        "error", 'output assigned twice in one block',
        'Each output is assigned at most once per `do` block.',
        'Keep one assignment (combine the values with `if` if needed).'),
    "BN0307": CodeInfo(
        "error", 'name listed twice in a clause',
        'A name appears at most once in one `pre`, `add` or `del` list (in `pre`, `NAME` and '
        '`not NAME` count as the same name).',
        'Delete the repetition.'),
    "BN0308": CodeInfo(
        "error", 'added and deleted by one behavior',
        'A behavior cannot both make a proposition true and make it false.',
        'Keep it in one of the two lists.'),
    "BN0401": CodeInfo(
        "error", 'unknown setting',
        '`params` and `plan` accept fixed lists of settings (spec/language.md); the help line '
        'suggests a close name or lists them.',
        'Fix the spelling, or move the setting to the right block.'),
    "BN0402": CodeInfo(
        "error", 'setting out of range',
        'Gains `phi delta` are in [0, 1e6], `gamma` in [1e-6, 1e6], `pi` in (0, 1e6], `theta` >'
        ' 0, `theta_decay` in (0, 1), `max_rounds` an integer in 1..10000, `breadth` 1..16 and '
        '`depth` 1..32 integers, and a search tree of that breadth and depth has at most 2^63 −'
        ' 1 nodes.  The bounds keep every accepted network finite in every engine and buildable'
        ' in C (spec/semantics.md, "Limits").',
        'Use a value in the stated range.'),
    "BN0403": CodeInfo(
        "error", 'setting of the wrong kind',
        'A word setting (`rule`: `mkc` or `maes89`; `execute`: `sequence` or `first`) got '
        'something else, a boolean setting (`reset_theta`, `reset_winner`, `transpositions`) a '
        'number, or a number setting a boolean.',
        'Use one of the listed words, `true`/`false`, or a number.'),
    "BN0404": CodeInfo(
        "error", 'setting given twice',
        'A setting appears at most once in its block; the note points at the first.',
        'Delete one of the two.'),
    "BN0405": CodeInfo(
        "error", 'block given twice',
        'A file has at most one `params`, one `plan` and one `init` block.',
        'Merge the blocks.'),
    "BN0501": CodeInfo(
        "error", 'init names a computed sensor or a non-sensor',
        '`init` sets the initial counts of state propositions (sensors declared without `=`); a'
        " computed sensor's truth comes from the inputs.",
        'Remove the entry, or make the sensor a state proposition.'),
    "BN0502": CodeInfo(
        "error", 'init count out of range',
        'A count in `init` is between 1 and 1,000,000; a proposition not listed starts at 0.  '
        'The upper bound leaves a C `int` room for two thousand million adds.',
        'Remove the entry or use a count in range.'),
    "BN0503": CodeInfo(
        "error", 'goal without expression on a non-sensor',
        '`goal NAME` without `= EXPR` makes the sensor NAME a goal, so NAME must be a declared '
        'sensor.',
        'Declare `sensor NAME`, or give the goal an expression.'),
    "BN0504": CodeInfo(
        "error", 'init lists a proposition twice',
        'Each state proposition appears at most once in `init`; a count is written once, as '
        '`NAME * N`.',
        'In `init` write `NAME * N` once.'),
    "BN0505": CodeInfo(
        "error", 'init count under STRIPS state',
        'With `params { state = strips }` an add sets a proposition true and a delete sets it '
        'false, so a proposition has no count above 1 and `init` gives none.',
        'List the proposition without `* N`, or keep counting with `state = counts`.'),
    "BN0506": CodeInfo(
        "error", 'permanent goal with an expression',
        '`goal NAME permanent` keeps a goal naming a sensor feeding activation after the '
        'sensor is true (Maes\'s permanent goals).  A goal with `= EXPR` has a graded '
        'activation of its own, which `permanent` would override.',
        'Write `goal NAME permanent` for a sensor, or drop `permanent`.'),
    "BN0601": CodeInfo(
        "error", 'construct or setting of another rule',
        'Truth sensors, goal `importance` and `relevance`, effect `prob` and `degree`, '
        '`resource`, `uses` and the settings `beta`, `theta_reduction`, `order`, `concurrent`, '
        '`transfer`, `sigma`, `gain` belong to `rule = ebn` (extended behavior networks); '
        '`phi`, `pi`, `theta_decay`, `reset_theta` and `reset_winner` belong to the threshold '
        'loop of `mkc` and `maes89`, which ebn does not run, and so do `permanent` goals (an ebn '
        "goal's pull is its importance times its relevance, achieved or not).",
        'Add `rule = ebn` to the `params` block, or remove the construct or setting.'),
    "BN0602": CodeInfo(
        "error", 'units not a positive whole number',
        "A resource's units and the units a behavior `uses` of it are constant whole numbers "
        'from 1 to 1,000,000 (`uses wheels` alone means one unit).',
        'Write a positive integer: `resource wheels = 2`, `uses wheels * 1`.'),
    "BN0603": CodeInfo(
        "error", 'probability or importance outside [0, 1]',
        "An effect's `prob` (its expected probability) and a goal's `importance` are constants "
        'from 0 to 1.',
        'Use a value in [0, 1]; for a goal that matters more, lower the importance of the others.'),
    "BN0604": CodeInfo(
        "error", '`uses` names something other than a resource',
        '`uses` in a behavior and `uses` after an output name a declared `resource`.',
        'Name a resource, or declare one with `resource NAME = UNITS`.'),
    "BN0605": CodeInfo(
        "error", '`uses` in a network without resources',
        'A behavior or output uses a resource, but the network declares none.',
        'Declare the resource: `resource NAME = UNITS`.'),
    "BN0606": CodeInfo(
        "error", 'truth sensor without an expression',
        'A `truth` sensor is computed from the inputs every tick; a state proposition (a sensor '
        'without `=`) is only true or false.',
        'Give it an expression, `sensor NAME : truth = EXPR`, or drop `: truth`.'),
    "BN0607": CodeInfo(
        "error", '`degree` names something other than a sensor',
        "An effect's `degree` is the sensor whose truth grades the effect (ex = prob · τ).",
        'Name a sensor (usually a truth sensor).'),
    "BN0608": CodeInfo(
        "error", 'a behavior uses more units than the resource has',
        'Such a behavior could never run: its units are never free.',
        "Lower the units it uses, or raise the resource's."),
    "BN0609": CodeInfo(
        "error", 'an output that concurrent behaviors may both write',
        'Under `rule = ebn` several behaviors run in one tick, so two writers of one output '
        'could run together.  The rule that keeps them apart: an output written by more than '
        'one behavior is declared `output NAME : TYPE = DEFAULT uses R`, and every behavior '
        "that writes it holds more than half of R's units, so no two writers hold R at once.",
        'Declare the output with `uses R` and give each writer `uses R` (with enough units).'),
    "BN0610": CodeInfo(
        "error", 'negated proposition outside rule ebn',
        'A precondition `not NAME` or a goal `goal not NAME` has truth 1 − τ: it needs the '
        'truths in [0, 1] of `rule = ebn`, where the behaviors that delete NAME make it true '
        'and those that add NAME make it false.  `mkc` and `maes89` link behaviors only through '
        'propositions as they are named (a true precondition feeds its behavior, an added one '
        'its successor), so a negation there would have no links.',
        'Add `rule = ebn` to the `params` block, or declare a computed sensor for the negation '
        '(`sensor no_NAME = not NAME`) and name that.'),
    "BN0611": CodeInfo(
        "error", 'negated goal with an expression',
        '`goal not NAME` is the goal of making the sensor NAME false (its condition is `not '
        'NAME`); the sensor decides it, so it takes no expression.',
        'Write `goal not NAME` alone, or give a graded goal its own name: `goal NAME2 = EXPR`.'),
    "BN1001": CodeInfo(
        "warning", 'goal that no behavior adds',
        'Nothing can achieve the goal, so it spreads activation to no behavior.',
        'Add the goal to the `add` list of the behavior that achieves it (or delete it).'),
    "BN1002": CodeInfo(
        "warning", 'behavior that adds nothing',
        'Without an `add` list a behavior receives no activation from goals or successors; it '
        'only runs on sensor activation.',
        'List what the behavior makes true.'),
    "BN1003": CodeInfo(
        "warning", 'sensor that nothing reads',
        'The sensor is no precondition, no goal and appears in no expression.',
        'Use it, or delete it.'),
    "BN1004": CodeInfo(
        "warning", 'precondition that can never be true',
        'A state proposition that no behavior adds and `init` does not set, or a sensor whose '
        'expression is constant false: the behavior can never run.',
        "Add the proposition to some behavior's `add` list or to `init`; fix the sensor's "
        'expression.'),
    "BN1005": CodeInfo(
        "warning", 'input that nothing reads',
        'The host supplies the input every tick, but no expression reads it.',
        'Read it in a sensor, goal or `do` block, or delete it.'),
    "BN1006": CodeInfo(
        "warning", 'resource that no behavior uses',
        'The resource constrains nothing: no behavior claims its units.',
        'Add `uses NAME` to the behaviors that need it, or delete it.'),
}
