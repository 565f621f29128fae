"""`bnc fmt` with a line width: the shipped examples stay fmt-clean, wrapping keeps meaning,
respects the width and is idempotent at every width."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import check_source
from bndsl.formatter import DEFAULT_WIDTH, format_program
from bndsl.parser import parse
from example_files import VALID_EXAMPLES
from test_roundtrip import valid_programs

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = VALID_EXAMPLES + sorted((ROOT / "examples").glob("*/*.bn"))
"""Every shipped program, the MiniGrid ones in their folder too; `broken.bn` is left as the
README quotes it (its error's line and column are in the text)."""
PROGRAMS = EXAMPLES + sorted((ROOT / "spec" / "conformance").rglob("*.bn"))


def formatted(source: str, width: int) -> str:
    program, diagnostics = parse(source, "<test>")
    assert not diagnostics
    return format_program(program, source, width)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_is_fmt_clean(path):
    source = path.read_text(encoding="utf-8")
    assert formatted(source, DEFAULT_WIDTH) == source, f"run `bnc fmt --write {path.relative_to(ROOT)}`"


@pytest.mark.parametrize("width", [24, 40, 60, 100])
@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.parent.name + "/" + p.name)
def test_wrapping_keeps_the_checked_network_and_is_idempotent(path, width):
    source = path.read_text(encoding="utf-8")
    text = formatted(source, width)
    assert formatted(text, width) == text
    assert check_source(text)[0] == check_source(source)[0]


def test_lines_fit_the_width_where_a_break_exists():
    source = (ROOT / "examples" / "khepera.bn").read_text(encoding="utf-8")
    for width in (60, 80, 100):
        long = [line for line in formatted(source, width).splitlines() if len(line) > width and "#" not in line]
        assert long == []


def test_wrapping_breaks_at_operators_with_hanging_indentation():
    source = ("network n\ninput x : real\noutput y : real = 0\nsensor s\ngoal g = s\n"
              "behavior b {\n  add s\n  do { y = if x > 1 then x * 2 + x * 3 + x * 4 else x - 1 }\n}\n")
    assert formatted(source, 40).splitlines()[13:16] == [
        "        y = if x > 1",
        "            then x * 2 + x * 3 + x * 4",
        "            else x - 1",
    ]
    chain = "network n\ninput x : real\nsensor far = x > 1 or x > 2 or x > 3 or x > 4\n"
    assert formatted(chain, 36).splitlines()[4:] == ["sensor far = x > 1 or x > 2 or x > 3", "             or x > 4"]


def test_declaration_groups_keep_their_columns():
    source = ("network n\ninput ir[8] : real # near\ninput battery : real\n"
              "sensor far = max(ir) > 1\nsensor low_battery = battery < 2 # soon\n")
    assert formatted(source, DEFAULT_WIDTH).splitlines()[2:] == [
        "input ir[8]   : real  # near",
        "input battery : real",
        "",
        "sensor far         = max(ir) > 1",
        "sensor low_battery = battery < 2  # soon",
    ]


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(source=valid_programs(), width=st.integers(min_value=20, max_value=120))
def test_generated_programs_round_trip_at_any_width(source, width):
    program, _ = parse(source, "<generated>")
    text = format_program(program, source, width)
    assert parse(text, "<formatted>")[0] == program
    assert format_program(parse(text, "<formatted>")[0], text, width) == text
