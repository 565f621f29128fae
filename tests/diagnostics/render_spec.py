"""Writes `spec/diagnostics.md` from the product's catalogue and the corpus next to this file.

`bndsl.catalogue` holds what a person must write (each code's title, meaning and fix); the
bad example of each code is a corpus program (`EXAMPLES` below), shown without its
`# expect:` header, and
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
from bndsl.catalogue import CATALOGUE
from bndsl.diagnostics import render_all

CORPUS = Path(__file__).resolve().parent

# The corpus programs shown as each code's bad example.
EXAMPLES: dict[str, tuple[str, ...]] = {
    "BN0001": ("001_operator_without_operand", "004_chained_comparison", "115_sensor_comma_list"),
    "BN0002": ("006_unexpected_character", "007_unicode_name"),
    "BN0003": ("009_unfinished_declaration",),
    "BN0004": (),
    "BN0005": (),
    "BN0101": ("013_missing_network",),
    "BN0102": ("014_two_networks",),
    "BN0103": ("015_duplicate_sensor", "086_duplicate_across_kinds"),
    "BN0104": ("018_unknown_name_in_expression", "019_unknown_name_in_lists"),
    "BN0105": ("104_name_too_long",),
    "BN0106": ("105_no_behavior",),
    "BN0201": ("020_sensor_not_bool", "022_if_branches_differ", "024_compare_bool_with_real"),
    "BN0202": ("026_unknown_type",),
    "BN0203": ("027_array_as_value", "028_index_a_scalar"),
    "BN0204": ("029_index_out_of_range",),
    "BN0205": ("030_index_not_integer", "031_index_bool"),
    "BN0206": ("032_builtin_misuse",),
    "BN0207": ("033_constant_division_by_zero",),
    "BN0208": ("034_empty_array",),
    "BN0209": ("035_const_reads_input", "036_parameter_reads_input"),
    "BN0210": ("037_sensor_cycle",),
    "BN0211": ("038_read_a_goal", "039_read_an_output"),
    "BN0212": ("040_unknown_function",),
    "BN0214": ("041_number_too_large", "106_constant_overflow", "107_index_overflow"),
    "BN0215": ("090_const_cycle",),
    "BN0216": ("099_nested_too_deeply",),
    "BN0301": ("042_precondition_not_sensor",),
    "BN0302": ("043_add_an_input", "083_add_a_behavior"),
    "BN0303": ("044_assign_not_output",),
    "BN0304": ("045_assign_wrong_type",),
    "BN0305": ("046_two_add_clauses",),
    "BN0306": ("047_output_assigned_twice",),
    "BN0307": ("048_listed_twice",),
    "BN0308": ("049_add_and_delete",),
    "BN0401": ("050_unknown_param", "051_unknown_plan_setting"),
    "BN0402": ("052_param_out_of_range", "108_extreme_settings", "109_plan_tree_too_large"),
    "BN0403": ("053_param_wrong_kind",),
    "BN0404": ("054_param_set_twice",),
    "BN0405": ("055_two_params_blocks",),
    "BN0501": ("057_init_computed_sensor",),
    "BN0502": ("058_init_count_zero", "110_init_count_too_large"),
    "BN0503": ("059_goal_on_non_sensor", "060_goal_on_input"),
    "BN0504": ("061_init_listed_twice",),
    "BN0505": ("150_strips_init_count",),
    "BN0506": ("160_permanent_goal_expression",),
    "BN0601": ("180_ebn_construct_under_mkc", "181_threshold_setting_under_ebn", "161_permanent_goal_under_ebn"),
    "BN0602": ("182_negative_units",),
    "BN0603": ("183_probability_outside_unit",),
    "BN0604": ("184_uses_not_a_resource",),
    "BN0605": ("185_uses_without_resources",),
    "BN0606": ("186_truth_sensor_without_expression",),
    "BN0607": ("187_degree_not_a_sensor",),
    "BN0608": ("188_uses_more_than_there_is",),
    "BN0609": ("189_concurrent_writers",),
    "BN1001": ("063_goal_nobody_adds",),
    "BN1002": ("064_behavior_adds_nothing",),
    "BN1003": ("065_sensor_nobody_reads",),
    "BN1004": ("066_precondition_never_true",),
    "BN1005": ("067_input_nobody_reads",),
    "BN1006": ("190_resource_nobody_uses",),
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

Limits, so that no file makes the report itself huge or slow: a source line longer than
120 characters is echoed cut around the caret (from 40 characters before it, with `…`
where it was cut); `bnc check` prints at most 50 diagnostics per file, then one line
`FILE: N more diagnostics not shown`, before the summary (`--max-errors N` changes the
number, `--max-errors 0` prints all; `--format json` always lists every diagnostic; the
other commands print the first 50 of a program that does not check); "did you mean"
suggests a declared name within one edit per three characters of the unknown one and at
most two, found through an index of the names rather than by comparing with each.  A
file is UTF-8 with or without a byte-order mark; `\\n`, `\\r\\n` and a lone `\\r` all end a
line.  Names have at most 64 characters (BN0105); settings, counts and constants have the
bounds of BN0214, BN0402 and BN0502, stated with their reasons in spec/semantics.md.

Codes: `BN00xx` reading and parsing, `BN01xx` declarations and names, `BN02xx` types and
expressions, `BN03xx` behaviors, `BN04xx` `params` and `plan`, `BN05xx` `init` and goals,
`BN06xx` extended behavior networks (`rule = ebn`), `BN10xx` warnings.  Each section below
gives the meaning, a bad example (a program of the test corpus `tests/diagnostics/`, where
every code has at least one), the message it gives and the fix.  This file is generated by
`tests/diagnostics/render_spec.py` from the
catalogue in `bndsl/catalogue.py`.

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
    for code, info in CATALOGUE.items():
        out.append(f"| [{code}](#{code.lower()}) | {info.severity} | {info.title} |\n")
    special = unreadable_examples()
    for code, info in CATALOGUE.items():
        out.append(f"\n## {code}\n\n**{info.severity}: {info.title}.** {info.meaning}\n\n")
        if code in special:
            out.append(special[code] + "\n")
        for name in EXAMPLES.get(code, ()):
            out.append(example(name) + "\n")
        out.append(f"**Fix:** {info.fix}\n")
    return "".join(out)


if __name__ == "__main__":
    sys.stdout.write(render())
